"""The ZMP-constrained LIPM QP of :mod:`biped_pin.planners.lipm_mpc` in its sparse form.

The same problem, the states kept as variables instead of condensed away:

    z = (x_1 ... x_N per axis (3 N each), u_0 ... u_{N-1} per axis (N each))
    min  sum_k W_zmp (C x_k - p_ref,k)^2 + W_jerk u_k^2            (both axes)
    s.t. x_{k+1} = A x_k + B u_k,  x_0 given,  x_N = (c_final, 0, 0)
         a_i . (C x_k, C y_k) <= b_i - margin at every node, a node on a boundary in both
         supports, and every step's midpoint (C (Ah x_k + Bh u_k))

The condensed Hessian is dense (N x N per axis, N = T / dt); here every matrix has a few
entries per row, and OSQP (through qpsolvers; ADMM, then a polish on the active set) solves it.
The plan equals the dense one to the solver's tolerance (tests/test_planners_zmp.py).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.planners.footsteps import Support, zmp_reference
from biped_pin.planners.lipm_plan import W_JERK, W_ZMP, ZMP_MARGIN, LipmPlan, infeasible, integrate_jerk, qp_grid, zmp_sites
from biped_pin.planners.preview import cart_table

Array = NDArray[np.float64]
EPS = 1e-5  # the solver's absolute tolerance (OSQP's ADMM; its polish then solves the active set exactly)
MAX_ITER = 200_000


class _Triplets:
    """A sparse matrix's (row, column, value) entries, zeros left out."""

    def __init__(self) -> None:
        self.rows: list[int] = []
        self.cols: list[int] = []
        self.vals: list[float] = []

    def add(self, row: int, col: int, value: float) -> None:
        if value != 0.0:
            self.rows.append(row)
            self.cols.append(col)
            self.vals.append(float(value))

    def matrix(self, n_rows: int, n_cols: int):
        import scipy.sparse as sp

        return sp.csc_matrix((self.vals, (self.rows, self.cols)), shape=(n_rows, n_cols))


def plan_lipm_sparse(supports: Sequence[Support], height: float, dt: float = 0.05, g: float = 9.81,
                     margin: float = ZMP_MARGIN, start: Array | None = None) -> LipmPlan:
    """:func:`~biped_pin.planners.lipm_mpc.plan_lipm`'s plan, solved in the sparse form above
    (its arguments and units).

    Raises:
        InfeasiblePlan: No CoM motion keeps the ZMP in the supports at this timing (OSQP
            reports the problem primal infeasible).
    """
    from qpsolvers import solve_qp

    N, t = qp_grid(supports, height, dt, g, margin)
    A, B, C = cart_table(dt, height, g)
    Ah, Bh, _ = cart_table(dt / 2, height, g)
    c, cmid, bmid = C[0], (C @ Ah)[0], float((C @ Bh)[0, 0])
    nx = 6 * N

    def xi(axis: int, k: int) -> int:  # the first index of x_k (k = 1..N)
        return (axis * N + k - 1) * 3

    def ui(axis: int, k: int) -> int:  # u_k (k = 0..N-1)
        return nx + axis * N + k

    x0 = np.zeros((2, 3))
    x0[:, 0] = supports[0].zmp_from if start is None else start
    ref = zmp_reference(supports, t[1:])
    # Objective: W_zmp (c . x_k)^2 - 2 W_zmp ref c . x_k per node, W_jerk u^2.
    obj = _Triplets()
    q = np.zeros(nx + 2 * N)
    cc = W_ZMP * np.outer(c, c)
    for axis in range(2):
        for k in range(1, N + 1):
            i = xi(axis, k)
            for r in range(3):
                for col in range(3):
                    obj.add(i + r, i + col, cc[r, col])
            q[i:i + 3] = -W_ZMP * ref[k - 1, axis] * c
    for j in range(nx, nx + 2 * N):
        obj.add(j, j, W_JERK)
    P = obj.matrix(nx + 2 * N, nx + 2 * N)
    # Dynamics and the final rest: x_{k+1} - A x_k - B u_k = 0 (x_0 on the right), x_N = end.
    dyn, beq = _Triplets(), list[float]()
    end = supports[-1].zmp_to
    for axis in range(2):
        for k in range(N):
            for r in range(3):
                row = len(beq)
                dyn.add(row, xi(axis, k + 1) + r, 1.0)
                if k > 0:
                    for col in range(3):
                        dyn.add(row, xi(axis, k) + col, -A[r, col])
                dyn.add(row, ui(axis, k), -B[r, 0])
                beq.append(float((A @ x0[axis])[r]) if k == 0 else 0.0)
        for r, v in enumerate((end[axis], 0.0, 0.0)):
            dyn.add(len(beq), xi(axis, N) + r, 1.0)
            beq.append(float(v))
    Aeq = dyn.matrix(len(beq), nx + 2 * N)
    # The ZMP in the supports, as lipm_mpc places it: nodes, boundary nodes, midpoints.
    ineq, h = _Triplets(), list[float]()
    for kind, ks, a, b in zmp_sites(supports, t, dt):
        for ai, bi in zip(a, b):
            for k in ks.tolist():
                row, rhs = len(h), float(bi - margin)
                for axis in range(2):
                    if kind == "node":  # p_{k+1} = c . x_{k+1}
                        for r in range(3):
                            ineq.add(row, xi(axis, k + 1) + r, ai[axis] * c[r])
                    else:  # the midpoint of step k: cmid . x_k + bmid u_k
                        if k == 0:
                            rhs -= float(ai[axis] * (cmid @ x0[axis]))
                        else:
                            for r in range(3):
                                ineq.add(row, xi(axis, k) + r, ai[axis] * cmid[r])
                        ineq.add(row, ui(axis, k), ai[axis] * bmid)
                h.append(rhs)
    G = ineq.matrix(len(h), nx + 2 * N)
    z = solve_qp(P, q, G, np.array(h), Aeq, np.array(beq), solver="osqp", eps_abs=EPS, eps_rel=0.0, polishing=True,
                 raise_error=False, max_iter=MAX_ITER, verbose=False)
    if z is None:
        raise infeasible(supports, margin, height)
    return integrate_jerk(t, x0, z[nx:nx + N], z[nx + N:], dt, height, g)


__all__ = ["plan_lipm_sparse"]
