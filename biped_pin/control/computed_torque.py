"""Computed torque, (2.64)-(2.69)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from biped_pin.control.base import Array, Controller, JointReference, gain_vector


class ComputedTorque(Controller):
    """tau = H(q) y + C(q, qd) qd + D qd + g(q) (2.64), y = qdd_d - Kv qd_err - Kp q_err (2.66)-(2.68).

    The law uses the model it is given, so a perturbed model studies parameter
    uncertainty (the thesis's remark after (2.70)). With the exact model the
    error obeys (2.69): e'' + Kv e' + Kp e = 0.

    Args:
        model: The Pinocchio model the law believes in (its armature included).
        kp: Diagonal of Kp [1/s^2].
        kv: Diagonal of Kv [1/s].
        damping: Diagonal of D the law compensates [N m s/rad] (default none).
    """

    name = "computed torque"
    compensates_motor_inertia = True

    def __init__(self, model: pin.Model, kp: ArrayLike, kv: ArrayLike, damping: ArrayLike = 0.0):
        self.model = model
        self.data = model.createData()
        self.kp = gain_vector(kp, "kp")
        self.kv = gain_vector(kv, "kv")
        self.damping = gain_vector(damping, "damping", allow_zero=True)
        self._y: Array | None = None

    def torque(self, t: float, q: Array, qd: Array, ref: JointReference) -> Array:
        y = ref.qdd - self.kv * (qd - ref.qd) - self.kp * (q - ref.q)
        self._y = y
        # RNEA(q, qd, y) = H y + C qd + g in one pass.
        return np.array(pin.rnea(self.model, self.data, q, qd, y)) + self.damping * qd

    def expected_acceleration(self) -> Array | None:
        return self._y
