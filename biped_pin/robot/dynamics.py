"""Joint-space dynamics of the single-support phase, section 2.5.

The model is (2.60): H(q) qdd + C(q, qd) qd + D qd + g(q) = tau, with every
term computed by Pinocchio on the URDF: H by CRBA, C by Pinocchio's Coriolis
matrix (which satisfies Hdot - 2C skew, Property A.1.2), g by the generalized
gravity, inverse dynamics by RNEA and forward dynamics by ABA. Torques are in
[N m], angles in [rad].
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.checks import vector
from biped_pin.errors import InvalidInput

Array = NDArray[np.float64]


def mass_matrix(robot: pin.RobotWrapper, q: ArrayLike) -> Array:
    """Inertia matrix H(q) (2.62), 7 x 7, symmetric [kg m^2]."""
    qv = vector(q, "q", robot.model.nv)
    H = pin.crba(robot.model, robot.data, qv)
    return np.triu(H) + np.triu(H, 1).T


def coriolis_matrix(robot: pin.RobotWrapper, q: ArrayLike, qd: ArrayLike) -> Array:
    """Coriolis and centrifugal matrix C(q, qd), (2.56)-(2.59) [N m s/rad]."""
    qv = vector(q, "q", robot.model.nv)
    qdv = vector(qd, "qd", robot.model.nv)
    return np.array(pin.computeCoriolisMatrix(robot.model, robot.data, qv, qdv))


def gravity(robot: pin.RobotWrapper, q: ArrayLike) -> Array:
    """Gravity torques g(q) = dP/dq, (2.52)-(2.53) [N m]."""
    qv = vector(q, "q", robot.model.nv)
    return np.array(pin.computeGeneralizedGravity(robot.model, robot.data, qv))


def friction_matrix(coefficients: ArrayLike | float = 0.0, nv: int = 7) -> Array:
    """Viscous friction matrix D of the Rayleigh function (2.50) [N m s/rad].

    The thesis gives no values; the default is no joint friction (the motors'
    friction enters through (4.14) instead).

    Args:
        coefficients: One coefficient for every joint, or a vector of ``nv``.
        nv: Number of joints.
    """
    c = np.broadcast_to(np.asarray(coefficients, dtype=float), (nv,)).copy()
    if not np.all(np.isfinite(c)) or np.any(c < 0):
        raise InvalidInput(f"friction coefficients {c.tolist()} must be finite and >= 0")
    return np.diag(c)


def _damping(D: ArrayLike | None, qd: Array) -> Array:
    if D is None:
        return np.zeros_like(qd)
    Dm = np.asarray(D, dtype=float)
    if Dm.shape != (qd.size, qd.size) or not np.all(np.isfinite(Dm)):
        raise InvalidInput(f"D has shape {Dm.shape}, expected a finite ({qd.size}, {qd.size}) matrix")
    return Dm @ qd


def inverse_dynamics(
    robot: pin.RobotWrapper, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, D: ArrayLike | None = None
) -> Array:
    """Joint torques tau of (2.60) for a motion (RNEA, plus D qd) [N m]."""
    n = robot.model.nv
    qv, qdv, qddv = vector(q, "q", n), vector(qd, "qd", n), vector(qdd, "qdd", n)
    return np.array(pin.rnea(robot.model, robot.data, qv, qdv, qddv)) + _damping(D, qdv)


def forward_dynamics(
    robot: pin.RobotWrapper, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, D: ArrayLike | None = None
) -> Array:
    """Joint accelerations qdd of (2.60) under torques tau (ABA) [rad/s^2]."""
    n = robot.model.nv
    qv, qdv, tauv = vector(q, "q", n), vector(qd, "qd", n), vector(tau, "tau", n)
    return np.array(pin.aba(robot.model, robot.data, qv, qdv, tauv - _damping(D, qdv)))


def kinetic_energy(robot: pin.RobotWrapper, q: ArrayLike, qd: ArrayLike) -> float:
    """Kinetic energy K = qd^T H qd / 2, (2.45) [J]."""
    qdv = vector(qd, "qd", robot.model.nv)
    return float(0.5 * qdv @ mass_matrix(robot, q) @ qdv)


def potential_energy(robot: pin.RobotWrapper, q: ArrayLike) -> float:
    """Potential energy P of the moving links, (2.47) [J] (zero at the sole's height)."""
    qv = vector(q, "q", robot.model.nv)
    return float(pin.computePotentialEnergy(robot.model, robot.data, qv))
