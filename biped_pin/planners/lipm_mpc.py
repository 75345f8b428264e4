"""A LIPM pattern generator with the ZMP constrained to the supports: one QP over the walk.

The CoM at constant height on the cart-table model of :mod:`biped_pin.planners.preview`,
both horizontal axes, held jerk over steps of ``dt``. Over the whole walk (the
receding horizon taken to its end, as PlaCo's walk pattern generator does for its
planned supports):

    min  sum_k w_zmp ||p_k - p_ref,k||^2 + w_jerk ||u_k||^2
    s.t. a_i . p_k <= b_i - margin   (p_k in the support polygon at t_k, every half-plane)
         x_N = (c_final, 0, 0)       (at rest over the final support)

solved by qpsolvers (DAQP). The ZMP constraint is hard: the plan is feasible by
construction, or the solver finds no plan and :class:`~biped_pin.errors.InfeasiblePlan`
names the request. The CoM, its rates, the ZMP and the divergent component of motion
(DCM, the capture point xi = c + c' / omega) come back at the plan's own samples and at
any finer sampling (the held jerk integrated exactly).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InfeasiblePlan, InvalidDesign
from biped_pin.planners.footsteps import Support, zmp_reference
from biped_pin.planners.preview import cart_table

Array = NDArray[np.float64]
ZMP_MARGIN = 0.01  # [m] the ZMP kept this far inside every support edge
W_ZMP, W_JERK = 1.0, 1e-6  # the objective's weights [1/m^2, s^6/m^2]


@dataclass(frozen=True)
class LipmPlan:
    """CoM (n, 2) [m], its velocity (n, 2) [m/s], acceleration (n, 2) [m/s^2] and the jerk
    (n, 2) [m/s^3] held from each sample to the next, at ``time`` (n,) [s]; the CoM height
    [m] and gravity [m/s^2]. The ZMP and the DCM follow from them.
    """

    time: Array
    com: Array
    vel: Array
    acc: Array
    jerk: Array
    height: float
    g: float

    @property
    def omega(self) -> float:
        """The LIPM's natural frequency sqrt(g / z_c) [1/s]."""
        return float(np.sqrt(self.g / self.height))

    @property
    def zmp(self) -> Array:
        """The cart-table ZMP c - (z_c / g) c'' (n, 2) [m]."""
        return self.com - self.acc / self.omega**2

    @property
    def dcm(self) -> Array:
        """The divergent component of motion (capture point) c + c' / omega (n, 2) [m]."""
        return self.com + self.vel / self.omega


def _halfplanes(polygon: Array) -> tuple[Array, Array]:
    """(a (K, 2), b (K,)) with a . p <= b inside the CCW convex polygon."""
    P = np.asarray(polygon, dtype=float)
    d1, d2 = P[1] - P[0], P[2] - P[1]
    if d1[0] * d2[1] - d1[1] * d2[0] < 0:  # make it counter-clockwise
        P = P[::-1]
    E = np.roll(P, -1, axis=0) - P
    a = np.column_stack([E[:, 1], -E[:, 0]])
    a /= np.linalg.norm(a, axis=1)[:, None]
    return a, np.einsum("ij,ij->i", a, P)


