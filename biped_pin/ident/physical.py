"""A physically consistent fit of the base parameters.

A body is physical when its pseudo-inertia matrix

    J = [[Sigma, h], [h^T, m]],  Sigma = tr(I)/2 1 - I,  h = m c

is positive semidefinite (Wensing, Kim and Slotine 2017: this implies m >= 0,
the rotational inertia about the CoM positive semidefinite and the triangle
inequalities). Here J = L L^T with L lower triangular and its diagonal the
exponential of a free parameter (the log-Cholesky parametrisation of Rucker
and Wensing 2022), and the rotor inertias and frictions are squares: every
value of the free parameters is a physical robot, and scipy's least_squares
fits them to the estimate in the metric of its standard errors. The
unconstrained estimate is called physical when the consistent fit lies within
its 95 % interval of every estimated base parameter.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from biped_pin.ident.base import BaseParameters
from biped_pin.ident.regressor import parameters

Array = NDArray[np.float64]
_TRIL = np.tril_indices(4)
MAX_EVALUATIONS = 2000  # of the consistent fit's residual


def _pseudo(theta10: Array) -> Array:
    m, h = theta10[0], theta10[1:4]
    ixx, ixy, iyy, ixz, iyz, izz = theta10[4:]
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    J = np.zeros((4, 4))
    J[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = h
    J[3, 3] = m
    return J


def _theta(J: Array) -> Array:
    S = J[:3, :3]
    inertia = np.trace(S) * np.eye(3) - S
    return np.array([J[3, 3], *J[:3, 3], inertia[0, 0], inertia[0, 1], inertia[1, 1], inertia[0, 2],
                     inertia[1, 2], inertia[2, 2]])


def to_free(theta: Array, n_bodies: int, floor: float = 1e-6) -> Array:
    """Free parameters of a (nearly) physical theta: each pseudo-inertia lifted to at least
    ``floor`` [kg m^2] in its smallest eigenvalue, then factored.
    """
    out = []
    for b in range(n_bodies):
        J = _pseudo(theta[10 * b:10 * b + 10])
        w, V = np.linalg.eigh(J)
        L = np.linalg.cholesky((V * np.maximum(w, floor)) @ V.T)
        L[np.diag_indices(4)] = np.log(np.diag(L))
        out.append(L[_TRIL])
    return np.concatenate(out)


def from_free(phi: Array, n_bodies: int) -> Array:
    """theta of free parameters (always physical)."""
    out = []
    for b in range(n_bodies):
        L = np.zeros((4, 4))
        L[_TRIL] = phi[10 * b:10 * b + 10]
        L[np.diag_indices(4)] = np.exp(np.diag(L))
        out.append(_theta(L @ L.T))
    return np.concatenate(out)


def free_jacobian(phi: Array, n_bodies: int) -> Array:
    """d theta / d phi (10 n, 10 n), block diagonal: theta is linear in J = L L^T."""
    out = np.zeros((10 * n_bodies, 10 * n_bodies))
    rows, cols = _TRIL
    for b in range(n_bodies):
        L = np.zeros((4, 4))
        L[_TRIL] = phi[10 * b:10 * b + 10]
        L[np.diag_indices(4)] = np.exp(np.diag(L))
        for k, (i, j) in enumerate(zip(rows, cols)):
            dL = np.zeros((4, 4))
            dL[i, j] = L[i, j] if i == j else 1.0  # d exp(x) / dx = exp(x) on the diagonal
            out[10 * b:10 * b + 10, 10 * b + k] = _theta(dL @ L.T + L @ dL.T)
    return out


def is_physical_body(theta10: Array, tol: float = 1e-12) -> bool:
    """Whether one body's ten parameters have a positive semidefinite pseudo-inertia."""
    return bool(np.linalg.eigvalsh(_pseudo(np.asarray(theta10, dtype=float))).min() >= -tol)


def consistent_fit(model, base: BaseParameters, estimate: Array, std: Array, interval: Array
                   ) -> tuple[Array, bool]:
    """(theta_b of the physical robot nearest the estimate, each difference in units of its
    standard error; whether the estimate is physical: that robot within ``interval`` of every
    estimate). Where the error bars are missing (NaN) or zero, 1e-9 of the estimate is the unit.
    """
    from scipy.optimize import least_squares

    nb = model.njoints - 1
    B = base.matrix()
    n_motor = B.shape[1] - 10 * nb
    floor = 1e-9 * np.abs(estimate) + 1e-12  # a noise-free fit's error bars are 0
    unit = np.sqrt(np.where(np.isfinite(std), std, 0.0) ** 2 + floor**2)
    Li = np.diag(1.0 / unit)  # whitening: ||Li (theta_b - estimate)||

    def full(x: Array) -> Array:
        th = from_free(x[:10 * nb], nb)
        return np.concatenate([th, x[10 * nb:] ** 2]) if n_motor else th

    def residual(x: Array) -> Array:
        return Li @ (B @ full(x) - estimate)

    LB = Li @ B

    def jacobian(x: Array) -> Array:
        d = free_jacobian(x[:10 * nb], nb)
        if n_motor:
            d = np.block([[d, np.zeros((10 * nb, n_motor))], [np.zeros((n_motor, 10 * nb)), np.diag(2 * x[10 * nb:])]])
        return LB @ d

    x0 = to_free(parameters(model), nb)
    if n_motor:
        x0 = np.concatenate([x0, np.full(n_motor, 0.1)])
    sol = least_squares(residual, x0, jac=jacobian, method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        max_nfev=MAX_EVALUATIONS)
    theta_b = B @ full(sol.x)
    reach = np.where(np.isfinite(interval), interval, 0.0)
    ok = bool(np.all(np.abs(theta_b - estimate) <= reach + 1e-6 * np.abs(estimate) + 1e-9))
    return theta_b, ok


__all__ = ["consistent_fit", "free_jacobian", "from_free", "is_physical_body", "to_free"]
