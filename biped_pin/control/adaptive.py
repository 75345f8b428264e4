"""Slotine and Li's adaptive tracking law on the regressor of Appendix A, (A.15).

With e = q - q_d, the reference velocity qd_r = qd_d - Lambda e, qdd_r = qdd_d
- Lambda e' and the sliding variable s = qd - qd_r = e' + Lambda e:

    tau = Y(q, qd, qd_r, qdd_r) theta_hat - K_D s,     theta_hat' = -Gamma Y^T s

Y is the mixed regressor, H(q) qdd_r + C(q, qd) qd_r + g(q) = Y theta with the
Christoffel C (:func:`biped_pin.ident.regressor.mixed_regressor`), on the base
parameters (:mod:`biped_pin.ident.base`). Along the robot (2.60), with the
skew symmetry of Hdot - 2C (Appendix A), the function

    V = 1/2 s^T H s + e^T Lambda K_D e + 1/2 theta_tilde^T Gamma^-1 theta_tilde

(the thesis's (2.72) with s in place of qd and Lambda K_D as Kp, plus the
parameter error) has V' = -e'^T K_D e' - e^T Lambda K_D Lambda e <= 0: the
tracking error converges, and the estimate moves only along what the motion
excites. The rotor inertias r^2 Jm are the motors' data, known: the motor
inverse compensates them at qdd_r (``expected_acceleration``), and the back-EMF
and friction at qd, so the links see tau.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from biped_pin.control.base import Array, Controller, JointReference, gain_vector
from biped_pin.errors import InvalidParameter


class SlotineLi(Controller):
    """The adaptive law, started from the parameters of ``model`` (a table you do not trust).

    Args:
        model: The Pinocchio model whose parameters the estimate starts from.
        lam: Diagonal of Lambda [1/s].
        kd: Diagonal of K_D [N m s/rad].
        gamma: Adaptation gain: a scalar or one value per base parameter (Gamma diagonal);
            0 switches the adaptation off (the same law on the fixed starting table).
        base: The base parameters (:func:`biped_pin.ident.base.base_parameters` of ``model`` by default).
    """

    name = "adaptive (Slotine-Li)"
    compensates_motor_inertia = True

    def __init__(self, model: pin.Model, lam: ArrayLike = 50.0, kd: ArrayLike = 50.0, gamma: ArrayLike = 2.0,
                 base=None):
        from biped_pin.ident.base import base_parameters
        from biped_pin.ident.regressor import parameters

        self.model, self.data = model, model.createData()
        self.lam = gain_vector(lam, "lam", model.nv)
        self.kd = gain_vector(kd, "kd", model.nv)
        self.base = base_parameters(model) if base is None else base
        self.theta0 = self.base.of(parameters(model))
        g = np.broadcast_to(np.asarray(gamma, dtype=float), self.theta0.shape).copy()
        if not np.all(np.isfinite(g)) or np.any(g < 0):
            raise InvalidParameter(f"gamma = {gamma!r}, expected finite values >= 0 (0: no adaptation)")
        self.gamma = g
        self.restart()

    def reset(self) -> None:
        """A new phase begins (its time from 0): the estimate carries over, as it must
        over a walk's steps; :meth:`restart` goes back to the starting table.
        """
        self._t: float | None = None
        self._qdd_r: Array | None = None
        self.s: Array | None = None

    def restart(self) -> None:
        """Back to the starting table, before a new experiment."""
        self.theta = self.theta0.copy()
        self.reset()

    def sliding(self, q: Array, qd: Array, ref: JointReference) -> tuple[Array, Array, Array, Array]:
        """(e, s, qd_r, qdd_r) at the state and reference."""
        e, ed = q - ref.q, qd - ref.qd
        qd_r, qdd_r = ref.qd - self.lam * e, ref.qdd - self.lam * ed
        return e, ed + self.lam * e, qd_r, qdd_r

    def torque(self, t: float, q: Array, qd: Array, ref: JointReference) -> Array:
        from biped_pin.ident.regressor import mixed_regressor

        _, s, qd_r, qdd_r = self.sliding(q, qd, ref)
        Y = self.base.columns(mixed_regressor(self.model, self.data, q, qd, qd_r, qdd_r))
        tau = Y @ self.theta - self.kd * s
        if self._t is not None and t > self._t:
            self.theta = self.theta - (t - self._t) * self.gamma * (Y.T @ s)  # explicit Euler of the update law
        self._t, self._qdd_r, self.s = t, qdd_r, s
        return tau

    def expected_acceleration(self) -> Array | None:
        return self._qdd_r

    def lyapunov(self, q: Array, qd: Array, ref: JointReference, theta_true: Array, H: Array) -> float:
        """V of the module docstring at this state [J], with the true base parameters and the
        inertia matrix H (the rotor inertias included) the plant has.
        """
        e, s, _, _ = self.sliding(q, qd, ref)
        dt = self.theta - theta_true
        if np.any(self.gamma == 0):
            raise InvalidParameter("the Lyapunov function needs Gamma > 0 (gamma = 0 is the law without adaptation)")
        return float(0.5 * s @ H @ s + e @ (self.lam * self.kd * e) + 0.5 * dt @ (dt / self.gamma))


__all__ = ["SlotineLi"]
