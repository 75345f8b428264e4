"""Where the swing sole lands, from the measured DCM: step adjustment for push recovery.

A push moves the divergent component of motion xi (:mod:`biped_pin.control.dcm`) off
its plan by e. Within a single support the ankle can hold the CoP at most ``room``
[m] from the plan's ZMP, so on the pendulum the error at touchdown, T seconds away, is
(xi' = omega (xi - p), the CoP at its limit)

    e_T = e + (exp(omega T) - 1) (e - clip(e, -room, room)),

e where the ankle alone can hold it. The swing sole lands e_T further along (the
capture point moved with the error), limited to ``reach`` and, towards the stance
foot, to ``inward``; at touchdown the whole plan (its CoM, its later footholds) is
shifted by the same amount, so that the DCM's error is absorbed into where the walk
now is, in the manner of Englsberger et al. (2015) and Caron's LIPM walking
controller. The swing sole's target moves smoothly (the quintic blend of (3.37)) from
where it lifted off to where it now lands.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
REACH = (0.1, 0.2)  # [m] the largest adjustment, forward and sideways
INWARD = 0.1  # [m] the largest adjustment towards the stance foot (less where the soles are close: inward_limit)
CLEARANCE = 0.01  # [m] the least gap a swing sole landing inward leaves to its stance sole


def inward_limit(distance: float, width: float, clearance: float = CLEARANCE, cap: float = INWARD) -> float:
    """How far [m] a swing sole may land inward of its plan: soles ``distance`` [m] apart
    (centres, across the walk), each ``width`` [m] wide, keep ``clearance`` [m] between
    them; at most ``cap`` [m].
    """
    return float(min(cap, max(distance - width - clearance, 0.0)))


def blend(s: float) -> tuple[float, float, float]:
    """The quintic 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] and its first two derivatives in s."""
    s = min(max(s, 0.0), 1.0)
    return (s**3 * (10 - 15 * s + 6 * s**2), 30 * s**2 * (1 - s) ** 2, 60 * s * (1 - s) * (1 - 2 * s))


class StepAdjuster:
    """The landing rule of the module docstring.

    Args:
        omega: The pendulum's rate sqrt(g / z) [1/s].
        room: How far (x, y) the ankle can move the CoP from the plan's ZMP [m].
        reach: The largest adjustment (x, y) [m] (:data:`REACH`).
        inward: The largest adjustment towards the stance foot [m] (a swing sole does
            not cross its stance sole).
    """

    def __init__(self, omega: float, room: Array, reach: tuple[float, float] = REACH, inward: float = INWARD):
        self.omega, self.room, self.inward = float(omega), np.asarray(room, float), float(inward)
        self.reach = np.asarray(reach, float)
        self.offset = np.zeros(2)  # [m] the plan's shift: its CoM and its later footholds
        self.placed = {"right": np.zeros(2), "left": np.zeros(2)}  # [m] each sole's shift where it stands

    def landing(self, error: Array, remaining: float, swing: str) -> Array:
        """The adjustment [m] (2,) of the swing sole's landing for a DCM error ``error`` [m]
        with ``remaining`` [s] of single support left.
        """
        e = np.asarray(error, float)
        grow = math.expm1(self.omega * max(remaining, 0.0))
        d = np.clip(e + grow * (e - np.clip(e, -self.room, self.room)), -self.reach, self.reach)
        outward = 1.0 if swing == "left" else -1.0  # the left sole's outside is +y
        if d[1] * outward < -self.inward:
            d[1] = -self.inward * outward
        return d

    def swing_shift(self, swing: str, adjust: Array, s: float, duration: float) -> tuple[Array, Array, Array]:
        """The swing target's shift [m], its rate [m/s] and acceleration [m/s^2] (each (2,))
        at fraction ``s`` of a single support of ``duration`` [s].
        """
        b, db, ddb = blend(s)
        span = self.offset + adjust - self.placed[swing]
        return self.placed[swing] + b * span, db / duration * span, ddb / duration**2 * span

    def touchdown(self, swing: str, adjust: Array) -> None:
        """The swing sole landed ``adjust`` [m] off the shifted plan: the plan follows it."""
        self.offset = self.offset + adjust
        self.placed[swing] = self.offset.copy()


__all__ = ["CLEARANCE", "INWARD", "REACH", "StepAdjuster", "blend", "inward_limit"]
