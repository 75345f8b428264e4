"""A walk for the floating-base bipeds of :mod:`biped_pin.robots`.

The thesis's instantaneous double support cannot carry a real biped's CoM
from one foot to the other (its own robot is spared only because the thesis
never checks the lateral plane), so this walk alternates single supports with
double-support phases that move the CoM across, as the field does:

- double support (``ds_duration``): both soles fixed, the CoM blended by the
  quintic w of (3.37) from over one foot to over the other (and along x);
- single support (``duration``): the CoM's x from the spring-foot pendulum
  plan of section 3.4 on the robot's own pendulum, its y over the stance sole,
  the swing sole on the parabola (3.41).

Every sample is solved by the numerical IK, and the motion's ZMP comes from
the full floating-base inverse dynamics (RNEA) of the solved trajectory: the
ZMP the motion demands of the ground, checked against the support polygon
(the stance sole, or the hull of both soles in double support). This is the
planned motion with perfect tracking, not a closed-loop simulation with
motors.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter
from biped_pin.robots import Biped, Task, com_height, derived_pendulum, solve_numeric_ik
from biped_pin.walk import STEP_STATES, SWAP_STATES, StepStateMachine
from planners import THESIS_OBSERVER_POLES, THESIS_POLES, line, observer_gains, plan_cog_x, state_feedback_gains
from planners.trajectories import swing_height

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BipedWalkLog:
    """Samples of a floating-base walk.

    Attributes:
        time: [s], (N,). q: configurations (N, nq). phase: "ds" or "ss-right"/"ss-left" per sample.
        com: the CoM reference [m] (N, 3). zmp: the motion's ZMP on the floor [m] (N, 2).
        margin: signed distance of the ZMP inside the support polygon [m] (N,).
        soles: world (x, y) of the right and left sole per sample [m] (N, 2, 2).
        state: the state of Fig. 4.13 per sample (the changes of base 2, 5, 8 and
            the state 0 at both ends are double supports).
        transitions: (time, from, to) of the state machine.
    """

    time: Array
    q: Array
    phase: NDArray[np.str_]
    com: Array
    zmp: Array
    margin: Array
    soles: Array
    state: NDArray[np.int64]
    transitions: Array

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the log as .npz, whole or not at all."""
        from planners._io import atomic_path

        with atomic_path(path, suffix=".npz") as tmp:
            np.savez_compressed(tmp, **{k: np.asarray(v) for k, v in self.__dict__.items()})  # type: ignore[arg-type]

    def min_margin(self) -> tuple[float, float, str]:
        """(margin [m], time [s], phase) of the ZMP's closest approach to the support edge."""
        i = int(np.argmin(self.margin))
        return float(self.margin[i]), float(self.time[i]), str(self.phase[i])


def motion_rates(model: pin.Model, Q: Array, dt: float) -> tuple[Array, Array]:
    """Velocities and accelerations of sampled configurations Q (N, nq) at period dt [s],
    by central differences on the configuration space; zero at both ends.
    """
    N = len(Q)
    V = np.zeros((N, model.nv))
    A = np.zeros((N, model.nv))
    for i in range(1, N - 1):
        back, ahead = pin.difference(model, Q[i - 1], Q[i]), pin.difference(model, Q[i], Q[i + 1])
        V[i] = (back + ahead) / (2 * dt)
        A[i] = (ahead - back) / dt**2
    return V, A


def _rect(center: Array, yaw: float, length: float, width: float) -> Array:
    c, s = np.cos(yaw), np.sin(yaw)
    corners = np.array([[length / 2, width / 2], [-length / 2, width / 2], [-length / 2, -width / 2],
                        [length / 2, -width / 2]])
    return corners @ np.array([[c, s], [-s, c]]) + center


