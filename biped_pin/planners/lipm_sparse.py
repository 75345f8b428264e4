"""The ZMP-constrained LIPM QP of :mod:`biped_pin.planners.lipm_mpc` in its sparse form.

The same problem, the states kept as variables instead of condensed away:

    z = (x_1 ... x_N per axis (3 N each), u_0 ... u_{N-1} per axis (N each))
    min  sum_k W_zmp (C x_k - p_ref,k)^2 + W_jerk u_k^2            (both axes)
    s.t. x_{k+1} = A x_k + B u_k,  x_0 given,  x_N = (c_final, 0, 0)
         a_i . (C x_k, C y_k) <= b_i - margin at every node, a node on a boundary in both
         supports, and every step's midpoint (C (Ah x_k + Bh u_k))

The condensed Hessian is dense (N x N per axis, N = T / dt); here every matrix has a few
entries per row, and PIQP (through qpsolvers; a proximal interior-point method on the
sparse KKT system, EPFL's PREDICT lab) solves it. Picked by measurement (docs/planners.md):
on the benchmark's Talos and G1 cases at QP steps of 50 to 5 ms it took 0.14 to 0.64 of
OSQP's time (with its polish; about the same on Talos's case at 20 and 10 ms), and
Clarabel about twice PIQP's. The plan equals the dense one to the solver's tolerance
(tests/test_planners_zmp.py).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InfeasiblePlan
from biped_pin.planners.footsteps import Support, zmp_reference
from biped_pin.planners.lipm_plan import (
    W_JERK,
    W_ZMP,
    ZMP_MARGIN,
    LipmPlan,
    halfplanes,
    infeasible,
    integrate_jerk,
    qp_grid,
    zmp_sites,
)
from biped_pin.planners.preview import cart_table

Array = NDArray[np.float64]
EPS, EPS_REL = 1e-9, 1e-9  # PIQP's absolute and relative tolerances (its defaults 1e-8 and 1e-9)
MAX_ITER = 250  # PIQP's interior-point iterations at most (its default; the cases here take 10 to 40)


def _csc(rows: list[NDArray], cols: list[NDArray], vals: list[NDArray], shape: tuple[int, int]):
    """A sparse matrix from blocks of (row, column, value) entries, zeros left out (no
    entry appears twice).
    """
    import scipy.sparse as sp

    blocks = [np.broadcast_arrays(*block) for block in zip(rows, cols, vals)]  # each block's entries, paired
    r, c, v = (np.concatenate([np.ravel(block[i]) for block in blocks]) for i in range(3))
    keep = v != 0.0
    return sp.csc_matrix((v[keep], (r[keep].astype(np.int64), c[keep].astype(np.int64))), shape=shape)


def plan_lipm_sparse(supports: Sequence[Support], height: float, dt: float = 0.05, g: float = 9.81,
                     margin: float = ZMP_MARGIN, start: Array | None = None) -> LipmPlan:
    """:func:`~biped_pin.planners.lipm_mpc.plan_lipm`'s plan, solved in the sparse form above
    (its arguments and units).

    Raises:
        InfeasiblePlan: No CoM motion keeps the ZMP in the supports at this timing (PIQP
            reports the problem primal infeasible), or PIQP did not finish (its status said).
    """
    from qpsolvers import Problem, solve_problem

    N, t = qp_grid(supports, height, dt, g, margin, start)
    A, B, C = cart_table(dt, height, g)
    Ah, Bh, _ = cart_table(dt / 2, height, g)
    c, cmid, bmid = C[0], (C @ Ah)[0], float((C @ Bh)[0, 0])
    nx = 6 * N

    n = nx + 2 * N
    node = np.arange(2 * N) * 3  # the first index of x_k, (axis, k = 1..N) in order

    def xi(axis: int, k: NDArray) -> NDArray:  # the first index of x_k (k = 1..N)
        return (axis * N + k - 1) * 3

    def ui(axis: int, k: NDArray) -> NDArray:  # u_k (k = 0..N-1)
        return nx + axis * N + k

    x0 = np.zeros((2, 3))
    x0[:, 0] = supports[0].zmp_from if start is None else start
    ref = zmp_reference(supports, t[1:])
    r3 = np.arange(3)
    # Objective: W_zmp (c . x_k)^2 - 2 W_zmp ref c . x_k per node, W_jerk u^2.
    cc = W_ZMP * np.outer(c, c)
    jerk = np.arange(nx, n)
    P = _csc([node[:, None, None] + r3[:, None], jerk], [node[:, None, None] + r3[None, :], jerk],
             [np.broadcast_to(cc, (2 * N, 3, 3)), np.full(2 * N, W_JERK)], (n, n))
    q = np.zeros(n)
    q[:nx] = (-W_ZMP * ref.T[:, :, None] * c).ravel()
    # Dynamics and the final rest: x_{k+1} - A x_k - B u_k = 0 (x_0 on the right), x_N = end.
    # Rows per axis: 3 per step k (r = 0..2), then the 3 of the end.
    end = supports[-1].zmp_to
    rows: list[NDArray] = []
    cols: list[NDArray] = []
    vals: list[NDArray] = []
    beq = np.zeros(2 * (3 * N + 3))
    k = np.arange(N)
    for axis in range(2):
        base = axis * (3 * N + 3)
        row = base + 3 * k[:, None] + r3  # (N, 3)
        # x_{k+1}; -A x_k (k > 0; r rows by column); -B u_k; the end's x_N
        rows += [row, row[1:, :, None], row, base + 3 * N + r3]
        cols += [xi(axis, k + 1)[:, None] + r3, xi(axis, k[1:])[:, None, None] + r3, ui(axis, k)[:, None],
                 xi(axis, np.array([N]))[0] + r3]
        vals += [np.ones(1), -A, -B[:, 0], np.ones(1)]
        beq[base:base + 3] = A @ x0[axis]
        beq[base + 3 * N:base + 3 * N + 3] = (end[axis], 0.0, 0.0)
    Aeq = _csc(rows, cols, vals, (beq.size, n))
    # The ZMP in the supports, as lipm_mpc places it: nodes, boundary nodes, midpoints;
    # one row per (site group, half-plane, node), in that order.
    rows, cols, vals, sites, m = [], [], [], [], 0
    for kind, ks, a, b in zmp_sites(supports, t, dt):
        ks, a = np.asarray(ks, dtype=np.int64), np.asarray(a, dtype=float)
        row = m + np.arange(a.shape[0] * ks.size).reshape(a.shape[0], ks.size)  # (half-plane, node)
        rhs = np.broadcast_to((np.asarray(b, dtype=float) - margin)[:, None], row.shape).copy()
        first = ks == 0
        for axis in range(2):
            ax = a[:, axis, None, None]  # the half-plane's normal's component [-]
            if kind == "node":  # p_{k+1} = c . x_{k+1}
                rows.append(row[:, :, None])
                cols.append((xi(axis, ks + 1)[:, None] + r3)[None])
                vals.append(ax * c)
            else:  # the midpoint of step k: cmid . x_k + bmid u_k (x_0 on the right)
                rhs[:, first] -= (a[:, axis] * (cmid @ x0[axis]))[:, None]
                rows += [row[:, ~first, None], row]
                cols += [(xi(axis, ks[~first])[:, None] + r3)[None], ui(axis, ks)[None]]
                vals += [ax * cmid, ax[:, :, 0] * bmid]
        sites.append(rhs.ravel())
        m += row.size
    G = _csc(rows, cols, vals, (m, n))
    h = np.concatenate(sites) if sites else np.zeros(0)
    import piqp
    import scipy.sparse as sp

    answer = solve_problem(Problem(P, q, G, h, Aeq, beq), solver="piqp", backend="sparse", eps_abs=EPS,
                           eps_rel=EPS_REL, max_iter=MAX_ITER, verbose=False)
    if not answer.found:
        status = answer.extras["info"].status
        if status == piqp.PIQP_PRIMAL_INFEASIBLE:  # are the steps infeasible, or only the stop at rest?
            # The end's DCM held in the last support instead of the end at rest (lipm_mpc's test).
            free = np.ones(beq.size, dtype=bool)
            for axis in range(2):
                free[axis * (3 * N + 3) + 3 * N + r3] = False
            a, b = halfplanes(supports[-1].polygon)
            k = np.arange(a.shape[0])
            cap = _csc([np.broadcast_to(k[:, None], (k.size, 4))],
                       [np.broadcast_to(np.concatenate([xi(0, np.array([N])) + np.arange(2),
                                                        xi(1, np.array([N])) + np.arange(2)]), (k.size, 4))],
                       [np.column_stack([a[:, 0], a[:, 0] / np.sqrt(g / height), a[:, 1], a[:, 1] / np.sqrt(g / height)])],
                       (k.size, n))
            moving = solve_problem(Problem(P, q, sp.vstack([G, cap]).tocsc(), np.concatenate([h, b - margin]),
                                           Aeq.tocsr()[free].tocsc(), beq[free]), solver="piqp", backend="sparse",
                                   eps_abs=EPS, eps_rel=EPS_REL, max_iter=MAX_ITER, verbose=False)
            raise infeasible(supports, margin, height, "stop" if moving.found else "steps")
        raise InfeasiblePlan(f"the ZMP-constrained LIPM QP was not solved (PIQP: {status.name} after "
                             f"{answer.extras['info'].iter} iterations) for {N} steps of {dt} s")
    z = np.asarray(answer.x)
    return integrate_jerk(t, x0, z[nx:nx + N], z[nx + N:], dt, height, g)


__all__ = ["plan_lipm_sparse"]
