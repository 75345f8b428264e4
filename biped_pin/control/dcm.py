"""A divergent-component-of-motion (capture point) stabiliser on the measured CoM.

On the linear inverted pendulum of height z (omega = sqrt(g / z) [1/s]) the CoM c
and the ZMP p obey c'' = omega^2 (c - p). Its divergent component
xi = c + c' / omega moves as xi' = omega (xi - p): the ZMP pushes it, the
convergent part follows it. The plan gives c_ref(t) and its ZMP
p_ref = c_ref - c_ref'' / omega^2. The stabiliser commands the ZMP

    p* = p_ref + (1 + k_xi / omega) (xi - xi_ref)            (Englsberger et al. 2015)

so that the DCM's error obeys e' = -k_xi e, and asks the whole-body QP for the CoM
acceleration c''* = omega^2 (c - p*) that realises p* (horizontal). The QP keeps the
real CoP in the soles, so a p* outside the support is the closest the feet can give.
With k_xi = 0 there is no feedback at all: p* = p_ref + (xi - xi_ref) only keeps the
DCM's error where the disturbance put it, so the robot walks the plan displaced.
The height is tracked by a PD on the plan's.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]


class DcmStabiliser:
    """The law of the module docstring.

    Args:
        height: The pendulum's height z above the floor [m] (omega = sqrt(g / z)).
        gravity: g [m/s^2].
        k_dcm: k_xi, the DCM error's convergence rate [1/s]; 0 switches the feedback off.
        kp_z, kv_z: The height's PD gains [1/s^2, 1/s].
    """

    def __init__(self, height: float, gravity: float = 9.81, k_dcm: float = 3.0, kp_z: float = 100.0,
                 kv_z: float = 20.0):
        for name, value in (("height", height), ("gravity", gravity)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InvalidParameter(f"{name} = {value!r}, expected a finite number > 0")
        if not (isinstance(k_dcm, (int, float)) and math.isfinite(k_dcm) and k_dcm >= 0):
            raise InvalidParameter(f"k_dcm = {k_dcm!r} 1/s, expected a finite number >= 0")
        self.omega = math.sqrt(gravity / height)  # [1/s]
        self.k_dcm, self.kp_z, self.kv_z = float(k_dcm), float(kp_z), float(kv_z)

    def dcm(self, c: Array, cd: Array) -> Array:
        """xi = c + c' / omega [m] (horizontal, (2,))."""
        return c[:2] + cd[:2] / self.omega

    def zmp_command(self, c: Array, cd: Array, c_ref: Array, cd_ref: Array, cdd_ref: Array) -> Array:
        """p* [m] (2,) of the module docstring."""
        p_ref = c_ref[:2] - cdd_ref[:2] / self.omega**2
        return p_ref + (1.0 + self.k_dcm / self.omega) * (self.dcm(c, cd) - self.dcm(c_ref, cd_ref))

    def com_acceleration(self, c: Array, cd: Array, c_ref: Array, cd_ref: Array, cdd_ref: Array) -> Array:
        """c''* [m/s^2] (3,): omega^2 (c - p*) horizontally, the height's PD vertically."""
        out = np.empty(3)
        out[:2] = self.omega**2 * (c[:2] - self.zmp_command(c, cd, c_ref, cd_ref, cdd_ref))
        out[2] = cdd_ref[2] + self.kv_z * (cd_ref[2] - cd[2]) + self.kp_z * (c_ref[2] - c[2])
        return out


__all__ = ["DcmStabiliser"]
