"""Task-space inverse dynamics of a floating-base biped: one QP per control tick.

The unknowns are the generalised acceleration a (nv) and the wrench lambda_i
(force, moment; in the sole's own frame, LOCAL) of each stance sole. The QP

    min   sum_t w_t ||J_t a + dJ_t v - a_t*||^2 + eps ||W^(1/2) lambda||^2 + eps_a ||a||^2

subject to

    M_u a + h_u = J_u^T lambda                      the base's Newton-Euler rows (unactuated)
    J_c a + dJ_c v = -k_c v_c                        each stance sole does not accelerate
    f_z >= 0, |f_x|, |f_y| <= mu/sqrt(2) f_z         the friction pyramid (inscribed in the cone)
    CoP in the sole's support rectangle
    |M_a a + h_a - J_a^T lambda| <= 0.95 tau_max     the joints' effort limits [N m]
    |v_j + a_j T| <= 0.95 v_max                     the joints' speed limits [rad/s], over T = 0.05 s
    q_min <= q_j + v_j T + a_j T^2 / 2 <= q_max        the joints' position limits [rad], over the same T

with the tasks t: the CoM's acceleration (the stabiliser's command,
:mod:`biped_pin.control.dcm`), the swing sole's 6-D acceleration (PD on its planned
pose), the base's orientation, the centroidal angular momentum (damped: the swing leg's
momentum is countered by the rest of the body where it can be) and the joint
posture (PD on the plan). The actuated
torques are the actuated rows, tau = M_a a + h_a - J_a^T lambda. Solved by DAQP: the
problem is small (nv + 6 k unknowns) and dense, which is the case DAQP's dual active set
is built for; the speed and position limits, one joint each, are its simple bounds on a,
and each torque's two limits one two-sided row.

TSID (the Pinocchio team's task-space inverse dynamics) is the field's reference for
this formulation. Its PyPI wheels 1.10 do not work with the ``pin`` 4.1 this product
uses (docs/control.md: ``tsid.RobotWrapper`` on a ``pin.Model`` raises MemoryError, on
a URDF it aborts with a double free), so the formulation is written here, on DAQP.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter
from biped_pin.sim.wrench_qp import regularisation_weights, sole_constraints

Array = NDArray[np.float64]
TORQUE_HEADROOM = 0.95
"""The QP keeps every joint torque within this fraction of its effort limit: a solution
on a bound would read as saturated in the walk's verdict, which is kept for torques the
law could not keep inside (its fallback clips at the full limit)."""
COP_MARGIN = 0.03
"""[m] How far inside its sole's rectangle the QP keeps each CoP (at most a quarter of
the sole's width). MuJoCo's soft contact does not hold a CoP closer to an edge: with the
QP's CoP 11 mm inside Talos's toe, the heel's corners unload and the measured ZMP
reaches the toe (0.0 mm margin in every single support of an 8-step walk); with 30 mm
the smallest margin measured is 27.7 mm."""
RECOVERY_MARGIN = 0.005
"""[m] The margin across each sole (y) while the law recovers from a push towards its
stance sole's outside (:mod:`biped_pin.control.balance`): the ankle then uses its
sole's width, which the pendulum needs (docs/control.md's pushes)."""
SPEED_HORIZON = 0.05
"""[s] The joints' speeds are bounded over this horizon: |v + a T| <= 0.95 v_max, so that a
joint slows down before it reaches its limit rather than at it."""
LOCAL, LWA = pin.ReferenceFrame.LOCAL, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
NO_BOUND = 1e30
"""DAQP's infinity: a bound of this magnitude does not bind."""


def daqp_solve(P: Array, r: Array, bounds: tuple[Array, Array] | None, rows: list[Array], upper: list[Array],
               lower: list[Array | None], A: Array, b: Array) -> Array | None:
    """min x^T P x / 2 + r^T x with ``bounds`` (lo, hi) on the first len(lo) variables, each
    block of ``rows`` between its ``lower`` (None: unbounded) and ``upper``, and A x = b;
    None where DAQP finds no optimum. Solved by DAQP directly (its simple bounds and
    two-sided rows, which qpsolvers' interface does not pass).
    """
    import daqp

    C = np.vstack(rows + [A])
    up = np.concatenate(upper + [b])
    low = np.concatenate([np.full(len(u), -NO_BOUND) if lw is None else lw for u, lw in zip(upper, lower)]
                         + [np.full(b.size, -NO_BOUND)])
    sense = np.zeros(up.size, dtype=np.intc)
    sense[up.size - b.size:] = 5  # equality rows, as qpsolvers sets them
    if bounds is not None:
        up, low = np.concatenate([bounds[1], up]), np.concatenate([bounds[0], low])
        sense = np.concatenate([np.zeros(bounds[0].size, dtype=np.intc), sense])
    x, _, exitflag, _ = daqp.solve(np.ascontiguousarray(P), np.ascontiguousarray(r), np.ascontiguousarray(C),
                                   np.ascontiguousarray(up), np.ascontiguousarray(low), sense)
    return np.asarray(x) if exitflag > 0 else None


