"""The thesis robot's 7 task coordinates (x_cg, y_cg, z_cg, phi_x, x_p, z_p, phi_p) as functions of
q, their Jacobian and second derivatives, and the joint rates qd = J^-1 xd, qdd = J^-1 (xdd - Jdot qd),
section 2.4: (2.2)-(2.7), (2.11), (2.25).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidInput, SingularConfiguration
from biped_pin.robot.params import THESIS_PARAMS, BipedParams

Array = NDArray[np.float64]


_STANCE = (("1", "l1"), ("12", "l2"))
_SWING = (("1235", "l2"), ("12356", "l1"), ("123567", "l0"))


def _sel(idx: str) -> Array:
    s = np.zeros(7)
    for ch in idx:
        s[int(ch) - 1] = 1.0
    return s


def task_position(q: ArrayLike, params: BipedParams | None = None) -> Array:
    """The 7 task coordinates of configurations q, shape (..., 7): (2.2)-(2.7), (2.11), (2.25)."""
    Q = np.asarray(q, dtype=float)
    p = THESIS_PARAMS if params is None else params
    L = {"l0": p.foot.length, "l1": p.shin.length, "l2": p.thigh.length}
    l3, l4 = p.pelvis.length, p.torso.length
    ang = {k: Q @ _sel(k) for k in ("1", "12", "123", "1235", "12356", "123567")}
    hx = sum(L[lk] * np.sin(ang[i]) for i, lk in _STANCE)
    hz = L["l0"] + sum(L[lk] * np.cos(ang[i]) for i, lk in _STANCE)
    c4, s4 = np.cos(Q[..., 3]), np.sin(Q[..., 3])
    xp = hx - sum(L[lk] * np.sin(ang[i]) for i, lk in _SWING)
    zp = hz - sum(L[lk] * np.cos(ang[i]) for i, lk in _SWING)
    return np.stack([hx + l4 * np.sin(ang["123"]) * c4, l3 - l4 * s4, hz + l4 * np.cos(ang["123"]) * c4,
                     ang["123"], xp, zp, ang["123567"]], axis=-1)


def task_jacobian(q: ArrayLike, params: BipedParams | None = None, second: bool = True) -> tuple[Array, Array | None]:
    """(J, dJ) of the task coordinates: J = d task / dq, shape (..., 7, 7), and the
    second derivatives dJ[..., r, j, k] = d^2 task_r / dq_j dq_k, for Jdot qd = dJ : qd qd
    (None with ``second=False``; :func:`jacobian_rate_product` gives Jdot qd directly).
    """
    Q = np.asarray(q, dtype=float)
    p = THESIS_PARAMS if params is None else params
    L = {"l0": p.foot.length, "l1": p.shin.length, "l2": p.thigh.length}
    l4 = p.torso.length
    shape = Q.shape[:-1]
    J = np.zeros((*shape, 7, 7))
    H = np.zeros((*shape, 7, 7, 7)) if second else np.zeros((1, 7, 7, 7))  # a scratch pad when not wanted

    def add_sin(row: int, coef: float, idx: str, sign: float) -> None:
        # sign * coef * sin(S q) (row 0 / 4) ; derivative coef cos(Sq) S ; second -coef sin(Sq) S S^T
        S = _sel(idx)
        th = Q @ S
        J[..., row, :] += sign * coef * np.cos(th)[..., None] * S
        if second:
            H[..., row, :, :] += -sign * coef * np.sin(th)[..., None, None] * np.outer(S, S)

    def add_cos(row: int, coef: float, idx: str, sign: float) -> None:
        S = _sel(idx)
        th = Q @ S
        J[..., row, :] += -sign * coef * np.sin(th)[..., None] * S
        if second:
            H[..., row, :, :] += -sign * coef * np.cos(th)[..., None, None] * np.outer(S, S)

    for i, lk in _STANCE:
        for row_x, row_z in ((0, 2), (4, 5)):
            add_sin(row_x, L[lk], i, 1.0)
            add_cos(row_z, L[lk], i, 1.0)
    for i, lk in _SWING:
        add_sin(4, L[lk], i, -1.0)
        add_cos(5, L[lk], i, -1.0)
    # Torso point: l4 sin(A) cos(q4), l3 - l4 sin(q4), l4 cos(A) cos(q4), A = q1 + q2 + q3.
    SA, S4 = _sel("123"), _sel("4")
    A, q4 = Q @ SA, Q[..., 3]
    sA, cA, s4, c4 = np.sin(A), np.cos(A), np.sin(q4), np.cos(q4)
    e = lambda v: v[..., None]  # noqa: E731
    ee = lambda v: v[..., None, None]  # noqa: E731
    AA, A4, F44 = np.outer(SA, SA), np.outer(SA, S4) + np.outer(S4, SA), np.outer(S4, S4)
    J[..., 0, :] += l4 * (e(cA * c4) * SA - e(sA * s4) * S4)
    J[..., 2, :] += l4 * (e(-sA * c4) * SA - e(cA * s4) * S4)
    J[..., 1, :] += -l4 * e(c4) * S4
    J[..., 3, :] += SA
    J[..., 6, :] += _sel("123567")
    if not second:
        return J, None
    H[..., 0, :, :] += l4 * (ee(-sA * c4) * AA - ee(cA * s4) * A4 - ee(sA * c4) * F44)
    H[..., 2, :, :] += l4 * (ee(-cA * c4) * AA + ee(sA * s4) * A4 - ee(cA * c4) * F44)
    H[..., 1, :, :] += l4 * ee(s4) * F44
    return J, H


def jacobian_rate_product(q: ArrayLike, qd: ArrayLike, params: BipedParams | None = None) -> Array:
    """Jdot qd of the task coordinates, (..., 7): the contraction dJ : qd qd of
    :func:`task_jacobian`'s second derivatives, term by term without forming them.

    Each task term coef sin(S q) contributes -coef sin(S q) (S qd)^2, each coef cos(S q)
    contributes -coef cos(S q) (S qd)^2; the torso point's products of two angles give
    the cross terms written below.
    """
    Q, V = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    p = THESIS_PARAMS if params is None else params
    L = {"l0": p.foot.length, "l1": p.shin.length, "l2": p.thigh.length}
    l4 = p.torso.length
    out = np.zeros(Q.shape)

    def term(row: int, coef: float, idx: str, sign: float, fn) -> None:
        S = _sel(idx)
        out[..., row] += -sign * coef * fn(Q @ S) * (V @ S) ** 2

    for i, lk in _STANCE:
        for row_x, row_z in ((0, 2), (4, 5)):
            term(row_x, L[lk], i, 1.0, np.sin)
            term(row_z, L[lk], i, 1.0, np.cos)
    for i, lk in _SWING:
        term(4, L[lk], i, -1.0, np.sin)
        term(5, L[lk], i, -1.0, np.cos)
    SA = _sel("123")
    A, q4, a, b = Q @ SA, Q[..., 3], V @ SA, V[..., 3]
    sA, cA, s4, c4 = np.sin(A), np.cos(A), np.sin(q4), np.cos(q4)
    out[..., 0] += l4 * (-sA * c4 * a**2 - cA * s4 * 2 * a * b - sA * c4 * b**2)
    out[..., 2] += l4 * (-cA * c4 * a**2 + sA * s4 * 2 * a * b - cA * c4 * b**2)
    out[..., 1] += l4 * s4 * b**2
    return out


SINGULAR_TOL = 1e-6
"""|sin| of a knee angle, or |cos q4|, below which the task Jacobian is singular."""


def _check_singular(Q: Array) -> None:
    checks = (("stance knee straight (q2 = 0 or pi)", np.sin(Q[..., 1])),
              ("swing knee straight (q6 = 0 or pi)", np.sin(Q[..., 5])),
              ("torso horizontal (cos q4 = 0)", np.cos(Q[..., 3])))
    for what, v in checks:
        bad = np.abs(v) < SINGULAR_TOL
        if np.any(bad):
            i = int(np.argmax(np.ravel(bad)))
            raise SingularConfiguration(
                f"task Jacobian singular at configuration {i}: {what}, |value| = {abs(np.ravel(v)[i]):.2e} "
                f"< {SINGULAR_TOL:g}; joint rates are undefined there"
            )


def _compiled_rates():
    """The extension's rates module (pure numerics, like this package), or None."""
    try:
        from biped_pin_native import rates
    except ImportError:
        return None
    return rates


