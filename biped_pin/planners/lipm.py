"""The inverted pendulum on a torsional-spring foot, section 3.3, Table 3.1.

The whole robot is a point mass M at the tip of a massless rod of length l,
standing on a foot of inertia J2 whose contact with the floor is a linear
torsional spring Kr. theta is the rod's angle, phi the foot's; the CoG's
forward position is x_cg = l theta (3.18).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_pin.checks import check_fields
from biped_pin.errors import InvalidDesign

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SpringFootPendulum:
    """The simplified model of Fig. 3.3.

    Attributes:
        mass: M, the robot's total mass [kg].
        length: l, the pendulum's length, the CoG height above the ankle [m].
        foot_inertia: J2, the foot's moment of inertia [kg m^2].
        spring_stiffness: Kr, the foot-floor torsional spring [N m/rad].
        gravity: g [m/s^2].
    """

    mass: float = 16.5
    length: float = 0.75
    foot_inertia: float = 0.002
    spring_stiffness: float = 1500.0
    gravity: float = 9.8

    def __post_init__(self) -> None:
        check_fields(self, ("mass", "length", "foot_inertia", "spring_stiffness", "gravity"), "pendulum", InvalidDesign)

    @property
    def rod_inertia(self) -> float:
        """M l^2, the "momento de inercia del péndulo" of Table 3.1 [kg m^2]."""
        return self.mass * self.length**2

    @property
    def coefficients(self) -> tuple[float, float, float]:
        """(a1, a2, b1) of (3.22): a1 [1/(m s^2)], a2 [1/s^2], b1 [1/m]."""
        M, l, J2, Kr, g = self.mass, self.length, self.foot_inertia, self.spring_stiffness, self.gravity
        den = M * l**2 + J2
        return M * g / den, (M * g * l - Kr) / den, -M * l**2 / (l * den)

    def state_space(self) -> tuple[Array, Array]:
        """(A, b) of (3.22), state x = (x_cg, xd_cg, phi, phid), input u = xdd_cg."""
        a1, a2, b1 = self.coefficients
        A = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], [a1, 0.0, a2, 0.0]])
        b = np.array([0.0, 1.0, 0.0, b1])
        return A, b

    def output_matrix(self, output: str = "reaction_torque") -> Array:
        """c of (3.23): ``"reaction_torque"`` y = tau_R = -Kr phi (3.33), or ``"cog"`` y = x_cg."""
        if output == "reaction_torque":
            return np.array([0.0, 0.0, -self.spring_stiffness, 0.0])
        if output == "cog":
            return np.array([1.0, 0.0, 0.0, 0.0])
        raise InvalidDesign(f"output = {output!r}, expected 'reaction_torque' or 'cog'")

    def linear_derivative(self, x: ArrayLike, u: float) -> Array:
        """dx/dt of the linear model (3.22)."""
        A, b = self.state_space()
        return A @ np.asarray(x, dtype=float) + b * u

    def nonlinear_derivative(self, x: ArrayLike, u: float) -> Array:
        """dx/dt of (3.9)-(3.10) with the CoG acceleration u = l thetadd as the input.

        With thetadd = u / l, (3.10) gives
        phidd = (M g l sin(theta + phi) - Kr phi - M l u) / (M l^2 + J2).
        """
        xc, xd, phi, phid = np.asarray(x, dtype=float)
        M, l, J2, Kr, g = self.mass, self.length, self.foot_inertia, self.spring_stiffness, self.gravity
        phidd = (M * g * l * math.sin(xc / l + phi) - Kr * phi - M * l * u) / (M * l**2 + J2)
        return np.array([xd, u, phid, phidd])

    def reaction_torque(self, phi: ArrayLike) -> Array:
        """tau_R = -Kr phi (3.15) [N m]."""
        return -self.spring_stiffness * np.asarray(phi, dtype=float)

    def zmp(self, phi: ArrayLike) -> Array:
        """ZMP d = -tau_R / (M g) (3.16), from the ankle, along x [m]."""
        return -self.reaction_torque(phi) / (self.mass * self.gravity)

    def ankle_torque(self, x: ArrayLike, u: float) -> float:
        """tau of (3.9) applied at the ankle for state x and input u [N m]."""
        xc, _, phi, _ = np.asarray(x, dtype=float)
        phidd = self.nonlinear_derivative(x, u)[3]
        M, l, g = self.mass, self.length, self.gravity
        return float(M * l**2 * (u / l + phidd) - M * g * l * math.sin(xc / l + phi))

    def equilibrium(self, x_cg: float) -> Array:
        """The equilibrium of (3.22) with u = 0 and the CoG at x_cg: phi = -a1 x_cg / a2."""
        a1, a2, _ = self.coefficients
        if a2 == 0.0:
            raise InvalidDesign("Kr = M g l: the linear model has no isolated equilibrium")
        return np.array([x_cg, 0.0, -a1 * x_cg / a2, 0.0])


def controllability_matrix(A: ArrayLike, b: ArrayLike) -> Array:
    """[b, A b, A^2 b, A^3 b] of the pair (A, b)."""
    A, b = np.asarray(A, dtype=float), np.asarray(b, dtype=float).reshape(-1)
    cols = [b]
    for _ in range(A.shape[0] - 1):
        cols.append(A @ cols[-1])
    return np.column_stack(cols)


def observability_matrix(A: ArrayLike, c: ArrayLike) -> Array:
    """O = [c; c A; c A^2; c A^3] of (3.30)."""
    A, c = np.asarray(A, dtype=float), np.asarray(c, dtype=float).reshape(-1)
    rows = [c]
    for _ in range(A.shape[0] - 1):
        rows.append(rows[-1] @ A)
    return np.vstack(rows)
