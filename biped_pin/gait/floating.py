"""The planned walk of a floating-base biped: its phases, solved by numerical IK.

The thesis's instantaneous double support cannot carry a real biped's CoM
from one foot to the other (its own robot is spared only because the thesis
never checks the lateral plane), so the walk alternates single supports with
double-support phases that move the CoM across, as the field does:

- double support (``gait.ds_duration``): both soles fixed, the CoM blended by
  the quintic w of (3.37) from over one foot to over the other (and along x);
- single support (``gait.duration``): the CoM's x from the spring-foot
  pendulum plan of section 3.4 on the robot's own pendulum, its y over the
  stance sole, the swing sole on the parabola (3.41).

Every sample is solved by the robot's numerical IK provider (``robot.ik``: damped
least squares, compiled where the extension is installed, or pink), warm-started from
the sample before, the stance soles all but constraints, the swing sole, the CoM and
the base orientation as tasks.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter
from biped_pin.gait.params import WalkGait
from biped_pin.gait.state_machine import STEP_STATES, SWAP_STATES, StepStateMachine
from biped_pin.kinematics.numeric import solve_numeric_ik_sequence
from biped_pin.kinematics.providers import numeric_ik
from biped_pin.kinematics.rates import motion_rates
from biped_pin.kinematics.tasks import Task
from biped_pin.planners import line, observer_gains, plan_cog_x, state_feedback_gains
from biped_pin.planners.lipm import SpringFootPendulum
from biped_pin.planners.trajectories import swing_height
from biped_pin.robot.pendulum import com_height
from biped_pin.sim.plant import PlannedPhase
from biped_pin.sim.welded import JointTrajectory

Array = NDArray[np.float64]


PLANNERS = ("thesis", "preview", "mpc")
"""The CoM planners of a floating-base walk: the thesis's pendulum with blended double
supports, Kajita's ZMP preview control, and the ZMP-constrained LIPM QP (both axes)."""


def _rz(yaw: float) -> Array:
    c, s_ = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])


def _yaw(R: Array) -> float:
    return float(np.arctan2(R[1, 0], R[0, 0]))