@dataclass(frozen=True)
class TaskWeights:
    """The QP's task weights (dimensionless; each task's residual is an acceleration
    [m/s^2 or rad/s^2]) and gains.

    Attributes:
        com: The CoM's acceleration. swing: the swing sole's (6-D). base: the base's angular.
        posture: every joint's. force: eps of the wrenches' regularisation (per N^2).
        acceleration: eps_a of the acceleration's (per (rad/s^2)^2).
        kp_swing, kv_swing: the swing sole's PD gains [1/s^2, 1/s].
        kp_base, kv_base: the base orientation's [1/s^2, 1/s].
        kp_posture, kv_posture: the joints' [1/s^2, 1/s].
        kv_contact: k_c, the damping of a stance sole's velocity [1/s].
        momentum: The centroidal angular momentum's rate, asked to be -kv_momentum L
            (per (N m / kg)^2: the rate is divided by the mass).
        kv_momentum: Its damping [1/s].
        com_recovery: The CoM's weight while the law recovers from a push towards the
            stance sole's outside (:mod:`biped_pin.control.balance`).
    """

    com: float = 100.0
    swing: float = 10.0
    base: float = 1.0
    posture: float = 0.01
    momentum: float = 10.0
    force: float = 1e-7
    acceleration: float = 1e-6
    kp_swing: float = 400.0
    kv_swing: float = 40.0
    kp_base: float = 100.0
    kv_base: float = 20.0
    kp_posture: float = 100.0
    kv_posture: float = 20.0
    kv_contact: float = 20.0
    kv_momentum: float = 2.0
    com_recovery: float = 10.0


@dataclass
class Solution:
    """One tick's answer: torques [N m] (n_act,), accelerations (nv,), the soles' wrenches
    (LOCAL, [N, N m]) in the order of ``sides``, and whether the torque bounds had to be
    dropped (no solution met them).
    """

    tau: Array
    a: Array
    wrench: Array
    sides: tuple[str, ...]
    unbounded: bool


