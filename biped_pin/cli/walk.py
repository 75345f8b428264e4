"""The walk and view verbs: one path for every robot."""

from __future__ import annotations

import argparse
import math
import sys
import time

from biped_pin.cli.common import (
    Staging,
    Terminated,
    output_folder,
    progress_bar,
    refuse_foreign_files,
    report,
    usage,
)


def walk_verb(args: argparse.Namespace) -> int:
    """Walk any registry robot; write its log (npz, csv), figures and replay."""
    from dataclasses import replace

    from biped_pin.errors import InvalidParameter
    from biped_pin.gait.engine import (
        FLOATING_PLAN_DT,
        MAX_WALK_SAMPLES,
        check_push_time,
        default_controller,
        default_gait,
        walk,
        walk_samples,
    )
    from biped_pin.gait.params import steps_for_distance
    from biped_pin.gait.state_machine import STEP_STATES, StepStateMachine
    from biped_pin.gait.verdict import Criteria
    from biped_pin.robot.registry import REGISTRY, load_robot

    if args.robot not in REGISTRY:
        usage(f"argument --robot: unknown robot {args.robot!r}; expected one of {sorted(REGISTRY)}")
    spec = REGISTRY[args.robot][0]
    if not spec.walkable:
        usage(f"argument --robot: {args.robot} cannot walk here: {spec.why}")
    out = output_folder(args.out, "--out")
    if not 1e-5 <= args.dt <= 0.1:  # walk()'s bound above; below 10 us no plant is meant to run
        usage(f"argument --dt: {args.dt} s, expected a control period from 1e-05 to 0.1 s")
    side, to = getattr(args, "side_steps", None), getattr(args, "to", None)
    if args.distance is not None and (side is not None or to is not None):
        usage("argument --distance: with --side-steps or --to the footsteps set how far the robot walks, "
              "not a distance ahead")
    if to is not None and args.steps is not None:
        usage("argument --steps: --to plans its own footsteps to the pose (their number follows from it)")
    args.steps = 4 if args.steps is None else args.steps
    if args.steps > args.max_steps:
        usage(f"argument --steps: {args.steps} steps is more than {args.max_steps} (--max-steps raises the limit; "
              "a thesis step logs about 2.4 MB)")
    robot = load_robot(args.robot)
    if robot.base == "floating" and args.controller not in (None, "ct", "wbc"):
        usage(f"argument --controller: {args.controller!r}: a floating-base robot is tracked by contact-consistent "
              "computed torque (ct) or the whole-body QP (wbc)")
    if robot.base == "welded" and args.controller == "wbc":
        usage("argument --controller: 'wbc' balances a floating base; the thesis robot's torso is held upright by its "
              "plant, expected ct, pd, pdg or pid")
    if args.controller is None:  # a floating robot balances on MuJoCo's floor unless its soles are held
        args.controller = default_controller(robot.base, args.plant)
    if args.k_dcm is not None and robot.base == "welded":
        usage("argument --k-dcm: the DCM gain is that of wbc, a floating robot's law; the thesis robot has none")
    if args.k_dcm is not None and args.controller != "wbc":
        usage("argument --k-dcm: the DCM gain is wbc's, expected --controller wbc" + (
            f" on MuJoCo's floor (--plant contact-3d, the default), not --plant {args.plant}"
            if args.plant not in (None, "contact-3d") else ""))
    if args.controller == "wbc":
        if args.plant not in (None, "contact-3d"):
            usage(f"argument --plant: {args.plant!r}: wbc balances on MuJoCo's floor, expected contact-3d")
        if args.planner == "thesis":
            usage("argument --planner: 'thesis' stops the CoM at each step; wbc (a floating robot's default on "
                  "MuJoCo's floor) balances a continuous walk from a LIPM planner, expected mpc (its default) or "
                  "preview, or --controller ct")
        args.plant = "contact-3d"
    if args.plant is not None:
        from biped_pin.sim.factory import get_plant

        try:
            get_plant(args.plant, robot.base, args.friction)
        except InvalidParameter as exc:
            usage(f"argument --plant: {exc}")
    if args.push is not None and args.plant not in ("contact-planar", "contact-3d"):
        usage(f"argument --push: a push needs a MuJoCo contact plant (--plant contact-planar or contact-3d), not "
              f"the {args.plant or 'default ' + ('welded' if robot.base == 'welded' else 'constrained')} plant")
    if robot.base == "welded" and args.planner == "preview":
        usage("argument --planner: 'preview': the thesis robot's steps must end at rest where the next begins (its "
              "change of base is instantaneous), which preview control does not guarantee; expected thesis or mpc")
    if args.ds_duration == 0 and robot.base == "floating":
        usage(f"argument --ds-duration: 0 s: the {args.robot} robot needs double supports to carry its CoM from one "
              "foot to the other, expected > 0")
    for flag, value in (("--first-ds", args.first_ds), ("--last-ds", args.last_ds)):
        if value is not None and robot.base == "welded":
            usage(f"argument {flag}: the {args.robot} robot starts and ends standing on both feet; its double "
                  "supports are those at its changes of base (--ds-duration)")
    stride = 2 * args.step_length if args.step_length is not None else args.stride
    given = {k: v for k, v in (("duration", args.duration), ("stride", stride), ("apex_height", args.apex),
                               ("lateral_shift", args.lateral_shift), ("ds_duration", args.ds_duration),
                               ("first_ds", args.first_ds), ("last_ds", args.last_ds))
             if v is not None}
    gait = replace(default_gait(robot, args.controller), **given)
    plan_dt = args.dt if robot.base == "welded" else FLOATING_PLAN_DT
    for flag, T in (("--duration", gait.duration), ("--ds-duration", gait.ds_duration),
                    ("--first-ds", gait.double_support("first")), ("--last-ds", gait.double_support("last"))):
        if T > 0 and (abs(round(T / plan_dt) * plan_dt - T) > 1e-9 * T or plan_dt > T):
            if robot.base == "welded":
                what = "single-support" if flag == "--duration" else "double-support"
                usage(f"argument --dt: {plan_dt} s does not divide the {what} duration {T} s")
            usage(f"argument {flag}: {T} s is not a whole number of the {args.robot} robot's {plan_dt} s plan steps")
    if args.distance is not None:
        if args.distance < gait.advance:
            usage(f"argument --distance: {args.distance} m is shorter than one step ({gait.advance} m)")
        if args.distance / gait.advance > args.max_steps + 1:  # before anything is counted or built for them
            usage(f"argument --distance: {args.distance:g} m takes more than {args.max_steps} steps of {gait.advance} m "
                  "(--max-steps raises the limit)")
        n, rest = steps_for_distance(args.distance, gait)
        if n > args.max_steps:  # before anything is built for them
            usage(f"argument --distance: {args.distance} m takes {n} steps of {gait.advance} m, more than "
                  f"{args.max_steps} (--max-steps raises the limit)")
        print(f"target {args.distance} m ahead: {n} steps of {gait.advance} m, stopping {rest:.3f} m short")
    else:
        n = args.steps
    footsteps = _footsteps(args, robot)
    if footsteps is not None:
        n = len(footsteps) - 1
    controller = args.controller
    ends = robot.base == "floating"
    samples = walk_samples(n, gait, args.dt, ends)
    if samples > MAX_WALK_SAMPLES:  # before the walk's phases are even listed
        what = "--steps/--duration/--dt" + ("/--ds-duration/--first-ds/--last-ds" if robot.base == "floating"
                                            else "/--ds-duration" if gait.ds_duration > 0 else "")
        usage(f"arguments {what}: {n} steps, {samples * args.dt:.3g} s of walk at {args.dt} s make {samples:.3g} "
              f"samples, more than {MAX_WALK_SAMPLES:.0e}")
    try:
        check_push_time(args.push, n, gait, args.dt, ends)
    except InvalidParameter as exc:
        usage(f"argument --push: {exc}")
    outputs = {"walk.npz"} | ({"walk.csv"} if args.csv or args.all else set()) \
        | ({"replay.html"} if args.replay or args.all else set()) \
        | ({"walk_joints.png", "walk_cog_zmp.png", "walk_margins.png"} | ({"walk_reaction_torque.png"}
           if robot.base == "welded" else set()) if args.figures or args.all else set())
    refuse_foreign_files(out, "walk", outputs, "--out")
    machine = StepStateMachine(n)
    phases = len([s for s in machine.sequence() if s in STEP_STATES or robot.base == "floating"])
    stage = Staging(out, "walk")
    with stage as folder:  # main takes the first signal only: a second cannot cut the clean-up the first started
        log = walk(robot, n, gait, controller=controller, dt=args.dt, plant=args.plant,
                   criteria=Criteria(friction=args.friction, plane=args.judge), progress=progress_bar(phases, "walking"),
                   planner=args.planner, footsteps=footsteps, max_steps=args.max_steps, push=args.push,
                   k_dcm=args.k_dcm)
        log.save(folder / "walk.npz")
        if args.csv or args.all:
            log.save_csv(folder / "walk.csv")
        if args.figures or args.all:  # matplotlib loads only for them
            from biped_pin.plots.walk import walk_figures

            walk_figures(log, folder, getattr(robot, "params", None))
        if args.replay or args.all:
            from biped_pin.viewer import export_replay

            export_replay(robot, log, folder / "replay.html")
    if args.push is not None:
        t0, t1, f = args.push
        print(f"pushed with ({f[0]:g}, {f[1]:g}, {f[2]:g}) N from t = {t0:g} s to {t1:g} s "
              f"({math.hypot(*f) * (t1 - t0):.3g} N s)")
    print(summary_line(robot.name, n, log))
    report(stage.written, out / "replay.html" if args.replay or args.all else None)
    print(f"verdict: {log.verdict_line()}")
    return 0 if log.walks else 1