def plan_floating(b, machine: StepStateMachine, gait: WalkGait, dt: float, pendulum: SpringFootPendulum,
                  poles: Sequence[float], observer_poles: Sequence[float], planner: str = "thesis",
                  footsteps: Sequence | None = None) -> list[PlannedPhase]:
    """The phases of a floating-base walk (see the module docstring), sampled at ``dt`` [s].

    The state machine is advanced through the walk; its transitions are the walk's.
    ``planner`` (:data:`PLANNERS`) plans the CoM; the footsteps and the swing soles are
    the same for all three. ``footsteps`` (:class:`~biped_pin.planners.footsteps.Footstep`,
    one per single support, alternating feet) replace the straight walk of ``gait``: side
    steps, turns, a walk to a target pose; they need a LIPM planner.
    """
    if planner not in PLANNERS:
        raise InvalidParameter(f"planner = {planner!r}, expected one of {list(PLANNERS)}")
    n_single = sum(1 for st_ in machine.sequence() if st_ in STEP_STATES)
    if footsteps is not None:
        if planner == "thesis":
            raise InvalidParameter("footsteps need planner 'preview' or 'mpc': the thesis planner walks straight ahead")
        if len(footsteps) != n_single:
            raise InvalidParameter(f"{len(footsteps)} footsteps for {n_single} single supports, expected one each "
                                   f"(n_steps = {len(footsteps) - 1})")
        sides = [f.side for f in footsteps]
        if any(x == y for x, y in zip(sides, sides[1:])) or not set(sides) <= {"right", "left"}:
            raise InvalidParameter(f"footsteps {sides}: expected the feet to alternate")
    if gait.ds_duration <= 0:
        raise InvalidParameter(f"{b.name}: a floating-base robot needs double supports, gait.ds_duration = "
                               f"{gait.ds_duration} s, expected > 0")
    m, d = b.robot.model, b.robot.data
    pin.framesForwardKinematics(m, d, b.q0)
    sole = {leg: d.oMf[m.getFrameId(b.sole_frame(leg))].copy() for leg in ("right", "left")}
    # Every foothold on the floor, the lower sole's height: a robot's standing posture may hold
    # one sole above the other (Talos's q0: the left 0.29 mm up), and a plan that kept it there
    # would land that sole above the floor at every step, late (docs/control.md).
    floor = min(float(sole[leg].translation[2]) for leg in sole)
    for leg in sole:
        sole[leg].translation[2] = floor
    base_frame = m.frames[2].name if m.frames[1].name == "root_joint" else m.frames[1].name
    h = com_height(b) - gait.com_drop
    k, ell = state_feedback_gains(pendulum, poles), observer_gains(pendulum, observer_poles)
    s, a = gait.advance, gait.cog_sweep  # footprint spacing; the CoM sweeps +-a about the stance sole [m]

    # (time, phase, com, sole targets, state, phase index) per sample
    samples: list[tuple[float, str, Array, dict[str, pin.SE3], int, int]] = []
    starts: list[tuple[int, str, str, float]] = []  # (state, phase, kind, start) per phase
    t0 = 0.0
    com = pin.centerOfMass(m, d, b.q0).copy()
    com[2] = h

    def ds(to_com: Array, state: int, which: str, duration: float | None = None) -> None:
        nonlocal t0, com
        T = gait.double_support(which) if duration is None else duration
        starts.append((state, "ds", "ds", t0))
        for tk in np.arange(0, T, dt):
            w = line(np.array([tk]), T, 0.0, 1.0)[0][0]
            samples.append((t0 + tk, "ds", com + w * (to_com - com), {f: sole[f].copy() for f in sole}, state,
                            len(starts) - 1))
        t0 += T
        com = to_com.copy()

    # The sequence of Fig. 4.13: single supports in the step states, the changes
    # of base (2, 5, 8) as double supports that carry the CoM across, and state 0
    # at both ends as the double supports that shift the weight on and off.
    stance = "right" if footsteps is None else ("left" if footsteps[0].side == "right" else "right")
    i_ss = 0
    for n_state, state in enumerate(machine.sequence()):
        if n_state > 0:
            machine.advance(t0)
        if state == 0 and n_state == 0:
            ds(np.array([sole[stance].translation[0] - a, sole[stance].translation[1], h]), state, "first")
        elif state == 0:
            mid = 0.5 * (sole["right"].translation + sole["left"].translation)
            ds(np.array([mid[0], mid[1], h]), state, "last")
        elif state in SWAP_STATES:
            stance = "left" if stance == "right" else "right"
            nxt = sole[stance].translation
            landed = footsteps[i_ss - 1].ds_duration if footsteps is not None else None
            ds(np.array([nxt[0] - a, nxt[1], h]), state, "middle", landed)
        else:
            kind, leg = STEP_STATES[state]
            swing = "left" if stance == "right" else "right"
            st = sole[stance].translation
            T_ss = gait.duration if footsteps is None or footsteps[i_ss].duration is None \
                else float(footsteps[i_ss].duration)  # type: ignore[arg-type]
            plan = plan_cog_x(pendulum, k, ell, x0=pendulum.equilibrium(-a), xf=[a, 0, 0, 0], duration=T_ss,
                              dt=dt, u_max=gait.cog_bound)
            start = sole[swing].copy()
            if footsteps is None:
                end = pin.SE3(start.rotation, np.array([st[0] + s, start.translation[1], start.translation[2]]))
            else:
                fs = footsteps[i_ss]
                if fs.side != swing:
                    raise InvalidParameter(f"footstep {i_ss} is for the {fs.side} foot, expected the {swing} foot")
                end = pin.SE3(_rz(fs.yaw - _yaw(start.rotation)) @ start.rotation,
                              np.array([fs.x, fs.y, start.translation[2]]))
            i_ss += 1
            tt = plan.time[:-1]
            fx = line(tt, T_ss, start.translation[0], end.translation[0])[0]
            fy = line(tt, T_ss, start.translation[1], end.translation[1])[0]
            fyaw = line(tt, T_ss, 0.0, _yaw(end.rotation) - _yaw(start.rotation))[0]
            fz = swing_height(tt, T_ss, start.translation[2], end.translation[2], gait.apex_height)[0]
            starts.append((state, f"ss-{stance}", kind, t0))
            for j, tk in enumerate(tt):
                target = pin.SE3(start.rotation, np.array([fx[j], start.translation[1], fz[j]])) if footsteps is None \
                    else pin.SE3(_rz(fyaw[j]) @ start.rotation, np.array([fx[j], fy[j], fz[j]]))
                samples.append((t0 + tk, f"ss-{stance}", np.array([st[0] + plan.x_cg[j], st[1], h]),
                                {stance: sole[stance].copy(), swing: target}, state, len(starts) - 1))
            t0 += T_ss
            sole[swing] = end
            com = np.array([st[0] + plan.x_cg[-1], st[1], h])  # where the plan really ended

    if planner != "thesis":
        samples = _lipm_com(b, samples, starts, planner, h, dt)
    provider = getattr(b, "ik", "dls")  # the robot's IK provider
    task_lists = []
    for _, ph, c, targets, _state, _i in samples:
        # Feet on the ground are all but constraints; the swing foot is a task.
        tasks = [Task("frame", T, b.sole_frame(f), name=f"{f} sole", weight=1e3 if ph in ("ds", f"ss-{f}") else 1.0)
                 for f, T in targets.items()]
        tasks.append(Task("com", c, name="centre of mass"))
        # The base faces between the feet (straight ahead on a straight walk).
        heading = 0.0 if footsteps is None else float(np.mean([_yaw(T.rotation) for T in targets.values()]))
        facing = pin.SE3.Identity() if footsteps is None else pin.SE3(_rz(heading), np.zeros(3))
        tasks.append(Task("frame", facing, base_frame,
                          mask=(False, False, False, True, True, True), name="base orientation", weight=10.0))
        task_lists.append(tasks)
    if provider == "dls":  # sample after sample, warm-started; compiled where installed
        Q = solve_numeric_ik_sequence(b.robot, task_lists, b.q0, tol=1e-7)
    else:
        solve, q = numeric_ik(provider), b.q0.copy()
        Q = np.empty((len(samples), m.nq))
        for n_, tasks in enumerate(task_lists):
            q, _ = solve(b.robot, tasks, q, tol=1e-7)
            Q[n_] = q
    V, A = motion_rates(m, Q, dt)  # of the solved motion, across the phases
    time = np.array([x[0] for x in samples])
    coms = np.array([x[2] for x in samples])
    which = np.array([x[5] for x in samples])
    phases = []
    for i, (state, phase, kind, start) in enumerate(starts):
        sel = which == i
        ref = JointTrajectory(time[sel] - start, Q[sel], V[sel], A[sel])
        phases.append(PlannedPhase(state, phase, kind, start, ref, coms[sel]))
    return phases