def _hull(points: Array) -> Array:
    """Convex hull, counter-clockwise (monotone chain)."""
    pts = sorted(map(tuple, points))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def polygon_margin(point: Array, polygon: Array) -> float:
    """Signed distance from ``point`` to the nearest edge line of a convex CCW
    polygon [m]: positive inside, negative outside (by the worst violated edge).
    """
    margin = np.inf
    n = len(polygon)
    for i in range(n):
        a, b = polygon[i], polygon[(i + 1) % n]
        e = b - a
        outward = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        margin = min(margin, -float((point - a) @ outward))
    return float(margin)


def walk_biped(b: Biped, n_steps: int = 2, stride: float = 0.2, duration: float = 2.0, ds_duration: float = 2.0,
               apex: float = 0.04, dt: float = 0.01, height_drop: float = 0.05, u_max: float = 0.5) -> BipedWalkLog:
    """Walk a floating-base biped with the state machine of Fig. 4.13 (see the module docstring).

    Args:
        b: The biped (:func:`biped_pin.robots.load_biped`).
        n_steps: Changes of base, >= 1, as in :func:`biped_pin.walk.walk`: n_steps + 1
            single supports, the first on the right foot.
        stride: Footprint spacing along x is stride / 2 [m]; the swing foot travels a stride.
        duration: Single-support duration [s].
        ds_duration: Double-support duration [s].
        apex: Swing-sole apex [m].
        dt: Sample period [s].
        height_drop: CoM lowered from standing for walking [m].
        u_max: Bound on the planned CoG acceleration [m/s^2]. The default 0.5 is
            half the thesis's 1: with 1, the saturated start of the plan puts the
            ZMP 22 mm (Talos) and 38 mm (G1) past the heel (measured).
    """
    if not b.spec.floating or not b.spec.walkable:
        raise InvalidParameter(f"{b.spec.name}: walk_biped needs a walkable floating-base biped")
    if n_steps < 1:
        raise InvalidParameter(f"n_steps = {n_steps}, expected >= 1")
    m, d = b.robot.model, b.robot.data
    pin.framesForwardKinematics(m, d, b.q0)
    sole = {"right": d.oMf[m.getFrameId(b.spec.right_sole)].copy(), "left": d.oMf[m.getFrameId(b.spec.left_sole)].copy()}
    frame = {"right": b.spec.right_sole, "left": b.spec.left_sole}
    base_frame = m.frames[2].name if m.frames[1].name == "root_joint" else m.frames[1].name
    h = com_height(b) - height_drop
    pend = derived_pendulum(b)
    k, ell = state_feedback_gains(pend, THESIS_POLES), observer_gains(pend, THESIS_OBSERVER_POLES)
    s = stride / 2  # footprint spacing [m]
    a = s / 2  # the CoG sweeps +-a about the stance sole in single support [m]

    samples: list[tuple[float, str, Array, dict[str, pin.SE3], int]] = []  # (t, phase, com, soles, state)
    t0 = 0.0
    com = pin.centerOfMass(m, d, b.q0).copy()
    com[2] = h

    def ds(to_com: Array, T: float, state: int) -> None:
        nonlocal t0, com
        tt = np.arange(0, T, dt)
        for tk in tt:
            w = line(np.array([tk]), T, 0.0, 1.0)[0][0]
            samples.append((t0 + tk, "ds", com + w * (to_com - com), {f: sole[f].copy() for f in sole}, state))
        t0 += T
        com = to_com.copy()

    # The sequence of Fig. 4.13: single supports in the step states, the changes
    # of base (2, 5, 8) as double supports that carry the CoM across, and state 0
    # at both ends as the double supports that shift the weight on and off.
    machine = StepStateMachine(n_steps)
    seq = machine.sequence()
    stance = "right"
    for n_state, state in enumerate(seq):
        if n_state > 0:
            machine.advance(t0)
        if state == 0 and n_state == 0:
            ds(np.array([sole["right"].translation[0] - a, sole["right"].translation[1], h]), ds_duration, state)
        elif state == 0:
            mid = 0.5 * (sole["right"].translation + sole["left"].translation)
            ds(np.array([mid[0], mid[1], h]), ds_duration, state)
        elif state in SWAP_STATES:
            stance = "left" if stance == "right" else "right"
            nxt = sole[stance].translation
            ds(np.array([nxt[0] - a, nxt[1], h]), ds_duration, state)
        else:
            kind, leg = STEP_STATES[state]
            assert leg == stance
            swing = "left" if stance == "right" else "right"
            st = sole[stance].translation
            plan = plan_cog_x(pend, k, ell, x0=pend.equilibrium(-a), xf=[a, 0, 0, 0], duration=duration, dt=dt,
                              u_max=u_max)
            start = sole[swing].copy()
            end = pin.SE3(start.rotation, np.array([st[0] + s, start.translation[1], start.translation[2]]))
            tt = plan.time[:-1]
            fx = line(tt, duration, start.translation[0], end.translation[0])[0]
            fz = swing_height(tt, duration, start.translation[2], end.translation[2], apex)[0]
            for j, tk in enumerate(tt):
                target = pin.SE3(start.rotation, np.array([fx[j], start.translation[1], fz[j]]))
                samples.append((t0 + tk, f"ss-{stance}", np.array([st[0] + plan.x_cg[j], st[1], h]),
                                {stance: sole[stance].copy(), swing: target}, state))
            t0 += duration
            sole[swing] = end
            com = np.array([st[0] + plan.x_cg[-1], st[1], h])  # where the plan really ended

    q = b.q0.copy()
    Q = np.empty((len(samples), m.nq))
    for n_, (_, ph, c, targets, _state) in enumerate(samples):
        # Feet on the ground are all but constraints; the swing foot is a task.
        tasks = [Task("frame", T, frame[f], name=f"{f} sole", weight=1e3 if ph in ("ds", f"ss-{f}") else 1.0)
                 for f, T in targets.items()]
        tasks.append(Task("com", c, name="centre of mass"))
        tasks.append(Task("frame", pin.SE3.Identity(), base_frame, mask=(False, False, False, True, True, True),
                          name="base orientation", weight=10.0))
        q, _ = solve_numeric_ik(b.robot, tasks, q, tol=1e-7)
        Q[n_] = q
    time = np.array([x[0] for x in samples])
    phase = np.array([x[1] for x in samples])
    coms = np.array([x[2] for x in samples])
    states = np.array([x[4] for x in samples])
    N = len(samples)
    V, A = motion_rates(m, Q, dt)  # of the solved motion
    zmp = np.zeros((N, 2))
    margin = np.zeros(N)
    soles_xy = np.zeros((N, 2, 2))
    for i in range(N):
        pin.rnea(m, d, Q[i], V[i], A[i])
        # RNEA updates liMi but not oMi; the free flyer hangs from the world: liMi[1] is its placement.
        f = d.liMi[1].act(d.f[1])  # the wrench the world must put on the robot, about the origin
        F, M = f.linear, f.angular
        zmp[i] = [-M[1] / F[2], M[0] / F[2]]
        pin.framesForwardKinematics(m, d, Q[i])
        rects = []
        for j, side in enumerate(("right", "left")):
            P = d.oMf[m.getFrameId(frame[side])]
            soles_xy[i, j] = P.translation[:2]
            yaw = np.arctan2(P.rotation[1, 0], P.rotation[0, 0])
            if phase[i] == "ds" or phase[i] == f"ss-{side}":
                rects.append(_rect(P.translation[:2], yaw, b.spec.foot_length, b.spec.foot_width))
        margin[i] = polygon_margin(zmp[i], _hull(np.vstack(rects)))
    return BipedWalkLog(time, Q, phase, coms, zmp, margin, soles_xy, states,
                        np.array(machine.transitions, dtype=float).reshape(-1, 3))
