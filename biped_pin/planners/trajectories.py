"""Trajectory blends of section 3.4, (3.36)-(3.41), with analytic derivatives.

Every function returns (position, velocity, acceleration) arrays for the
sample times ``t`` [s].
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidDesign

Array = NDArray[np.float64]
Triple = tuple[Array, Array, Array]


def quintic_blend(t: ArrayLike, duration: float) -> Triple:
    """w(t) of (3.37) and its derivatives (3.38) and (3.39) [1, 1/s, 1/s^2].

    w goes from 0 to 1 with zero velocity and acceleration at both ends. (3.39)
    prints the last coefficient of wdd as 12 / t_f^5; the derivative of (3.38)
    is 120 / t_f^5 (docs/errata.md). Outside [0, t_f] w holds its end value.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise InvalidDesign(f"duration = {duration!r} s, expected > 0")
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    inside = (np.asarray(t, dtype=float) >= 0) & (np.asarray(t, dtype=float) <= duration)
    w = 10 * tau**3 - 15 * tau**4 + 6 * tau**5  # (3.37)
    wd = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / duration * inside  # (3.38)
    wdd = (60 * tau - 180 * tau**2 + 120 * tau**3) / duration**2 * inside  # (3.39), corrected
    return w, wd, wdd


def line(t: ArrayLike, duration: float, start: float, end: float) -> Triple:
    """A straight-line move blended by w, (3.36) for y_cg and (3.40) for the foot's x."""
    w, wd, wdd = quintic_blend(t, duration)
    d = end - start
    return start + d * w, d * wd, d * wdd


def parabola_coefficients(start: float, end: float, apex: float, form: str = "apex_max") -> tuple[float, float]:
    """(A, B) of z = A w^2 + B w + z_i (3.41).

    Args:
        start: z_pi [m].
        end: z_pf [m].
        apex: h [m].
        form: ``"printed"``: A = 2(z_pf + z_pi - 2h), B = 4h - z_pf - 3 z_pi, which
            passes through h at w = 1/2, the maximum only when z_pi = z_pf.
            ``"apex_max"`` (default): the parabola through both ends whose maximum
            is h: B = 2(H + sqrt(H (H - D))), A = D - B, with H = h - z_pi and
            D = z_pf - z_pi; equal to the printed form when z_pi = z_pf.

    Raises:
        InvalidDesign: h below an end point (no such parabola), or an unknown form.
    """
    if form == "printed":
        return 2 * (end + start - 2 * apex), 4 * apex - end - 3 * start
    if form != "apex_max":
        raise InvalidDesign(f"form = {form!r}, expected 'apex_max' or 'printed'")
    H, D = apex - start, end - start
    if H < 0 or H < D or (H == 0 and D == 0):
        raise InvalidDesign(
            f"apex h = {apex} m must be above both ends (z_pi = {start} m, z_pf = {end} m)"
        )
    B = 2 * (H + math.sqrt(H * (H - D)))
    return D - B, B


def swing_height(t: ArrayLike, duration: float, start: float, end: float, apex: float,
                 form: str = "apex_max") -> Triple:
    """The swing foot's height z_p(t), a parabola in w, (3.41)."""
    A, B = parabola_coefficients(start, end, apex, form)
    w, wd, wdd = quintic_blend(t, duration)
    return A * w**2 + B * w + start, (2 * A * w + B) * wd, 2 * A * wd**2 + (2 * A * w + B) * wdd