class WholeBodyQP:
    """The QP of the module docstring on one floating-base model.

    Args:
        biped: A floating-base biped (:class:`~biped_pin.robot.registry.FloatingBiped`).
        model: The Pinocchio model the law uses.
        friction: The floor's friction coefficient the pyramid assumes.
        cop_margin: Each CoP is kept this far inside its sole's rectangle [m] (at most a
            quarter of its length or width).
        recovery_margin: The margin across the soles [m] while recovering (``solve``'s
            ``recovering``; at most ``cop_margin``).
        weights: The tasks' weights and gains (:class:`TaskWeights`).
        effort: The joints' torque limits [N m] (the model's ``effortLimit`` when omitted).
    """

    def __init__(self, biped, model: pin.Model, friction: float = 1.0, cop_margin: float = COP_MARGIN,
                 weights: TaskWeights | None = None, effort: Array | None = None,
                 recovery_margin: float = RECOVERY_MARGIN):
        self.model, self.data = model, model.createData()
        self.w = TaskWeights() if weights is None else weights
        self.n_act = model.nv - 6
        self.effort = np.asarray(model.effortLimit[6:] if effort is None else effort, dtype=float)
        speed = np.asarray(model.velocityLimit[6:], dtype=float)
        self.speed = np.where(np.isfinite(speed) & (speed > 0), speed, np.inf)  # [rad/s]
        # position limits of the actuated joints, where each is one revolute coordinate [rad]
        one = model.nq - 7 == self.n_act
        lo = np.asarray(model.lowerPositionLimit[7:], float) if one else np.full(self.n_act, -np.inf)
        hi = np.asarray(model.upperPositionLimit[7:], float) if one else np.full(self.n_act, np.inf)
        self.position = (np.where(np.isfinite(lo) & (lo < hi), lo, -np.inf), np.where(np.isfinite(hi) & (lo < hi),
                                                                                       hi, np.inf))
        if self.effort.shape != (self.n_act,) or not np.all(self.effort > 0):
            raise InvalidParameter(f"effort = {effort!r}, expected {self.n_act} limits > 0 [N m]")
        self.fid = {"right": model.getFrameId(biped.spec.right_sole), "left": model.getFrameId(biped.spec.left_sole)}
        self.base_id = 1  # the free flyer, the model's first joint
        self.extent, self.recovery_extent = {}, {}  # each sole's CoP rectangle [m], as usual and recovering
        for side in ("right", "left"):
            P = biped.support_polygon(side)
            x0, x1, y0, y1 = P[:, 0].min(), P[:, 0].max(), P[:, 1].min(), P[:, 1].max()
            mx, my = min(cop_margin, (x1 - x0) / 4), min(cop_margin, (y1 - y0) / 4)
            self.extent[side] = (x0 + mx, x1 - mx, y0 + my, y1 - my)
            my = min(recovery_margin, my)
            self.recovery_extent[side] = (x0 + mx, x1 - mx, y0 + my, y1 - my)
        self.friction = float(friction)
        self.mass = float(pin.computeTotalMass(model))  # [kg]
        self.failures = 0  # ticks where the torque bounds could not be met
        self._rows: dict[tuple, tuple[Array, Array]] = {}  # the soles' constraint rows per stance

    def sole_rows(self, sides: Sequence[str], recovering: bool = False) -> tuple[Array, Array]:
        """(G, h) of the soles' cones and CoPs on x = (a, lambda) for the stance ``sides``,
        with the recovery's rectangles if ``recovering`` (cached).
        """
        key = (tuple(sides), bool(recovering))
        if key not in self._rows:
            self._rows[key] = self._build_sole_rows(*key)
        return self._rows[key]

    def _build_sole_rows(self, sides: Sequence[str], recovering: bool) -> tuple[Array, Array]:
        """(G, h) of the soles' cones and CoPs on x = (a, lambda).

        :func:`~biped_pin.sim.wrench_qp.sole_constraints` works on (tau, lambda); built
        with no tau here, its columns are the wrenches', preceded by nv empty ones.
        """
        extent = self.recovery_extent if recovering else self.extent
        G, h = sole_constraints([extent[s] for s in sides], self.friction, 0)
        return np.hstack([np.zeros((G.shape[0], self.model.nv)), G]), h

    def solve(self, q: Array, v: Array, com_acc: Array, swing: dict | None, base_acc: Array, posture_acc: Array,
              sides: Sequence[str], fmax: dict[str, float] | None = None, recovering: bool = False) -> Solution:
        """The tick's QP at state (q, v).

        Args:
            q: The configuration (nq,).
            v: The velocity (nv,), Pinocchio's convention.
            com_acc: The CoM's commanded acceleration [m/s^2] (3,).
            swing: ``{"side": s, "pose": SE3, "velocity": (6,), "acceleration": (6,)}``, the
                swing sole's planned motion (world-aligned at the sole, linear then angular), or None.
            base_acc: The base's commanded angular acceleration [rad/s^2] (3,), world frame.
            posture_acc: The joints' commanded accelerations (n_act,).
            sides: The stance soles.
            fmax: Upper bounds [N] on some stance soles' normal forces (a contact's ramp).
            recovering: The recovery's CoP rectangles and CoM weight (``recovery_margin``,
                :attr:`TaskWeights.com_recovery`).
        """
        m, d, w = self.model, self.data, self.w
        nv, k = m.nv, len(sides)
        zero = np.zeros(nv)
        pin.forwardKinematics(m, d, q, v, zero)
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(m, d, q, v)
        Jc = [pin.getFrameJacobian(m, d, self.fid[s], LOCAL) for s in sides]
        drift_c = [pin.getFrameAcceleration(m, d, self.fid[s], LOCAL).vector for s in sides]
        vel_c = [pin.getFrameVelocity(m, d, self.fid[s], LOCAL).vector for s in sides]
        dAg = pin.computeCentroidalMapTimeVariation(m, d, q, v).copy()  # returns dA_g; d.Ag is A_g
        Ag = d.Ag.copy()  # its linear rows are m J_com: m c'' = (A_g a + dA_g v) linear
        Jcom, com_drift = Ag[:3] / self.mass, dAg[:3] @ v / self.mass
        n = nv + 6 * k
        P, r = np.zeros((n, n)), np.zeros(n)

        def task(J: Array, target: Array, weight: float) -> None:
            P[:nv, :nv] += weight * J.T @ J
            r[:nv] -= weight * J.T @ target

        task(Jcom, com_acc - com_drift, w.com_recovery if recovering else w.com)
        if swing is not None:
            fid = self.fid[swing["side"]]
            J = pin.getFrameJacobian(m, d, fid, LWA)
            drift = pin.getFrameClassicalAcceleration(m, d, fid, LWA).vector
            cur = d.oMf[fid]
            err = np.concatenate([swing["pose"].translation - cur.translation,
                                  pin.log3(swing["pose"].rotation @ cur.rotation.T)])
            vel = pin.getFrameVelocity(m, d, fid, LWA).vector
            target = swing["acceleration"] + w.kv_swing * (swing["velocity"] - vel) + w.kp_swing * err
            task(J, target - drift, w.swing)
        Jb = pin.getJointJacobian(m, d, self.base_id, LWA)[3:]
        task(Jb, base_acc, w.base)  # a free flyer's angular acceleration has no drift term
        if w.momentum > 0:
            Ag_ang = Ag[3:] / self.mass
            L = Ag_ang @ v
            task(Ag_ang, -w.kv_momentum * L - dAg[3:] @ v / self.mass, w.momentum)
        P[6:nv, 6:nv] += w.posture * np.eye(self.n_act)  # the posture task: its Jacobian selects the joints
        r[6:nv] -= w.posture * posture_acc
        P[:nv, :nv] += w.acceleration * np.eye(nv)
        if k:
            P[nv:, nv:] += w.force * np.diag(regularisation_weights(0, k))
        # Equalities: the base rows of the dynamics, then each stance sole's acceleration.
        JcT = np.vstack(Jc).T if k else np.zeros((nv, 0))
        A_eq = [np.hstack([M[:6], -JcT[:6]])]
        b_eq = [-h[:6]]
        for i in range(k):
            A_eq.append(np.hstack([Jc[i], np.zeros((6, 6 * k))]))
            b_eq.append(-drift_c[i] - w.kv_contact * vel_c[i])
        A, b = np.vstack(A_eq), np.concatenate(b_eq)
        # Inequalities in DAQP's layout: the joints' speed and position limits as simple bounds
        # on a, then the soles' cones and CoPs (and the ramps' f_z bounds), then each torque
        # between its two bounds; then the equalities.
        lo, hi = np.full(n, -NO_BOUND), np.full(n, NO_BOUND)
        limited = np.isfinite(self.speed)
        top = TORQUE_HEADROOM * self.speed[limited]  # |v + a T| <= top
        hi[6:nv][limited] = (top - v[6:][limited]) / SPEED_HORIZON
        lo[6:nv][limited] = (-top - v[6:][limited]) / SPEED_HORIZON
        T2 = 0.5 * SPEED_HORIZON**2
        for bound_q, side in ((self.position[1], hi), (self.position[0], lo)):
            has = np.isfinite(bound_q)  # only where each joint is one revolute coordinate
            if has.any():
                ahead = q[7:][has] + SPEED_HORIZON * v[6:][has]  # where the joint goes at its speed [rad]
                pick = np.minimum if side is hi else np.maximum
                side[6:nv][has] = pick(side[6:nv][has], (bound_q[has] - ahead) / T2)
        rows, upper = [], []
        if k:
            Gs, hs = self.sole_rows(sides, recovering)
            if fmax:  # f_z <= fmax, the normal force of the LOCAL wrench
                ramp = np.zeros((len(fmax), n))
                for i, side_name in enumerate(fmax):
                    ramp[i, nv + 6 * list(sides).index(side_name) + 2] = 1.0
                Gs, hs = np.vstack([Gs, ramp]), np.concatenate([hs, list(fmax.values())])
            rows, upper = [Gs], [hs]
        T = np.hstack([M[6:], -JcT[6:]])
        bound = TORQUE_HEADROOM * self.effort
        x = None
        if np.all(lo[:nv] <= hi[:nv]):  # else no acceleration meets the joints' limits
            x = daqp_solve(P, r, (lo[:nv], hi[:nv]), rows + [T], upper + [bound - h[6:]],
                           [None] * len(rows) + [-bound - h[6:]], A, b)
        unbounded = x is None
        if x is None:  # the limits cannot all be met: the cones and CoPs kept, the torques clipped after
            self.failures += 1
            x = daqp_solve(P, r, None, rows, upper, [None] * len(rows), A, b)
        if x is None:  # nor the cones: the equalities and the tasks by least squares
            x = np.linalg.lstsq(np.vstack([A, P]), np.concatenate([b, -r]), rcond=None)[0]
        a, lam = x[:nv], x[nv:]
        tau = np.clip(M[6:] @ a + h[6:] - JcT[6:] @ lam, -self.effort, self.effort)
        return Solution(tau, a, lam, tuple(sides), unbounded)


__all__ = ["COP_MARGIN", "NO_BOUND", "RECOVERY_MARGIN", "SPEED_HORIZON", "TORQUE_HEADROOM", "Solution", "TaskWeights",
           "WholeBodyQP"]
