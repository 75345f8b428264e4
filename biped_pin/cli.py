"""The ``biped-pin`` command line. Library code does not print; this module does.

Exit codes: 0 success, 1 a run failed on its own terms (a typed biped-pin
error), 2 bad usage or a bad value (one line on stderr naming the argument),
130 interrupted.
"""

from __future__ import annotations

import argparse
import math
import shutil
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from biped_pin import __version__
from biped_pin.errors import BipedError


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``biped-pin: error: ...`` and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def _usage(message: str) -> None:
    """A bad value found after parsing: one line, exit code 2."""
    sys.stderr.write(f"biped-pin: error: {message}\n")
    raise SystemExit(2)


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{v} must be >= 1")
    return v


def _number(text: str, minimum: float, strict: bool) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v) or v < minimum or (strict and v == minimum):
        raise argparse.ArgumentTypeError(f"{v} must be a finite number {'>' if strict else '>='} {minimum:g}")
    return v


def _positive_float(text: str) -> float:
    return _number(text, 0.0, strict=True)


def _nonnegative_float(text: str) -> float:
    return _number(text, 0.0, strict=False)


class _Staging:
    """Write a run's outputs into a hidden folder, then move them into place.

    An interrupted or failed run removes the folder: the output folder gets all
    of a run's files or none.
    """

    def __init__(self, out: Path):
        self.out = out
        self.written: list[Path] = []
        out.mkdir(parents=True, exist_ok=True)
        self.dir = Path(tempfile.mkdtemp(dir=out, prefix=".staging-"))

    def commit(self) -> list[Path]:
        moved = []
        for p in sorted(self.dir.iterdir()):
            target = self.out / p.name
            p.replace(target)
            moved.append(target)
        self.dir.rmdir()
        return moved

    def abort(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self) -> Path:
        return self.dir

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.written = self.commit()
        else:
            self.abort()


def _progress(total: int, desc: str):
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="phase", file=sys.stderr, disable=not sys.stderr.isatty())

    def update(done: int, _total: int) -> None:
        bar.n = done
        bar.refresh()
        if done == _total:
            bar.close()

    return update


def _summary(args: argparse.Namespace) -> int:
    from biped_pin.kinematics import cog_position, com_position, swing_foot_position
    from biped_pin.model import INITIAL_STATE_AS_PRINTED, load_robot

    robot = load_robot(args.urdf) if args.urdf else load_robot()
    m = robot.model
    print(f"biped-pin {__version__}: the seven-joint biped of the thesis (Table 2.1)")
    print(f"{'body':<14}{'mass [kg]':>10}")
    print(f"{'stance_foot':<14}{m.inertias[0].mass:>10.3f}")
    for j in range(1, m.njoints):
        print(f"{m.names[j]:<14}{m.inertias[j].mass:>10.3f}   (body moved by {m.names[j]})")
    print(f"total mass {sum(i.mass for i in m.inertias):.3f} kg")
    np.set_printoptions(precision=4, suppress=True)
    print(f"q0 (4.15), consistent reading (q4 printed last) [rad]: {robot.q0}")
    print(f"   as printed: {INITIAL_STATE_AS_PRINTED}")
    print(f"torso point (thesis 'CoG') at q0 [m]: {cog_position(robot, robot.q0)}")
    print(f"whole-body centre of mass at q0 [m]:  {com_position(robot, robot.q0)}")
    print(f"swing sole at q0 [m]:                 {swing_foot_position(robot, robot.q0)}")
    return 0


def _walk(args: argparse.Namespace) -> int:
    from biped_pin.figures import walk_figures
    from biped_pin.model import load_robot
    from biped_pin.walk import WalkGait, steps_for_distance, walk
    from viewer import export_replay

    if args.robot != "thesis":
        return _walk_other(args)
    robot = load_robot()
    gait = WalkGait(duration=args.duration, stride=args.stride, apex_height=args.apex, lateral_shift=args.lateral_shift)
    if round(args.duration / args.dt) * args.dt - args.duration > 1e-9 * args.duration or args.dt > args.duration:
        _usage(f"argument --dt: {args.dt} s does not divide the single-support duration {args.duration} s")
    if args.distance is not None:
        if args.distance < gait.advance:
            _usage(f"argument --distance: {args.distance} m is shorter than one step ({gait.advance} m)")
        n, rest = steps_for_distance(args.distance, gait)
        print(f"target {args.distance} m ahead: {n} steps of {gait.advance} m, stopping {rest:.3f} m short")
    else:
        n = args.steps
    from biped_pin.walk import StepStateMachine

    phases = len([s for s in StepStateMachine(n).sequence() if s in (1, 3, 4, 6, 7)])
    stage = _Staging(Path(args.out))
    with stage as folder:
        log = walk(robot, n, gait, controller=args.controller, dt=args.dt, progress=_progress(phases, "walking"))
        log.save(folder / "walk.npz")
        log.save_csv(folder / "walk.csv")
        walk_figures(log, folder, robot.params)
        export_replay(robot, log, folder / "replay.html")
    report_i = int(np.argmin(log.zmp_margin))
    print(f"walked {n} steps ({n * gait.advance:.2f} m) in {log.time[-1]:.1f} s with {log.controller}; "
          f"minimum sagittal ZMP margin {log.zmp_margin[report_i] * 1e3:.1f} mm at t = {log.time[report_i]:.2f} s")
    _report(stage.written, Path(args.out) / "replay.html")
    return 0