def joint_rates(
    q: ArrayLike, task_velocity: ArrayLike, task_acceleration: ArrayLike | None = None,
    params: BipedParams | None = None, compiled: bool | None = None,
) -> tuple[Array, Array | None]:
    """qd = J^-1 xd and qdd = J^-1 (xdd - Jdot qd) for the 7 task coordinates.

    Args:
        q: Configurations, (7,) or (N, 7) [rad].
        task_velocity: (xd_cg, yd_cg, zd_cg, phid_x, xd_p, zd_p, phid_p), same leading shape.
        task_acceleration: Their accelerations, or None for qd only.
        params: Link lengths; Table 2.1 when omitted.
        compiled: For (N, 7) samples with accelerations: the same formulas in the
            biped-pin-native extension (True), in numpy (False, the reference), or
            compiled when installed (None). The two agree to rounding.

    Raises:
        SingularConfiguration: A knee is straight or the torso horizontal.
    """
    Q = np.asarray(q, dtype=float)
    Xd = np.asarray(task_velocity, dtype=float)
    if Q.shape[-1:] != (7,) or Xd.shape != Q.shape:
        raise InvalidInput(f"q has shape {Q.shape} and task_velocity {Xd.shape}, expected equal (..., 7)")
    for name, arr in (("q", Q), ("task_velocity", Xd)):
        if not np.all(np.isfinite(arr)):
            raise InvalidInput(f"{name} holds non-finite values, expected finite numbers")
    _check_singular(Q)
    Xdd = None if task_acceleration is None else np.asarray(task_acceleration, dtype=float)
    if Xdd is not None and (Xdd.shape != Q.shape or not np.all(np.isfinite(Xdd))):
        raise InvalidInput(f"task_acceleration has shape {Xdd.shape}, expected {Q.shape} finite values")
    ext = _compiled_rates() if compiled is not False else None
    if compiled and ext is None:
        raise InvalidInput("compiled = True: the biped-pin-native extension is not installed (pip install ./native)")
    if ext is not None and Xdd is not None and Q.ndim == 2:
        p = THESIS_PARAMS if params is None else params
        lengths = np.array([p.foot.length, p.shin.length, p.thigh.length, p.pelvis.length, p.torso.length])
        f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
        qd_c, qdd_c = ext.joint_rates(f(Q), f(Xd), f(Xdd), lengths)
        return qd_c, qdd_c
    J, _ = task_jacobian(Q, params, second=False)
    qd = _solve(J, Xd)
    if Xdd is None:
        return qd, None
    jdot_qd = jacobian_rate_product(Q, qd, params)
    qdd = _solve(J, Xdd - jdot_qd)
    return qd, qdd