def summary_line(name: str, n_steps: int, log) -> str:
    """What the walk did, measured on its log (which ends at the verdict): the steps
    completed of those asked for, the CoM's travel, the time walked, the margins.
    """
    done, travel, walked = log.covered()
    s, ts, _ = log.min_margin("sagittal")
    z, tz, ph = log.min_margin("zmp")
    until = "" if log.walks else f" until its verdict at t = {log.verdict_time:.3f} s"
    return (f"{name} walked {done} of {n_steps} steps{until}: its CoM moved {travel:.2f} m in {walked:.1f} s with "
            f"{log.controller} ({log.plant} plant); minimum sagittal ZMP margin {mm(s)} at t = {ts:.2f} s; "
            f"in the support polygon {mm(z)} at t = {tz:.2f} s ({ph})")


def mm(metres: float) -> str:
    """A margin [m] as "x.x mm" (no "-0.0"), or, where the soles carried nothing (no ZMP:
    the margin is -inf), says so.
    """
    if not math.isfinite(metres):
        return "none (no ZMP: the ground would have had to pull)"
    return f"{round(metres * 1e3, 1) + 0.0:.1f} mm"


def is_loopback(host: str) -> bool:
    """Whether ``host`` is this machine only: localhost, or a loopback address (127.0.0.0/8, ::1,
    or one of them written another way).
    """
    import ipaddress
    import socket

    if host == "localhost":
        return True
    try:
        address = ipaddress.ip_address(socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)[0][4][0])
    except (OSError, ValueError, UnicodeError):
        return False
    mapped = getattr(address, "ipv4_mapped", None)
    return bool(address.is_loopback or (mapped is not None and mapped.is_loopback))