def _report(written: list[Path], replay: Path | None = None) -> None:
    for p in written:
        print(f"wrote {p}")
    if replay is not None:
        print(f"open the replay in a browser: file://{replay.resolve()}")


def _walk_other(args: argparse.Namespace) -> int:
    from biped_pin.biped_walk import walk_biped
    from biped_pin.robots import REGISTRY, load_biped

    if args.robot not in REGISTRY:
        _usage(f"argument --robot: unknown robot {args.robot!r}; expected one of {sorted(REGISTRY)}")
    spec = REGISTRY[args.robot][0]
    if not spec.walkable:
        _usage(f"argument --robot: {args.robot} cannot walk here: {spec.why}")
    if args.distance is not None:
        _usage("argument --distance: only the thesis robot walks to a distance; give --steps")
    b = load_biped(args.robot)
    from biped_pin.biped_sim import simulate_biped
    from viewer.meshes import export_mesh_replay

    stage = _Staging(Path(args.out))
    with stage as folder:
        log = walk_biped(b, args.steps, stride=args.stride, duration=args.duration, apex=args.apex)
        sim = simulate_biped(b, log)
        log.save(folder / "walk.npz")
        _biped_walk_figure(log, folder / "walk_cog_zmp.png")

        prints = np.unique(np.round(log.soles.reshape(-1, 2), 6), axis=0)
        footprints = np.array([np.block([[np.eye(3), np.array([[x], [y], [0.0]])], [np.zeros((1, 3)), 1.0]])
                               for x, y in prints])
        export_mesh_replay(b.robot, log.time, log.q, folder / "replay.html",
                           markers={"com": log.com, "zmp": np.column_stack([log.zmp, np.zeros(len(log.zmp))])},
                           footprints=footprints, foot_size=(b.spec.foot_length, b.spec.foot_width))
    margin, t, phase = log.min_margin()
    print(f"{args.robot}: {args.steps} changes of base, double supports between the single supports; planned "
          f"motion: minimum ZMP margin {margin * 1e3:.1f} mm at t = {t:.2f} s ({phase})")
    k = int(np.argmin(sim.margin))
    print(f"closed loop (constrained dynamics, computed torque): tracking error <= {sim.error.max():.1e}, "
          f"minimum ZMP margin {sim.margin[k] * 1e3:.1f} mm at t = {sim.time[k]:.2f} s")
    _report(stage.written, Path(args.out) / "replay.html")
    return 0


