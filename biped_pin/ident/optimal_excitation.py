"""An optimised exciting trajectory: the Fourier coefficients that condition the regressor.

Swevers, Ganseman, Tukel, De Schutter and Van Brussel (1997) choose the
coefficients of a periodic trajectory (:func:`biped_pin.ident.excitation.fourier_series`)
to minimise the condition number of the base regressor stacked along one period,
within the robot's joint and actuator limits. Here:

    minimise   log cond(Y_b(q(t_s), qd(t_s), qdd(t_s)))        (A.15), t_s on one period
    subject to qd(0) = 0, qdd(0) = 0                           (it starts at rest, as the robot does)
               |q_j(t_s) - q0_j| <= amplitude                  [rad]
               |V_j(t_s)| <= voltage_share * V_max_j           [V], V from (4.6), (4.10)
               with tau = RNEA(q, qd, qdd) + r^2 Jm qdd + r^2 fm qd, the stance foot bolted

by scipy's SLSQP from the random coefficients of ``seed``. The voltage keeps a
share of the supply for the tracking law's feedback.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidDesign, InvalidParameter
from biped_pin.ident.base import base_parameters
from biped_pin.ident.excitation import FourierCoefficients, fourier_series, random_coefficients
from biped_pin.ident.regressor import stacked
from biped_pin.sim.motor import MotorBank

Array = NDArray[np.float64]
SAMPLES = 100  # points of one period where the regressor is evaluated
LIMIT_SAMPLES = 1000  # and the excursion (densely: between 100 points it passed its bound by 1 %)
VOLTAGE_SAMPLES = 250  # and the voltage (the share keeps a margin; RNEA is the optimisation's cost)
MAX_ITERATIONS = 1000


@dataclass(frozen=True)
class ExcitationDesign:
    """An optimised excitation and what it achieved.

    Attributes:
        coefficients: The optimised Fourier coefficients.
        condition, start_condition: cond(Y_b) over one period after and before [1] (the start,
            random coefficients, need not start at rest).
        largest_excursion: max |q - q0| over the period [rad].
        largest_voltage_share: max |V| / V_max over the period [1].
        iterations: SLSQP's iterations.
    """

    coefficients: FourierCoefficients
    condition: float
    start_condition: float
    largest_excursion: float
    largest_voltage_share: float
    iterations: int


def _voltage(model: pin.Model, data: pin.Data, bank: MotorBank, q: Array, qd: Array, qdd: Array) -> Array:
    """The voltages (N, nv) [V] that drive the bolted robot along (q, qd, qdd): (4.6), (4.10)."""
    tau = np.array([pin.rnea(model, data, a, b, c) for a, b, c in zip(q, qd, qdd)])
    motor = tau + bank.armature * qdd + bank.r**2 * bank.fm * qd
    return motor * bank.Ra / (bank.r * bank.Ka) + bank.Kb * bank.r * qd


def optimise_excitation(robot, *, harmonics: int = 5, frequency: float = 0.2, amplitude: float = 0.25,
                        voltage_share: float = 0.6, seed: int = 0, iterations: int = 200,
                        motors: MotorBank | None = None) -> ExcitationDesign:
    """The Fourier coefficients of least regressor condition number within the limits above.

    Args:
        robot: The thesis robot (its model with the stance foot as the stand's base).
        harmonics: The series' number of harmonics.
        frequency: Its fundamental [Hz] (a period of 1 / frequency s).
        amplitude: Largest excursion of a joint from the robot's standing posture [rad].
        voltage_share: Largest |V| as a share of each motor's supply limit [1].
        seed: The starting coefficients' seed (:func:`~biped_pin.ident.excitation.random_coefficients`).
        iterations: SLSQP's iteration budget.
        motors: The motors (Table 4.1's on 24 V when omitted).

    Raises:
        InvalidParameter: An argument out of its range.
        InvalidDesign: SLSQP stopped outside the limits (too few iterations).
    """
    if not (isinstance(harmonics, int) and 1 <= harmonics <= 20 and 0 < frequency <= 10 and 0 < amplitude <= 1.0
            and 0 < voltage_share <= 1 and isinstance(iterations, int) and 1 <= iterations <= MAX_ITERATIONS):
        raise InvalidParameter(f"harmonics {harmonics!r}, frequency {frequency!r} Hz, amplitude {amplitude!r} rad, "
                               f"voltage_share {voltage_share!r}, iterations {iterations!r}: expected 1-20 harmonics, "
                               f"0 < frequency <= 10, 0 < amplitude <= 1, 0 < share <= 1, 1-{MAX_ITERATIONS} iterations")
    from scipy.optimize import minimize

    model = robot.model
    data = model.createData()
    bank = MotorBank() if motors is None else motors
    vmax = bank.v_max if np.all(np.isfinite(bank.v_max)) else np.full(model.nv, np.inf)
    base = base_parameters(model)
    n = model.nv
    t = np.arange(SAMPLES) / (SAMPLES * frequency)  # one period [s]
    t_limits = np.arange(LIMIT_SAMPLES) / (LIMIT_SAMPLES * frequency)
    t_volts = t_limits[::LIMIT_SAMPLES // VOLTAGE_SAMPLES]
    start = random_coefficients(n, harmonics, amplitude, seed)

    def unpack(x: Array) -> FourierCoefficients:
        a, b = x.reshape(2, n, harmonics)
        return FourierCoefficients(a, b, frequency)

    def motion(x: Array, times: Array = t):
        return fourier_series(unpack(x), robot.q0, times)

    def log_condition(x: Array) -> float:
        q, qd, qdd = motion(x)
        sv = np.linalg.svd(base.columns(stacked(model, q, qd, qdd)), compute_uv=False)
        return float(np.log(sv[0] / max(sv[-1], 1e-300)))

    def limits(x: Array) -> Array:
        excursion = amplitude - np.abs(motion(x, t_limits)[0] - robot.q0)
        if np.all(np.isinf(vmax)):
            return excursion.ravel()
        share = 1.0 - np.abs(_voltage(model, data, bank, *motion(x, t_volts))) / (voltage_share * vmax)
        return np.concatenate([excursion.ravel(), share.ravel()])

    def at_rest(x: Array) -> Array:
        q, qd, qdd = fourier_series(unpack(x), robot.q0, np.zeros(1))
        return np.concatenate([qd[0], qdd[0]])

    x0 = np.concatenate([start.a.ravel(), start.b.ravel()])
    sol = minimize(log_condition, x0, method="SLSQP", options={"maxiter": iterations, "ftol": 1e-6},
                   constraints=[{"type": "ineq", "fun": limits}, {"type": "eq", "fun": at_rest}])
    if not (np.all(limits(sol.x) >= -1e-6) and np.all(np.abs(at_rest(sol.x)) <= 1e-6)):
        raise InvalidDesign(f"the excitation's optimisation ended outside its limits after {sol.nit} iterations "
                               f"({sol.message}); give it more iterations (now {iterations})")
    x = sol.x
    q, qd, qdd = motion(x, t_limits)
    volts = _voltage(model, data, bank, q, qd, qdd)  # at every point, not only the constrained ones
    return ExcitationDesign(unpack(x), float(np.exp(log_condition(x))), float(np.exp(log_condition(x0))),
                            float(np.abs(q - robot.q0).max()), float((np.abs(volts) / vmax).max()), int(sol.nit))


__all__ = ["ExcitationDesign", "optimise_excitation"]