def _solve(J: Array, b: Array) -> Array:
    """J^-1 b for the task Jacobian (..., 7, 7), by its block-triangular structure: y_cg
    depends on q4 alone (2.8); x_cg, z_cg and phi_x on q1..q4 (the stance leg and the torso);
    the swing sole on q1..q3 and q5..q7. So q4's rate first, then two 3x3 systems (Cramer's
    rule, elementwise over the samples), instead of a general 7x7 solve per sample.
    Any other zero pattern is solved by numpy's LU.
    """
    stance, swing = [0, 2, 3], [4, 5, 6]
    if np.any(J[..., 1, [0, 1, 2, 4, 5, 6]]) or np.any(J[..., stance, :][..., swing]):
        return np.asarray(np.linalg.solve(J, b[..., None])[..., 0], dtype=np.float64)
    x = np.empty(b.shape)
    x[..., 3] = b[..., 1] / J[..., 1, 3]
    x[..., :3] = _cramer(J[..., stance, :][..., :3], b[..., stance] - J[..., stance, 3] * x[..., 3:4])
    Js = J[..., swing, :]
    rest = b[..., swing] - (Js[..., 0] * x[..., 0:1] + Js[..., 1] * x[..., 1:2] + Js[..., 2] * x[..., 2:3]
                            + Js[..., 3] * x[..., 3:4])
    x[..., 4:] = _cramer(Js[..., 4:], rest)
    return x


def _cramer(A: Array, r: Array) -> Array:
    """A^-1 r for (..., 3, 3) and (..., 3): the adjugate over the determinant."""
    a, b_, c = A[..., 0, 0], A[..., 0, 1], A[..., 0, 2]
    d, e, f = A[..., 1, 0], A[..., 1, 1], A[..., 1, 2]
    g, h, i = A[..., 2, 0], A[..., 2, 1], A[..., 2, 2]
    co = (e * i - f * h, f * g - d * i, d * h - e * g)  # cofactors of the first row
    det = a * co[0] + b_ * co[1] + c * co[2]
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    out = np.empty(r.shape)
    out[..., 0] = (co[0] * x + (c * h - b_ * i) * y + (b_ * f - c * e) * z) / det
    out[..., 1] = (co[1] * x + (a * i - c * g) * y + (c * d - a * f) * z) / det
    out[..., 2] = (co[2] * x + (b_ * g - a * h) * y + (a * e - b_ * d) * z) / det
    return out


__all__ = ["SINGULAR_TOL", "jacobian_rate_product", "joint_rates", "task_jacobian", "task_position"]
