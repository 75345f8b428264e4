"""An exciting motion: the thesis robot on a test stand, every joint on a Fourier series.

A walk moves the joints along one family of postures, so some base parameters
barely act on its torques (the torso's and pelvis's rotational inertias: the
stacked regressor is ill conditioned, docs/identification.md). The classical
remedy (Swevers et al. 1997) is a periodic exciting trajectory,

    q_j(t) = q0_j + sum_k (a_jk sin(k w t) + b_jk (cos(k w t) - 1)),

here with random coefficients of a given total amplitude, tracked by a law with
the stance foot bolted to the stand (the welded plant, the thesis's base): a
log :func:`biped_pin.ident.identify.identify` reads like a walk's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FourierCoefficients:
    """q_j(t) = q0_j + sum_k (a_jk sin(k w t) + b_jk (cos(k w t) - 1)), w = 2 pi frequency.

    Attributes:
        a, b: (nv, harmonics) [rad].
        frequency: The fundamental [Hz].
    """

    a: Array
    b: Array
    frequency: float


def random_coefficients(nv: int, harmonics: int, amplitude: float, seed: int, frequency: float = 0.2
                        ) -> FourierCoefficients:
    """Uniform random coefficients scaled so that each joint's sum of |coefficients| (its
    largest possible excursion) is ``amplitude`` [rad].
    """
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(-1, 1, (2, nv, harmonics))
    scale = amplitude / (np.abs(a).sum(axis=1) + np.abs(b).sum(axis=1))
    return FourierCoefficients(a * scale[:, None], b * scale[:, None], frequency)


def fourier_series(c: FourierCoefficients, q0: Array, t: Array) -> tuple[Array, Array, Array]:
    """(q [rad], qd [rad/s], qdd [rad/s^2]) of the series at the times t [s], each (N, nv)."""
    w = 2 * np.pi * c.frequency * np.arange(1, c.a.shape[1] + 1)  # [rad/s]
    S, C = np.sin(np.outer(t, w)), np.cos(np.outer(t, w))
    q = q0 + S @ c.a.T + (C - 1) @ c.b.T
    qd = (C * w) @ c.a.T - (S * w) @ c.b.T
    qdd = -(S * w**2) @ c.a.T - (C * w**2) @ c.b.T
    return q, qd, qdd


def fourier_reference(q0: Array, duration: float, dt: float = 1e-3, harmonics: int = 5,
                      frequency: float = 0.2, amplitude: float = 0.2, seed: int = 0,
                      coefficients: FourierCoefficients | None = None):
    """A :class:`~biped_pin.sim.welded.JointTrajectory` of the Fourier series above.

    Args:
        q0: The posture it moves about [rad].
        duration: [s].
        dt: Sample period [s].
        harmonics: Number of harmonics.
        frequency: The fundamental [Hz].
        amplitude: Each joint's sum of |coefficients| [rad]: its largest excursion.
        seed: The coefficients' random seed.
        coefficients: Given coefficients (:func:`biped_pin.ident.optimal_excitation.optimise_excitation`'s),
            instead of random ones (then harmonics, frequency, amplitude and seed are theirs).
    """
    from biped_pin.sim.welded import JointTrajectory

    if not (duration > 0 and dt > 0 and harmonics >= 1 and frequency > 0 and amplitude >= 0):
        raise InvalidParameter(f"duration {duration}, dt {dt}, harmonics {harmonics}, frequency {frequency}, "
                               f"amplitude {amplitude}: expected positive values")
    c = random_coefficients(q0.size, harmonics, amplitude, seed, frequency) if coefficients is None else coefficients
    t: Array = np.arange(int(round(duration / dt)) + 1, dtype=float) * dt
    q, qd, qdd = fourier_series(c, q0, t)
    return JointTrajectory(t, q, qd, qdd)


def exciting_log(robot, duration: float = 10.0, controller: str = "ct", seed: int = 0,
                 amplitude: float = 0.2, dt: float = 1e-3, coefficients: FourierCoefficients | None = None):
    """The thesis robot on its stand tracking :func:`fourier_reference` about (4.15), as a
    :class:`~biped_pin.gait.log.WalkLog` (welded plant, Table 4.1's motors). The stand holds
    the foot, so the record is kept whole; its verdict is what a floor would say (the ZMP
    leaves the sole: on a floor it would tip). ``coefficients``: an optimised design's
    (:func:`biped_pin.ident.optimal_excitation.optimise_excitation`) instead of random ones.
    """
    from biped_pin.control.gains import thesis_controllers
    from biped_pin.gait.record import build_log
    from biped_pin.gait.verdict import Criteria
    from biped_pin.sim.held import WeldedPlant
    from biped_pin.sim.plant import PlannedPhase

    ref = fourier_reference(robot.q0, duration, dt, seed=seed, amplitude=amplitude, coefficients=coefficients)
    phase = PlannedPhase(1, "ss-right", "first", 0.0, ref, np.zeros((ref.time.size, 3)))
    law = thesis_controllers(robot)[controller] if isinstance(controller, str) else controller
    run = WeldedPlant().run(robot, [phase], law, None, dt)
    return build_log(robot, [phase], run, law.name, "welded", [], Criteria(plane="sagittal"), end_at_verdict=False)


__all__ = ["FourierCoefficients", "exciting_log", "fourier_reference", "fourier_series", "random_coefficients"]
