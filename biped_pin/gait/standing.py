"""Where each sole stood: its contact spans in a contact plant's log, from touchdown to lift-off.

A sole's contact span runs from its first sample of a double support or of its own single
support to its last before it swings (or the log's end). Within it the sole is on the
floor where it presses (a normal force; NaN, a plant that cannot split the wrench, is taken
as pressing) and in the air elsewhere: a landing a few ticks late, a bounce, a sole about to
leave. From its touchdown (the span's first pressing sample) it is judged where it presses
(how far it has slid, how far it is tilted) and everywhere (how far it has risen off the
floor); every return onto the floor after time in the air is a landing. The verdict
(:mod:`biped_pin.gait.verdict`) applies the thresholds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
LEGS = ("right", "left")


@dataclass(frozen=True)
class Standing:
    """The soles' spans, right then left (N, 2) each.

    Attributes:
        slide: How far the sole is from where it stood at its touchdown [m]: its frame's
            or its farthest corner's distance (with the polygons), where it presses after
            the touchdown; 0 elsewhere.
        tilt: The sole's tilt [rad] where it presses after the touchdown; 0 elsewhere.
        rise: Its lowest corner's height above the lowest it stood since the touchdown [m]
            (0 without the polygons and before the touchdown).
        waiting: In its span before its touchdown (a landing not made yet) (N, 2).
        since: How long [s] the sample is into its sole's span (0 outside any) (N, 2).
        landings: (sample, sole) of every return onto the floor after time in the air,
            the first touchdowns included, not the soles standing at the log's start.
    """

    slide: Array
    tilt: Array
    rise: Array
    waiting: NDArray[np.bool_]
    since: Array
    landings: list[tuple[int, int]]


def tilt_of(R: Array) -> Array:
    """Angle between a sole's normal and the vertical [rad] (rotation matrices (..., 3, 3))."""
    return np.arccos(np.clip(R[..., 2, 2], -1.0, 1.0))


def standing_soles(log, soles: tuple[Array, Array] | None = None) -> Standing:
    """The spans of :mod:`the module docstring <biped_pin.gait.standing>` in ``log``
    (:class:`~biped_pin.gait.log.WalkLog`); ``soles``: each sole's polygon in its own frame,
    (K, 2) [m] (``Biped.support_polygon``).
    """
    n = log.time.size
    slide, tilt, rise, since = (np.zeros((n, 2)) for _ in range(4))
    waiting = np.zeros((n, 2), dtype=bool)
    landings: list[tuple[int, int]] = []
    for j, leg in enumerate(LEGS):
        on = (log.phase == "ds") | (log.phase == f"ss-{leg}")
        T = log.sole_placement[:, j]
        pressed = on & ~(log.sole_force[:, j, 2] <= 0.0)
        P = None if soles is None else np.asarray(soles[j], dtype=float)
        begins = np.flatnonzero(on & ~np.concatenate(([False], on[:-1])))
        ends = np.flatnonzero(on & ~np.concatenate((on[1:], [False]))) + 1
        for b, e in zip(begins, ends):
            since[b:e, j] = log.time[b:e] - log.time[b]
            down = np.flatnonzero(pressed[b:e])
            if down.size == 0:
                waiting[b:e, j] = True  # never on the floor in its span
                continue
            k0 = int(b + down[0])
            waiting[b:k0, j] = True
            back = k0 + np.flatnonzero(pressed[k0 + 1:e] & ~pressed[k0:e - 1]) + 1  # returns after a bounce
            landings += [(k, j) for k in ([k0] if k0 > 0 else []) + [int(k) for k in back]]
            span, at = slice(k0, e), pressed[k0:e]
            d = np.linalg.norm(T[span, :2, 3] - T[k0, :2, 3], axis=1)
            if P is not None:  # a sole turning in place slides at its corners
                corners = T[span, None, :2, 3] + np.einsum("nab,kb->nka", T[span, :2, :2], P)  # (n, K, 2) [m]
                d = np.maximum(d, np.linalg.norm(corners - corners[:1], axis=2).max(axis=1))
                z = T[span, 2, 3] + (T[span, 2, :2] @ P.T).min(axis=1)  # the lowest corner's height [m]
                rise[span, j] = z - np.minimum.accumulate(z)
            slide[span, j] = np.where(at, d, 0.0)
            tilt[span, j] = np.where(at, tilt_of(T[span, :3, :3]), 0.0)
    return Standing(slide, tilt, rise, waiting, since, sorted(landings))


__all__ = ["LEGS", "Standing", "standing_soles", "tilt_of"]
