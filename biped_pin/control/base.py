"""The controller interface."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]


@dataclass(frozen=True)
class JointReference:
    """A joint-space reference at one instant: q_d [rad], qd_d [rad/s], qdd_d [rad/s^2]."""

    q: Array
    qd: Array
    qdd: Array


def gain_vector(value: ArrayLike, name: str, nv: int = 7, allow_zero: bool = False) -> Array:
    """A per-joint gain vector from a scalar or ``nv`` values; positive (or >= 0)."""
    g = np.broadcast_to(np.asarray(value, dtype=float), (nv,)).copy()
    if not np.all(np.isfinite(g)) or np.any(g < 0) or (not allow_zero and np.any(g == 0)):
        rule = ">= 0" if allow_zero else "> 0"
        raise InvalidParameter(f"gain {name} = {g.tolist()}, expected finite values {rule} (a diagonal positive matrix)")
    return g


class Controller(ABC):
    """A joint tracking law: torque from the sampled state and the reference.

    ``torque`` is called once per control period with increasing ``t``; a law
    with internal state (the PID's integral) updates it there and clears it in
    :meth:`reset`. The torque is the joint torque tau of (2.60) [N m]; the
    motor model turns it into voltages.
    """

    name: str = "controller"
    #: Whether the motor inverse should also compensate the rotor inertia with
    #: the acceleration this law expects (:attr:`expected_acceleration`).
    compensates_motor_inertia: bool = False

    def reset(self) -> None:  # noqa: B027  (a no-op is the right default)
        """Clear internal state before a new run."""

    @abstractmethod
    def torque(self, t: float, q: Array, qd: Array, ref: JointReference) -> Array:
        """Joint torques [N m] at time t [s] for the state (q, qd) and reference."""

    def expected_acceleration(self) -> Array | None:
        """The joint acceleration the last torque was computed for, if the law has one."""
        return None