def _not_bindable(host: str) -> str:
    """Why a server cannot listen on ``host`` (an empty string when it can): not a name
    that resolves, or not an address of this machine.
    """
    import socket

    try:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (socket.gaierror, UnicodeError) as exc:
        return f"does not resolve to an address ({exc})"
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as s:
        try:
            s.bind(address)
        except OSError as exc:
            return f"cannot be listened on here ({exc.strerror or exc})"
    return ""


def view_verb(args: argparse.Namespace) -> int:
    """Serve a saved walk log of any robot for live playback."""
    from biped_pin.errors import InvalidInput
    from biped_pin.gait.log import WalkLog
    from biped_pin.robot.registry import REGISTRY, load_robot
    from biped_pin.viewer import serve

    host = args.host.strip()
    if not host:
        usage("argument --host: an empty address binds every interface; name one (127.0.0.1: this machine only)")
    unbindable = _not_bindable(host)
    if unbindable:
        usage(f"argument --host: {host!r} {unbindable}; expected an address of this machine (127.0.0.1: this "
              "machine only)")
    log = WalkLog.load(args.log)
    if log.robot not in REGISTRY:  # a name, never a path: the log is input, not a pointer to files to read
        raise InvalidInput(f"{args.log}: the log's robot {log.robot!r} is not a registry robot; expected one of "
                           f"{sorted(REGISTRY)}")
    robot = load_robot(log.robot)
    if log.q.shape[1] != robot.robot.model.nq:
        raise InvalidInput(f"{args.log}: its q has {log.q.shape[1]} columns, but {log.robot}'s configuration has "
                           f"{robot.robot.model.nq}: not a log of that robot")
    if not is_loopback(host):
        print(f"biped-pin: warning: serving on {host}, not on this machine's loopback: anyone who can reach "
              f"{host} sees this playback", file=sys.stderr)
    with serve(robot, log, host=host) as backend:
        print(f"live playback at {backend.url} (Ctrl-C to stop)", flush=True)
        ends = not log.walks and log.time[-1] <= log.verdict_time + 1e-9
        print(f"verdict: {log.verdict_line()}" + (" (the log, and the playback, end there)" if ends else ""), flush=True)
        try:
            end = None if args.seconds is None else time.monotonic() + args.seconds
            while end is None or time.monotonic() < end:  # in chunks: time.sleep overflows past 2^63 ns
                time.sleep(3600.0 if end is None else min(3600.0, max(end - time.monotonic(), 0.0)))
        except Terminated:
            raise  # SIGTERM: the server is stopped on the way out, exit 143
        except KeyboardInterrupt:
            interrupted = True
        else:
            interrupted = False
    print("server closed")
    return 130 if interrupted else 0  # Ctrl-C exits 130 here as everywhere


