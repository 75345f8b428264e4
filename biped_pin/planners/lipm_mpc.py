"""A LIPM pattern generator with the ZMP constrained to the supports: one QP over the walk.

The CoM at constant height on the cart-table model of :mod:`biped_pin.planners.preview`,
both horizontal axes, held jerk over steps of ``dt``. Over the whole walk (the
receding horizon taken to its end, as PlaCo's walk pattern generator does for its
planned supports):

    min  sum_k w_zmp ||p_k - p_ref,k||^2 + w_jerk ||u_k||^2
    s.t. a_i . p_k <= b_i - margin   (p_k in the support polygon at t_k, every half-plane)
         x_N = (c_final, 0, 0)       (at rest over the final support)

solved by qpsolvers: in the sparse form of :mod:`biped_pin.planners.lipm_sparse` (PIQP,
the default), or condensed to the jerks (DAQP, ``solver="dense"``, the reference). The
ZMP constraint is hard: the plan is feasible by construction, or the solver finds no plan
and :class:`~biped_pin.errors.InfeasiblePlan` names the request. The CoM, its rates, the
ZMP and the divergent component of motion (DCM, the capture point xi = c + c' / omega)
come back at the plan's own samples and at any finer sampling (the held jerk integrated
exactly).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InfeasiblePlan, InvalidDesign
from biped_pin.planners.footsteps import Support, zmp_reference
from biped_pin.planners.lipm_plan import (
    W_JERK,
    W_ZMP,
    ZMP_MARGIN,
    LipmPlan,
    halfplanes,
    infeasible,
    integrate_jerk,
    longer_start,
    qp_grid,
    resample,
    zmp_sites,
)
from biped_pin.planners.preview import cart_table

Array = NDArray[np.float64]


def plan_lipm(supports: Sequence[Support], height: float, dt: float = 0.05, g: float = 9.81,
              margin: float = ZMP_MARGIN, start: Array | None = None, solver: str = "sparse") -> LipmPlan:
    """The QP plan over ``supports`` (see the module docstring), sampled every ``dt`` [s].

    Args:
        supports: The walk's supports (:func:`biped_pin.planners.footsteps.timeline`).
        height: The CoM height above the floor [m].
        dt: The QP's step [s].
        g: Gravity [m/s^2].
        margin: How far inside each support edge the ZMP stays [m].
        start: The CoM's starting position (2,) [m], at rest; the first support's
            reference point when omitted.
        solver: ``"sparse"`` (the states kept as variables, PIQP;
            :mod:`biped_pin.planners.lipm_sparse`, the default: the same plan, far faster at fine
            steps, docs/planners.md) or ``"dense"`` (the jerks only, DAQP: the reference).

    Raises:
        InfeasiblePlan: No CoM motion keeps the ZMP in the supports at this timing.
    """
    if solver not in ("sparse", "dense"):
        raise InvalidDesign(f"solver = {solver!r}, expected 'sparse' or 'dense'")
    if solver == "sparse":
        from biped_pin.planners.lipm_sparse import plan_lipm_sparse as solve
    else:
        solve = _plan_dense
    try:
        return solve(supports, height, dt, g, margin, start)
    except InfeasiblePlan as err:
        if err.cause != "steps" or not supports or supports[0].phase != "ds":
            raise
        try:  # the steps, or the start from rest? The first double support made longer:
            solve(longer_start(supports), height, dt, g, margin, start)
        except InfeasiblePlan as again:
            if again.cause != "stop":
                raise err from None
            raise infeasible(supports, margin, height, "start and stop") from None
        raise infeasible(supports, margin, height, "start") from None


def _plan_dense(supports: Sequence[Support], height: float, dt: float = 0.05, g: float = 9.81,
                margin: float = ZMP_MARGIN, start: Array | None = None) -> LipmPlan:
    """:func:`plan_lipm`'s condensed form (the jerks only), solved by DAQP."""
    from qpsolvers import solve_qp

    N, t = qp_grid(supports, height, dt, g, margin, start)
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
    pm = np.concatenate([Sxm @ x0[0], Sxm @ x0[1]])
    for kind, ks, a, b in zmp_sites(supports, t, dt):
        M, off = (Su, p0) if kind == "node" else (Sm, pm)
        for ai, bi in zip(a, b):
            rows.append(np.hstack([ai[0] * M[ks], ai[1] * M[ks]]))
            rhs.append(bi - margin - ai[0] * off[ks] - ai[1] * off[N + ks])
    G, h = np.vstack(rows), np.concatenate(rhs)
    end = supports[-1].zmp_to
    Aeq = np.block([[xN_u, np.zeros((3, N))], [np.zeros((3, N)), xN_u]])
    beq = np.concatenate([np.array([end[0], 0, 0]) - Ak[N] @ x0[0], np.array([end[1], 0, 0]) - Ak[N] @ x0[1]])
    u = solve_qp(P, q, G, h, Aeq, beq, solver="daqp")
    if u is None:  # infeasible: are the steps, or only the stop at rest? The end's DCM held in the last
        # support instead (a state the CoM can be stopped from, given time): xi_N = c_N + v_N / omega.
        omega = np.sqrt(g / height)
        a, b = halfplanes(supports[-1].polygon)
        xi_u = xN_u[0] + xN_u[1] / omega
        xi_0 = [(Ak[N][0] + Ak[N][1] / omega) @ x0[axis] for axis in range(2)]
        Gc = np.vstack([G, np.hstack([a[:, :1] * xi_u, a[:, 1:] * xi_u])])
        hc = np.concatenate([h, b - margin - a[:, 0] * xi_0[0] - a[:, 1] * xi_0[1]])
        raise infeasible(supports, margin, height, "stop" if solve_qp(P, q, Gc, hc, solver="daqp") is not None else "steps")
    ux, uy = u[:N], u[N:]
    return integrate_jerk(t, x0, ux, uy, dt, height, g)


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
    return integrate_jerk(t, x0, jerk[:, 0], jerk[:, 1], dt, height, g)


__all__ = ["W_JERK", "W_ZMP", "ZMP_MARGIN", "LipmPlan", "integrate_jerk", "plan_lipm", "preview_plan",
           "resample"]
