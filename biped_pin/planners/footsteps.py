"""Footsteps and the support timeline of a walk (pure numerics).

A footstep is a sole's pose on the floor (x, y [m], yaw [rad]) and its side.
The timeline alternates double supports (both soles down, ``ds`` s) and single
supports (the stance sole down while the other swings to its next footstep,
``ss`` s), starting and ending in double support; each support carries its
polygon on the floor: the stance sole's, or the convex hull of both.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Footstep:
    """A sole on the floor: ``side`` ("right"/"left"), position x, y [m], heading yaw [rad].

    A walk's per-step timing, where given: ``duration`` [s], the single support in which
    this sole swings to its footstep, and ``ds_duration`` [s], the double support after it
    lands (the gait's when None; the last footstep's is the gait's last double support).
    """

    side: str
    x: float
    y: float
    yaw: float = 0.0
    duration: float | None = None
    ds_duration: float | None = None

    def __post_init__(self) -> None:
        for name in ("duration", "ds_duration"):
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                                  or v <= 0):
                raise InvalidParameter(f"footstep {name} = {v!r} s, expected a finite number > 0 or None")

    def polygon(self, local: Array) -> Array:
        """The sole's polygon (K, 2) from its own frame to the floor [m]."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.asarray(local, dtype=float) @ np.array([[c, s], [-s, c]]) + [self.x, self.y]


def _check(**values: float) -> None:
    for name, v in values.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InvalidParameter(f"{name} = {v!r}, expected a finite number")


def straight(right: Footstep, left: Footstep, n: int, length: float, first: str = "left") -> list[Footstep]:
    """n steps straight ahead from the standing feet, each foot ``length`` [m] past the other,
    and a last step that brings the feet side by side again (n + 1 footsteps).
    """
    _check(length=length)
    if n < 1:
        raise InvalidParameter(f"n = {n}, expected at least one step")
    feet = {"right": right, "left": left}
    side, out = first, []
    for k in range(n + 1):
        other = feet["left" if side == "right" else "right"]
        ahead = 0.0 if k == n else length
        step = Footstep(side, other.x + ahead * math.cos(other.yaw), feet[side].y + ahead * math.sin(other.yaw),
                        other.yaw)
        out.append(step)
        feet[side] = step
        side = "left" if side == "right" else "right"
    return out


def side_steps(right: Footstep, left: Footstep, n: int, width: float) -> list[Footstep]:
    """n side steps of ``width`` [m] (positive: to the left), the leading foot first, then the other."""
    _check(width=width)
    lead, trail = ("left", "right") if width > 0 else ("right", "left")
    feet = {"right": right, "left": left}
    out = []
    for _ in range(n):
        for side in (lead, trail):
            f = feet[side]
            feet[side] = Footstep(side, f.x, f.y + width, f.yaw)
            out.append(feet[side])
    return out


def to_target(right: Footstep, left: Footstep, x: float, y: float, yaw: float, max_length: float = 0.2,
              max_yaw: float = 0.3, spacing: float | None = None, max_steps: int | None = None) -> list[Footstep]:
    """Footsteps to a target pose of the feet's midpoint (x, y [m], yaw [rad]): the path
    straight from the midpoint to the target, the heading turned evenly, no step longer
    than ``max_length`` [m] nor turning more than ``max_yaw`` [rad]; the feet ``spacing``
    [m] apart (their current spacing by default), side by side at the end. A target that
    takes more than ``max_steps`` steps (changes of support) is refused before any is made.
    """
    _check(x=x, y=y, yaw=yaw, max_length=max_length, max_yaw=max_yaw)
    if max_length <= 0 or max_yaw <= 0:
        raise InvalidParameter(f"max_length = {max_length}, max_yaw = {max_yaw}: expected > 0")
    w = math.hypot(left.x - right.x, left.y - right.y) if spacing is None else spacing
    mx, my, myaw = (right.x + left.x) / 2, (right.y + left.y) / 2, (right.yaw + left.yaw) / 2
    dist, turn = math.hypot(x - mx, y - my), yaw - myaw
    n = max(1, math.ceil(dist / max_length), math.ceil(abs(turn) / max_yaw))
    if max_steps is not None and 2 * n - 1 > max_steps:
        raise InvalidParameter(f"the target takes {2 * n - 1:.3g} steps, more than max_steps = {max_steps}")
    out, side = [], "left" if turn >= 0 else "right"
    for k in range(1, 2 * n + 1):
        s = min(1.0, math.ceil(k / 2) / n)
        cx, cy, cyaw = mx + s * (x - mx), my + s * (y - my), myaw + s * turn
        sign = 1.0 if side == "left" else -1.0
        out.append(Footstep(side, cx - sign * w / 2 * math.sin(cyaw), cy + sign * w / 2 * math.cos(cyaw), cyaw))
        side = "left" if side == "right" else "right"
    return out


@dataclass(frozen=True)
class Support:
    """One support phase: [start, end) [s], ``phase`` ("ds", "ss-right", "ss-left"), its
    polygon on the floor (K, 2) [m] and the ZMP reference: the polygon's centroid in single
    support; in double support from one sole's centre to the other's along the quintic
    blend of (3.37), over the phase's second half when ``late`` (the first support: a
    preview controller then has half of it to prepare).
    """

    start: float
    end: float
    phase: str
    polygon: Array
    zmp_from: Array
    zmp_to: Array
    late: bool = False


def timeline(right: Footstep, left: Footstep, steps: Sequence[Footstep], ss: float, ds: float,
             sole: Array, sole_left: Array | None = None, first_ds: float | None = None,
             last_ds: float | None = None) -> list[Support]:
    """The supports of a walk along ``steps`` from the standing feet (see the module docstring).

    Args:
        right: The standing right footstep.
        left: The standing left footstep.
        steps: The footsteps, in order.
        ss: Single-support duration [s] (> 0).
        ds: Double-support duration [s] (> 0).
        sole: The soles' polygon in its own frame (K, 2) [m] (the right one's when ``sole_left`` is given).
        sole_left: The left sole's, if it differs.
        first_ds: The first double support's duration [s] (``ds`` by default): the
            standstill a preview controller needs to prepare (about its preview time).
        last_ds: The last double support's duration [s] (``ds`` by default): the weight back
            onto both feet, the ZMP to their midpoint.
    """
    from scipy.spatial import ConvexHull

    _check(ss=ss, ds=ds)
    if ss <= 0 or ds <= 0:
        raise InvalidParameter(f"ss = {ss} s, ds = {ds} s: expected > 0")
    for name, v in (("first_ds", first_ds), ("last_ds", last_ds)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0):
            raise InvalidParameter(f"{name} = {v!r} s, expected a finite number > 0 or None")
    polys = {"right": np.asarray(sole, dtype=float), "left": np.asarray(sole if sole_left is None else sole_left)}
    feet = {"right": right, "left": left}

    def hull() -> Array:
        P = np.vstack([feet[s].polygon(polys[s]) for s in ("right", "left")])
        return P[ConvexHull(P).vertices]

    def centre(f: Footstep) -> Array:
        return f.polygon(polys[f.side]).mean(axis=0)

    t, out = 0.0, []
    mid = (centre(right) + centre(left)) / 2
    first = centre(feet["left" if steps and steps[0].side == "right" else "right"]) if steps else mid
    d0 = ds if first_ds is None else first_ds
    out.append(Support(t, t + d0, "ds", hull(), mid, first, late=True))
    t += d0
    for k, step in enumerate(steps):
        stance = "left" if step.side == "right" else "right"
        c = centre(feet[stance])
        out.append(Support(t, t + ss, f"ss-{stance}", feet[stance].polygon(polys[stance]), c, c))
        t += ss
        feet[step.side] = step
        nxt = centre(step) if k + 1 < len(steps) else (centre(feet["right"]) + centre(feet["left"])) / 2
        d = ds if k + 1 < len(steps) or last_ds is None else last_ds
        out.append(Support(t, t + d, "ds", hull(), c, nxt))
        t += d
    return out


def zmp_reference(supports: Sequence[Support], time: Array) -> Array:
    """The ZMP reference at ``time`` [s] (n, 2): constant in single support, linear in double support."""
    out = np.empty((time.size, 2))
    for s in supports:
        sel = (time >= s.start) & (time < s.end)
        u = (time[sel] - s.start) / (s.end - s.start)
        if s.late:
            u = np.clip(2 * u - 1, 0.0, 1.0)
        w = (10 * u**3 - 15 * u**4 + 6 * u**5)[:, None]
        out[sel] = (1 - w) * s.zmp_from + w * s.zmp_to
    out[time >= supports[-1].end] = supports[-1].zmp_to
    return out


__all__ = ["Footstep", "Support", "side_steps", "straight", "timeline", "to_target", "zmp_reference"]
