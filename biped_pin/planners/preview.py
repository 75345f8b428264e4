"""ZMP preview control on the cart-table model, Kajita et al. (2003).

Per horizontal axis, the CoM c at constant height z_c with the jerk u as input,
sampled at T with the input held (the cart-table model, Kajita's (7)-(8)):

    x = (c, c', c''),  x_{k+1} = A x_k + B u_k,  p_k = C x_k = c_k - (z_c / g) c''_k.

The preview controller minimises sum Qe e_k^2 + R du_k^2 with e = p - p_ref
(Katayama's servo form): with P the solution of the discrete Riccati equation
of the system augmented with the summed error (scipy's ``solve_discrete_are``),

    u_k = -Gi sum_{i<=k} e_i - Gx x_k - sum_{j=1}^{N} Gd(j) p_ref_{k+j},

Gd(j) from the closed loop's transpose powers (Kajita's (16)-(20) and Fig. 6:
z_c = 0.814 m, T = 5 ms, Qe = 1, R = 1e-6, a 1.6 s preview).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidDesign

Array = NDArray[np.float64]

KAJITA = {"height": 0.814, "dt": 5e-3, "qe": 1.0, "r": 1e-6, "preview": 1.6}
"""The parameters of Kajita et al. (2003), section 4 and Fig. 6."""


def cart_table(dt: float, height: float, g: float = 9.81) -> tuple[Array, Array, Array]:
    """(A, B, C) of the sampled cart-table model, held jerk, step ``dt`` [s], CoM height [m]."""
    A = np.array([[1.0, dt, dt**2 / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    B = np.array([[dt**3 / 6], [dt**2 / 2], [dt]])
    C = np.array([[1.0, 0.0, -height / g]])
    return A, B, C


@dataclass(frozen=True)
class PreviewGains:
    """Gi (integral), Gx (1, 3) state feedback, Gd (N,) preview gains of future references."""

    gi: float
    gx: Array
    gd: Array
    dt: float
    height: float


def preview_gains(dt: float, height: float, g: float = 9.81, qe: float = 1.0, r: float = 1e-6,
                  preview: float = 1.6) -> PreviewGains:
    """The optimal preview gains (see the module docstring)."""
    from scipy.linalg import solve_discrete_are

    if not (dt > 0 and height > 0 and g > 0 and qe > 0 and r > 0 and preview >= dt):
        raise InvalidDesign(f"dt {dt}, height {height}, g {g}, qe {qe}, r {r}, preview {preview}: expected > 0 "
                            "(preview >= dt)")
    A, B, C = cart_table(dt, height, g)
    At = np.block([[np.eye(1), C @ A], [np.zeros((3, 1)), A]])
    Bt = np.vstack([C @ B, B])
    It = np.array([[1.0], [0.0], [0.0], [0.0]])
    Q = np.zeros((4, 4))
    Q[0, 0] = qe
    P = solve_discrete_are(At, Bt, Q, np.array([[r]]))
    S = float((r + Bt.T @ P @ Bt)[0, 0])
    K = (Bt.T @ P @ At) / S
    Ac = At - Bt @ K
    n = int(round(preview / dt))
    gd = np.empty(n)
    X = -Ac.T @ P @ It
    gd[0] = -K[0, 0]
    for j in range(1, n):
        gd[j] = float((Bt.T @ X)[0, 0]) / S
        X = Ac.T @ X
    return PreviewGains(float(K[0, 0]), K[:, 1:].copy(), gd, dt, height)


@dataclass(frozen=True)
class PreviewPlan:
    """The preview controller's CoM along one axis: state (n, 3) [m, m/s, m/s^2], ZMP (n,) [m]."""

    time: Array
    state: Array
    zmp: Array


def preview_track(gains: PreviewGains, reference: Array, x0: Array | None = None, g: float = 9.81) -> PreviewPlan:
    """Track the ZMP reference (n,) [m], sampled at the gains' dt, from the state ``x0``
    (c [m], c' [m/s], c'' [m/s^2]; at rest above the reference's first point when omitted),
    with no jerk before the start; the reference is held at its last value beyond its end
    (the preview looks past it).

    The law is Katayama's incremental servo law summed from the start,

        u_k = -Gi sum_{i<=k} e_i - Gx (x_k - x_0) - sum_j Gd(j) (p_ref(k+j) - p_ref(j-1)),

    which is the module docstring's summed form with the input held at zero before the
    start. It is translation-invariant (only differences enter), and optimal from rest:
    Kajita's summed form in world coordinates implies an input before the start (the walk
    then depended on where it began, and jerked at its first sample).
    """
    ref = np.asarray(reference, dtype=float)
    x = np.array([ref[0], 0.0, 0.0]) if x0 is None else np.asarray(x0, dtype=float).copy()
    A, B, C = cart_table(gains.dt, gains.height, g)
    N = gains.gd.size
    padded = np.concatenate([ref, np.full(N, ref[-1])])
    # sum_j Gd(j) p_ref(k + j), j = 1..N (gd[0] multiplies p_ref(k + 1) in the servo form),
    # less its value already seen at the start, sum_j Gd(j) p_ref(j - 1)
    future = np.array([gains.gd @ padded[k + 1:k + 1 + N] for k in range(ref.size)]) - gains.gd @ padded[:N]
    start = x.copy()
    states, zmp = np.empty((ref.size, 3)), np.empty(ref.size)
    err = 0.0
    for k in range(ref.size):
        states[k] = x
        zmp[k] = float((C @ x)[0])
        err += zmp[k] - ref[k]
        u = -gains.gi * err - float((gains.gx @ (x - start))[0]) - future[k]
        x = A @ x + B[:, 0] * u
    return PreviewPlan(np.arange(ref.size, dtype=float) * gains.dt, states, zmp)


__all__ = ["KAJITA", "PreviewGains", "PreviewPlan", "cart_table", "preview_gains", "preview_track"]