def _footsteps(args, robot):
    """The footsteps of --side-steps or --to, from the robot's standing feet (None: a straight walk)."""
    side, to = getattr(args, "side_steps", None), getattr(args, "to", None)
    if side is None and to is None:
        return None
    if robot.base == "welded":
        usage("arguments --side-steps/--to: the thesis robot walks straight ahead, sagittally")
    if (args.planner or ("mpc" if args.controller == "wbc" else "thesis")) == "thesis":
        usage("arguments --side-steps/--to need --planner preview or mpc")
    import pinocchio as pin

    from biped_pin.errors import InvalidParameter
    from biped_pin.planners.footsteps import Footstep, side_steps, to_target

    d = robot.model.createData()
    pin.framesForwardKinematics(robot.model, d, robot.q0)
    feet = {leg: d.oMf[robot.model.getFrameId(robot.sole_frame(leg))].translation for leg in ("right", "left")}
    right, left = Footstep("right", *feet["right"][:2]), Footstep("left", *feet["left"][:2])
    if side is not None:
        return side_steps(right, left, args.steps, side)
    try:
        x, y, yaw = (float(v) for v in to.split(","))
    except ValueError:
        usage(f"argument --to: {to!r}, expected X,Y,YAW (m, m, rad), e.g. 0.4,0.2,0.5")
    try:
        return to_target(right, left, x, y, yaw, max_length=0.1, max_yaw=0.2, max_steps=args.max_steps)
    except InvalidParameter as exc:
        usage(f"argument --to: {to!r}: " + str(exc).replace("max_steps = ", "--max-steps "))


__all__ = ["is_loopback", "summary_line", "view_verb", "walk_verb"]
