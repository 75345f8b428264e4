"""PD (2.71), PD with gravity compensation (2.75) and PID (2.76)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from biped_pin.control.base import Array, Controller, JointReference, gain_vector


class PD(Controller):
    """tau = -Kv qd_err - Kp q_err, (2.71), with q_err = q - q_d (2.70).

    Args:
        kp: Diagonal of Kp [N m/rad].
        kv: Diagonal of Kv [N m s/rad].
    """

    name = "PD"

    def __init__(self, kp: ArrayLike, kv: ArrayLike):
        self.kp = gain_vector(kp, "kp")
        self.kv = gain_vector(kv, "kv")

    def torque(self, t: float, q: Array, qd: Array, ref: JointReference) -> Array:
        return -self.kv * (qd - ref.qd) - self.kp * (q - ref.q)


class PDGravity(PD):
    """tau = -Kp q_err - Kv qd_err + g(q), (2.75), g from the model it is given."""

    name = "PD + gravity"

    def __init__(self, kp: ArrayLike, kv: ArrayLike, model: pin.Model):
        super().__init__(kp, kv)
        self.model = model
        self.data = model.createData()

    def torque(self, t: float, q: Array, qd: Array, ref: JointReference) -> Array:
        g = pin.computeGeneralizedGravity(self.model, self.data, q)
        return super().torque(t, q, qd, ref) + g


class PID(PD):
    """tau = -Kp q_err - Kv qd_err - Ki int q_err dt, (2.76).

    The integral is accumulated once per call by the rectangle rule over the
    time since the previous call, and cleared by :meth:`reset`.
    """

    name = "PID"

    def __init__(self, kp: ArrayLike, kv: ArrayLike, ki: ArrayLike):
        super().__init__(kp, kv)
        self.ki = gain_vector(ki, "ki", allow_zero=True)
        self.reset()

    def reset(self) -> None:
        self.integral = np.zeros_like(self.kp)
        self._t_prev: float | None = None

    def torque(self, t: float, q: Array, qd: Array, ref: JointReference) -> Array:
        err = q - ref.q
        if self._t_prev is not None:
            self.integral = self.integral + err * (t - self._t_prev)
        self._t_prev = t
        return super().torque(t, q, qd, ref) - self.ki * self.integral