def plan_lipm(supports: Sequence[Support], height: float, dt: float = 0.05, g: float = 9.81,
              margin: float = ZMP_MARGIN, start: Array | None = None) -> LipmPlan:
    """The QP plan over ``supports`` (see the module docstring), sampled every ``dt`` [s].

    Args:
        supports: The walk's supports (:func:`biped_pin.planners.footsteps.timeline`).
        height: The CoM height above the floor [m].
        dt: The QP's step [s].
        g: Gravity [m/s^2].
        margin: How far inside each support edge the ZMP stays [m].
        start: The CoM's starting position (2,) [m], at rest; the first support's
            reference point when omitted.

    Raises:
        InfeasiblePlan: No CoM motion keeps the ZMP in the supports at this timing.
    """
    from qpsolvers import solve_qp

    if not (height > 0 and dt > 0 and g > 0 and margin >= 0):
        raise InvalidDesign(f"height {height} m, dt {dt} s, g {g}, margin {margin} m: expected > 0 (margin >= 0)")
    T = supports[-1].end
    N = int(round(T / dt))
    t: Array = np.arange(N + 1, dtype=float) * dt
    A, B, C = cart_table(dt, height, g)
    # p_k = C x_k for k = 1..N as Sx x0 + Su u (per axis; the same matrices for x and y):
    # Su is lower-triangular Toeplitz in the impulse response C A^m B.
    Ak = [np.eye(3)]
    for _ in range(N):
        Ak.append(A @ Ak[-1])
    AkB = np.array([(M @ B)[:, 0] for M in Ak[:N]])  # (N, 3): A^m B
    h_imp = AkB @ C[0]
    idx = np.arange(N)[:, None] - np.arange(N)[None, :]
    Su = np.where(idx >= 0, h_imp[np.clip(idx, 0, N - 1)], 0.0)
    Sx = np.array([(C @ Ak[k])[0] for k in range(1, N + 1)])
    xN_u = AkB[::-1].T  # x_N = A^N x0 + sum_j A^(N-1-j) B u_j
    # The ZMP is cubic within a step: also held at each step's midpoint t_k + dt/2,
    # x = Ah x_k + Bh u_k with the half-step matrices.
    Ah, Bh, _ = cart_table(dt / 2, height, g)
    h_mid = np.concatenate([[(C @ Bh)[0, 0]], (C @ Ah @ AkB[:N - 1].T)[0]])
    Sm = np.where(idx >= 0, h_mid[np.clip(idx, 0, N - 1)], 0.0)
    Sxm = np.array([(C @ Ah @ Ak[k])[0] for k in range(N)])
    x0 = np.zeros((2, 3))
    x0[:, 0] = supports[0].zmp_from if start is None else start
    ref = zmp_reference(supports, t[1:])
    # Variables u = (u_x (N), u_y (N)).
    Z = np.zeros((N, N))
    S = np.block([[Su, Z], [Z, Su]])
    p0 = np.concatenate([Sx @ x0[0], Sx @ x0[1]])
    r = np.concatenate([ref[:, 0], ref[:, 1]])
    P = W_ZMP * S.T @ S + W_JERK * np.eye(2 * N)
    q = W_ZMP * S.T @ (p0 - r)
    rows, rhs = [], []
    ends = [sp.end for sp in supports]
    pm = np.concatenate([Sxm @ x0[0], Sxm @ x0[1]])
    # Each node in the support it lies in, and a node on a boundary in the ending one too
    # (the ZMP is continuous); each midpoint in its support.
    for times, M, off, shift in ((t[1:], Su, p0, 0.0), (t[1:], Su, p0, -1e-9), (t[:-1] + dt / 2, Sm, pm, 0.0)):
        which = np.searchsorted(ends, times + shift, side="right").clip(0, len(supports) - 1)
        for i, sp in enumerate(supports):
            ks = np.flatnonzero(which == i)
            if ks.size == 0:
                continue
            a, b = _halfplanes(sp.polygon)
            for ai, bi in zip(a, b):
                rows.append(np.hstack([ai[0] * M[ks], ai[1] * M[ks]]))
                rhs.append(bi - margin - ai[0] * off[ks] - ai[1] * off[N + ks])
    G, h = np.vstack(rows), np.concatenate(rhs)
    end = supports[-1].zmp_to
    Aeq = np.block([[xN_u, np.zeros((3, N))], [np.zeros((3, N)), xN_u]])
    beq = np.concatenate([np.array([end[0], 0, 0]) - Ak[N] @ x0[0], np.array([end[1], 0, 0]) - Ak[N] @ x0[1]])
    u = solve_qp(P, q, G, h, Aeq, beq, solver="daqp")
    if u is None:
        lengths = [np.linalg.norm(b.zmp_to - b.zmp_from) for b in supports if b.phase == "ds"]
        ss = next((s.end - s.start for s in supports if s.phase != "ds"), 0.0)
        raise InfeasiblePlan(f"no CoM motion keeps the ZMP {margin * 1e3:.0f} mm inside the supports: the longest "
                             f"transfer is {max(lengths):.3f} m with {ss:.2f} s single supports at a {height:.3f} m "
                             "CoM height (shorter steps, slower steps or a lower margin)")
    ux, uy = u[:N], u[N:]
    return _sample(t, x0, ux, uy, dt, height, g)


def _sample(t: Array, x0: Array, ux: Array, uy: Array, dt: float, height: float, g: float) -> LipmPlan:
    A, B, _ = cart_table(dt, height, g)
    X = np.zeros((2, t.size, 3))
    X[:, 0] = x0
    for k in range(t.size - 1):
        X[0, k + 1] = A @ X[0, k] + B[:, 0] * ux[k]
        X[1, k + 1] = A @ X[1, k] + B[:, 0] * uy[k]
    jerk = np.column_stack([ux, uy])
    jerk = np.vstack([jerk, jerk[-1:]])  # the last sample holds the last period's jerk
    return LipmPlan(t, X[:, :, 0].T, X[:, :, 1].T, X[:, :, 2].T, jerk, height, g)


def resample(plan: LipmPlan, time: Array) -> LipmPlan:
    """The plan at other times [s] (within its span): the held jerk integrated exactly."""
    tt = np.clip(np.asarray(time, dtype=float), plan.time[0], plan.time[-1])
    k = np.clip(np.searchsorted(plan.time, tt + 1e-12, side="right") - 1, 0, plan.time.size - 1)
    tau = (tt - plan.time[k])[:, None]
    c0, v0, a0, j = plan.com[k], plan.vel[k], plan.acc[k], plan.jerk[k]
    com = c0 + v0 * tau + a0 * tau**2 / 2 + j * tau**3 / 6
    vel = v0 + a0 * tau + j * tau**2 / 2
    return LipmPlan(tt, com, vel, a0 + j * tau, j, plan.height, plan.g)


def preview_plan(supports: Sequence[Support], height: float, dt: float = 5e-3, g: float = 9.81,
                 preview: float = 1.6, start: Array | None = None) -> LipmPlan:
    """Kajita's preview control on both axes along the supports' ZMP reference, as a
    :class:`LipmPlan` (its ZMP tracks the reference; nothing bounds it to the supports).
    """
    from biped_pin.planners.preview import preview_gains, preview_track

    T = supports[-1].end
    t: Array = np.arange(int(round(T / dt)) + 1, dtype=float) * dt
    ref = zmp_reference(supports, t)
    gains = preview_gains(dt, height, g, preview=preview)
    x0 = np.zeros((2, 3))
    x0[:, 0] = ref[0] if start is None else start
    axes = [preview_track(gains, ref[:, i], x0[i], g) for i in range(2)]
    X = np.stack([a.state for a in axes])
    # the held jerk of each period, from the state sequence: u_k = (a_{k+1} - a_k) / dt
    jerk = np.diff(X[:, :, 2], axis=1).T / dt
    return _sample(t, x0, jerk[:, 0], jerk[:, 1], dt, height, g)


__all__ = ["W_JERK", "W_ZMP", "ZMP_MARGIN", "LipmPlan", "plan_lipm", "preview_plan", "resample"]
