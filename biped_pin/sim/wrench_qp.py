"""The torques and contact wrenches of contact-consistent computed torque, by a small QP.

Computed torque on a robot whose feet are held asks for the actuated torques tau
and the soles' wrenches lambda that realise a desired acceleration a*:

    M a* + h = S^T tau + J^T lambda.

In single support the split is unique. In double support it is not, and the
minimum-norm least-squares answer may ask a sole to pull, to rub harder than
friction allows, or to press outside itself. Here the split is the QP

    min ||W^(1/2) (tau, lambda)||^2   subject to   S^T tau + J^T lambda = M a* + h

and, for each sole (its wrench (f, m) in its own frame, LOCAL): f_z >= 0,
|f_x|, |f_y| <= mu / sqrt(2) f_z (the friction cone's inscribed pyramid), and
the centre of pressure inside the sole's support rectangle, |m_x| <= (W/2) f_z,
|m_y| <= (L/2) f_z (the rectangle spanned by its support polygon about the sole
frame). Its Hessian is the diagonal W, so the split is determined to rounding
(a relative change of 1e-16 in the data moves it by about 1e-13).

Where no wrench inside the constraints realises a* (the motion asks for more than
the soles can give), the split is the closest one that does not break them:

    min ||S^T tau + J^T lambda - (M a* + h)||^2 + eps ||W^(1/2) (tau, lambda)||^2.

That Hessian has the condition number of 1/eps (the internal forces, which do not
move the robot, are set by eps alone), so its split is determined only to about
1e-8 relative; the motion it realises is determined to rounding.
Both are solved by qpsolvers with DAQP.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import ModelLoadError

Array = NDArray[np.float64]

REGULARISATION = 1e-9  # eps of the fallback: picks the smallest (tau, lambda) among the equally good splits


def sole_constraints(extent: Sequence[tuple[float, float, float, float]], mu: float, n_act: int) -> tuple[Array, Array]:
    """(G, h) of G x <= h for x = (tau, lambda_1, ..., lambda_k): unilateral force, the
    friction pyramid and the CoP in each sole. ``extent`` is (x_min, x_max, y_min,
    y_max) of each sole's support polygon in its frame [m].
    """
    rows = []
    k = len(extent)
    c = mu / math.sqrt(2.0)
    for i, (x0, x1, y0, y1) in enumerate(extent):
        base = n_act + 6 * i
        fx, fy, fz, mx, my = base, base + 1, base + 2, base + 3, base + 4

        def row(entries: dict[int, float]) -> Array:
            r = np.zeros(n_act + 6 * k)
            for j, v in entries.items():
                r[j] = v
            return r

        rows += [row({fz: -1.0}),  # f_z >= 0
                 row({fx: 1.0, fz: -c}), row({fx: -1.0, fz: -c}), row({fy: 1.0, fz: -c}), row({fy: -1.0, fz: -c}),
                 # CoP: p_x = -m_y / f_z in [x0, x1], p_y = m_x / f_z in [y0, y1]
                 row({my: -1.0, fz: -x1}), row({my: 1.0, fz: x0}), row({mx: 1.0, fz: -y1}), row({mx: -1.0, fz: y0})]
    G = np.array(rows)
    return G, np.zeros(len(rows))


MOMENT_LEVER = 0.01
"""[m] The regularisation weighs a sole's moment as a force on this lever arm
(weight 1 / lever^2 against 1 on forces and torques): of the splits that realise
the same motion, the QP moves load from one foot to the other before it moves a
foot's CoP toward its edge. With equal weights a lateral shift of the ZMP between
two feet 0.24 m apart is made some 70 times more cheaply by ankle moments than
by load transfer, so both CoPs sit on an edge and, on a real floor, both feet roll."""


def regularisation_weights(n_act: int, n_soles: int, lever: float = MOMENT_LEVER) -> Array:
    """Per-variable weights of eps ||x||^2 for x = (tau, lambda_1, ..., lambda_k)."""
    sole = np.array([1.0, 1.0, 1.0, lever**-2, lever**-2, lever**-2])
    return np.concatenate([np.ones(n_act), np.tile(sole, n_soles)])


def _solve_qp():
    try:
        from qpsolvers import solve_qp
    except ImportError as exc:
        raise ModelLoadError("qpsolvers is not installed (pip install 'qpsolvers[daqp]')") from exc
    return solve_qp


def exact_split(A: Array, b: Array, G: Array, h: Array, weights: Array | None = None) -> Array | None:
    """The x = (tau, lambda_1, ..., lambda_k) with A x = b and G x <= h of least
    sum_i w_i x_i^2; None where no x meets both.
    """
    w = np.ones(A.shape[1]) if weights is None else weights
    return _solve_qp()(np.diag(w), np.zeros(A.shape[1]), G, h, A, b, solver="daqp")


def closest_split(A: Array, b: Array, G: Array, h: Array, weights: Array | None = None) -> Array | None:
    """The x with G x <= h of least ||A x - b||^2 + eps sum_i w_i x_i^2 (the fallback of
    the module docstring); None if DAQP fails.
    """
    w = np.ones(A.shape[1]) if weights is None else weights
    P = A.T @ A + REGULARISATION * np.diag(w)
    return _solve_qp()(P, -A.T @ b, G, h, solver="daqp")


def split(A: Array, b: Array, G: Array, h: Array, weights: Array | None = None) -> Array | None:
    """The exact split where one exists, else the closest (see the module docstring)."""
    x = exact_split(A, b, G, h, weights)
    return x if x is not None else closest_split(A, b, G, h, weights)


__all__ = ["MOMENT_LEVER", "REGULARISATION", "closest_split", "exact_split", "regularisation_weights",
           "sole_constraints", "split"]