def _lipm_com(b, samples, starts, planner: str, h: float, dt: float):
    """The samples with their CoM from a LIPM planner over the walk's supports, at height h."""
    from biped_pin.planners.footsteps import Support
    from biped_pin.planners.lipm_mpc import plan_lipm, preview_plan, resample
    from biped_pin.robot.support import convex_hull, place

    polys = {leg: b.support_polygon(leg) for leg in ("right", "left")}

    def placed(leg: str, T: pin.SE3) -> Array:
        return place(polys[leg], T.homogeneous)

    first: dict[int, tuple] = {}
    for x in samples:
        first.setdefault(x[5], x)
    end_time = samples[-1][0] + dt
    supports: list[tuple[str, float, float, Array]] = []  # (phase, start [s], stop [s], polygon [m])
    for i, (_state, phase, _kind, start) in enumerate(starts):
        stop = starts[i + 1][3] if i + 1 < len(starts) else end_time
        feet = first[i][3]
        if phase == "ds":
            supports.append(("ds", start, stop, convex_hull([*placed("right", feet["right"]),
                                                             *placed("left", feet["left"])])))
        else:
            stance = phase[3:]
            supports.append((phase, start, stop, placed(stance, feet[stance])))
    centres = [s[3].mean(axis=0) for s in supports]
    start_xy = np.array(samples[0][2][:2])
    centres[0] = start_xy  # the ZMP starts below the standing CoM
    out = []
    for i, (phase, start, stop, poly) in enumerate(supports):
        if phase != "ds":
            c = centres[i]
            out.append(Support(start, stop, phase, poly, c, c))
            continue
        prev = centres[i - 1] if i > 0 else centres[i]
        nxt = centres[i + 1] if i + 1 < len(supports) else centres[i]
        out.append(Support(start, stop, phase, poly, prev, nxt, late=(i == 0)))
    height = h - float(np.mean([first[0][3][leg].translation[2] for leg in ("right", "left")]))
    g = float(np.linalg.norm(b.robot.model.gravity.linear))
    plan = plan_lipm(out, height, g=g, start=start_xy) if planner == "mpc" else \
        preview_plan(out, height, g=g, start=start_xy)
    com = resample(plan, np.array([x[0] for x in samples])).com
    return [(x[0], x[1], np.array([com[k, 0], com[k, 1], h]), x[3], x[4], x[5]) for k, x in enumerate(samples)]


__all__ = ["PLANNERS", "plan_floating"]