def _biped_walk_figure(log, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from planners.figures import save

    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True, constrained_layout=True)
    for k, ax in enumerate(axes[:2]):
        ax.plot(log.time, log.com[:, k], label="CoM reference")
        ax.plot(log.time, log.zmp[:, k], lw=0.8, label="ZMP (inverse dynamics)")
        ax.plot(log.time, log.soles[:, 0, k], "k:", label="right sole")
        ax.plot(log.time, log.soles[:, 1, k], "k--", lw=0.8, label="left sole")
        ax.set_ylabel(f"world {'xy'[k]} [m]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[2].plot(log.time, log.margin * 1e3)
    axes[2].axhline(0, color="k", lw=0.8)
    axes[2].set_ylabel("ZMP margin [mm]")
    axes[2].set_xlabel("t [s]")
    axes[2].grid(True, alpha=0.3)
    save(fig, path)


def _view(args: argparse.Namespace) -> int:
    import time

    from biped_pin.model import load_robot
    from biped_pin.walk import WalkLog
    from viewer import serve

    log = WalkLog.load(args.log)
    robot = load_robot()
    with serve(robot, log) as backend:
        print(f"live playback at {backend.url} (Ctrl-C to stop)", flush=True)
        try:
            if args.seconds is not None:
                time.sleep(args.seconds)
            else:
                while True:
                    time.sleep(3600)
        except KeyboardInterrupt:
            pass
    print("server closed")
    return 0


def _urdf(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from biped_pin.params import THESIS_PARAMS
    from biped_pin.urdf import write_urdf

    p = THESIS_PARAMS
    if args.torso_mass is not None:
        p = replace(p, torso=replace(p.torso, mass=args.torso_mass))
    if args.shin_length is not None:
        p = replace(p, shin=replace(p.shin, length=args.shin_length))
    if args.thigh_length is not None:
        p = replace(p, thigh=replace(p.thigh, length=args.thigh_length))
    path = write_urdf(args.output, p)
    print(f"wrote {path}")
    return 0


def _errata(args: argparse.Namespace) -> int:
    from biped_pin.thesis import ERRATA

    print(f"{'item':<9}{'kind':<10}printed -> corrected   [test]")
    for e in ERRATA:
        print(f"{e.item:<9}{e.kind:<10}{e.printed} -> {e.corrected}   [{e.test}]")
    print("the full list, with the items outside section 2.5: docs/errata.md")
    return 0


def _figures(args: argparse.Namespace) -> int:
    from biped_pin.control import thesis_controllers
    from biped_pin.figures import chapter_4_figures
    from biped_pin.model import load_robot
    from biped_pin.simulate import simulate_step, thesis_step
    from planners import SpringFootPendulum, observer_gains, plan_cog_x, state_feedback_gains
    from planners.figures import chapter_3_figures

    robot = load_robot()
    refs, jt = thesis_step(robot)
    pend = SpringFootPendulum()
    plan = plan_cog_x(pend, state_feedback_gains(pend), observer_gains(pend))
    stage = _Staging(Path(args.out))
    with stage as folder:
        chapter_3_figures(plan, refs, folder)
        laws = thesis_controllers(robot)
        bar = _progress(len(laws), "simulating")
        logs = {}
        for i, (name, law) in enumerate(laws.items()):
            logs[name] = simulate_step(robot, jt, law)
            bar(i + 1, len(laws))
        chapter_4_figures(logs, folder, robot.params)
    _report(stage.written)
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from biped_pin.study import expand, load_space, plot_metric, sweep, write_table

    out = Path(args.out)
    if out.suffix not in (".parquet", ".csv"):
        _usage(f"argument --out: {args.out!r} must end in .parquet or .csv")
    space, fixed = load_space(args.space)
    samples = expand(space, fixed)  # a bad space stops here, before any work
    client = None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            _usage("argument --scheduler: Dask's 'distributed' is not installed (pip install 'biped-pin[dask]')")
        try:
            client = Client(args.scheduler, timeout=30)
        except OSError as exc:
            print(f"biped-pin: error: cannot reach the Dask scheduler at {args.scheduler}: {exc}", file=sys.stderr)
            return 1
        executor = client.get_executor()
    else:
        from biped_pin.study import default_executor

        executor = default_executor(args.workers) if args.workers != 1 else "serial"
    store = Path(args.store) if args.store else out.with_suffix(out.suffix + ".partial.jsonl")
    try:
        table = sweep(samples, executor=executor, progress=sys.stderr.isatty(), store=store)
    finally:
        if client is not None:
            client.close()
        elif not isinstance(executor, str):
            executor.shutdown()
    write_table(table, out)
    if not args.store:
        store.unlink(missing_ok=True)  # the results are whole: the resume file has done its job
    ok = int(table["completed"].sum())
    print(f"{len(table)} walks ({table.attrs['computed']} computed now), {ok} completed; wrote {out}")
    if args.plot:
        if not (args.x and args.y):
            _usage("argument --plot: needs --x and --y, the two parameters to plot over")
        png = plot_metric(table, args.plot, args.x, args.y, out.with_suffix(".png"))
        print(f"wrote {png}")
    return 0


def _robots(args: argparse.Namespace) -> int:
    from biped_pin.robots import compare, comparison_markdown, list_robots, load_biped

    print(f"{'robot':<12}{'source':<22}{'mass [kg]':>10}  walk")
    for spec in list_robots():
        try:
            mass = f"{load_biped(spec.name).mass:10.3f}"
        except BipedError as exc:
            mass = f"{'-':>10}"
            spec_note = f"cannot load: {exc}"
        else:
            spec_note = ("yes" if spec.name == "thesis" else "yes: planned motion, inverse-dynamics ZMP, no motors") \
                if spec.walkable else f"no: {spec.why}"
        print(f"{spec.name:<12}{spec.source:<22}{mass}  {spec_note}")
    if args.compare:
        print()
        print(comparison_markdown(compare()), end="")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser, with one sub-command per verb."""
    parser = _Parser(prog="biped-pin", description="Gait studies of the seven-joint biped of the thesis.")
    parser.add_argument("--version", action="version", version=f"biped-pin {__version__}")
    sub = parser.add_subparsers(dest="verb", required=True, parser_class=_Parser)

    p = sub.add_parser("walk", help="simulate a walk; write the log, figures and a replay")
    how = p.add_mutually_exclusive_group()
    how.add_argument("--steps", type=_positive_int, default=4, help="changes of base (default 4)")
    how.add_argument("--distance", type=_nonnegative_float, help="walk towards a target this far ahead [m]")
    p.add_argument("--controller", choices=["ct", "pd", "pdg", "pid"], default="ct",
                   help="computed torque, PD, PD + gravity, PID (default ct)")
    p.add_argument("--dt", type=_positive_float, default=1e-3, help="control period [s] (default 0.001)")
    p.add_argument("--duration", type=_positive_float, default=2.0, help="single-support duration [s] (default 2)")
    p.add_argument("--stride", type=_positive_float, default=0.3, help="swing-foot travel per step [m] (default 0.3)")
    p.add_argument("--apex", type=_positive_float, default=0.04, help="swing-foot apex [m] (default 0.04)")
    p.add_argument("--lateral-shift", type=_positive_float, default=0.04,
                   help="torso-point lateral travel [m] (default 0.04)")
    p.add_argument("--out", default="out", help="output folder (default: out)")
    p.add_argument("--robot", default="thesis", help="robot to walk (default thesis; see 'biped-pin robots')")
    p.set_defaults(func=_walk)

    p = sub.add_parser("view", help="live browser playback of a saved walk log")
    p.add_argument("log", help="a walk.npz written by 'biped-pin walk'")
    p.add_argument("--seconds", type=_positive_float, help="stop after this long [s] (default: until Ctrl-C)")
    p.set_defaults(func=_view)

    p = sub.add_parser("figures", help="regenerate the thesis figures of chapters 3 and 4")
    p.add_argument("--out", default="out/figures", help="folder to write into (default: out/figures)")
    p.set_defaults(func=_figures)

    p = sub.add_parser("urdf", help="write the URDF for Table 2.1 or changed parameters")
    p.add_argument("output", help="file to write")
    p.add_argument("--torso-mass", type=_positive_float, help="m4 [kg]")
    p.add_argument("--shin-length", type=_positive_float, help="l1 = l6 [m]")
    p.add_argument("--thigh-length", type=_positive_float, help="l2 = l5 [m]")
    p.set_defaults(func=_urdf)

    p = sub.add_parser("sweep", help="run a parameter sweep of walks on all cores or a Dask cluster")
    p.add_argument("space", help="a TOML file with a [grid] table or [[sample]] tables, and optional [fixed]")
    p.add_argument("--workers", type=_positive_int, help="local worker processes (default: all cores; 1: serial)")
    p.add_argument("--scheduler", help="a Dask scheduler address, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--out", default="results.parquet", help="results table, .parquet or .csv (default results.parquet)")
    p.add_argument("--store", help="resume file (JSON lines); default: beside --out, removed when done")
    p.add_argument("--plot", metavar="METRIC", help="also plot this metric over --x and --y")
    p.add_argument("--x", help="parameter along the plot's x axis")
    p.add_argument("--y", help="parameter along the plot's y axis")
    p.set_defaults(func=_sweep)

    p = sub.add_parser("robots", help="list the bipeds that can be loaded; --compare for the comparison table")
    p.add_argument("--compare", action="store_true", help="also print the comparison with the thesis robot")
    p.set_defaults(func=_robots)

    p = sub.add_parser("errata", help="print the table of printed vs verified thesis items")
    p.set_defaults(func=_errata)

    p = sub.add_parser("summary", help="load the robot and print masses, q0 and its CoG")
    p.add_argument("--urdf", help="a URDF file instead of the built-in robot")
    p.set_defaults(func=_summary)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except BipedError as exc:
        print(f"biped-pin: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("biped-pin: interrupted; no partial output was left", file=sys.stderr)
        return 130
