"""Does it walk? The physical verdict of a walk, from whatever its plant could observe.

A walk ``walks``, or it fails first in one of these ways, at a time:

- ``diverged``: a non-finite state, or a tracking error past ``Criteria.tracking``;
- ``falls``: the torso point (the base for a floating robot) leaves its height band;
- ``tips``: a sole rotates about one of its edges (toe, heel, inner, outer). A
  contact plant sees the stance sole tilt; the welded, constrained and ideal
  plants hold the soles flat by construction, so there the ZMP leaving the real
  support polygon is the tipping (the foot would rotate about that edge);
- ``slips``: the stance sole slides more than ``Criteria.slip_distance``, or (a
  plant that holds the soles) the friction ratio |F_t| / F_z it needs exceeds
  the floor's friction;
- ``lifts``: the stance sole's normal force reaches zero (the ground would have to pull);
- ``scuffs``: a sole passes below the floor by more than ``Criteria.floor_tolerance``,
  or a foot lands tilted by more than ``Criteria.landing_tilt``.

The first failure in time is the verdict; at equal times the order above decides.
A run that diverges is ``diverged`` whatever came before (the detail says what
did): its earlier signals may be the blow-up's first symptoms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_pin.checks import check_fields
from biped_pin.errors import InvalidParameter
from biped_pin.robot.support import to_sole_frame

Array = NDArray[np.float64]

KINDS = ("walks", "diverged", "falls", "tips", "slips", "lifts", "scuffs", "unreachable")
"""Every verdict a walk can get."""


@dataclass(frozen=True)
class Criteria:
    """The thresholds of the verdict.

    Attributes:
        friction: The floor's friction coefficient mu (Coulomb) [-].
        slip_distance: How far a stance sole may slide before it slips [m].
        tilt: How far a stance sole may rotate off the floor before it tips [rad].
        floor_tolerance: How far a sole may pass below the floor [m].
        landing_tilt: How tilted a foothold may land [rad].
        tracking: The largest joint tracking error before the walk has diverged [rad].
        torso_band: The torso point's height may change by this fraction of its start.
        plane: ``"3d"`` judges tipping in the sole's polygon; ``"sagittal"`` only
            at the heel and toe (the thesis's planar criterion, (3.4)-(3.5)).
    """

    friction: float = 1.0
    slip_distance: float = 0.005
    tilt: float = 0.05
    floor_tolerance: float = 0.001
    landing_tilt: float = 0.02
    tracking: float = 0.5
    torso_band: float = 0.5
    plane: str = "3d"

    def __post_init__(self) -> None:
        check_fields(self, ("friction", "slip_distance", "tilt", "floor_tolerance", "landing_tilt", "tracking",
                            "torso_band"), "criteria", InvalidParameter)
        if self.plane not in ("3d", "sagittal"):
            raise InvalidParameter(f"criteria plane = {self.plane!r}, expected '3d' or 'sagittal'")


@dataclass(frozen=True)
class Verdict:
    """The verdict: ``kind`` (one of :data:`KINDS`), the first failure's ``time`` [s]
    (NaN for ``walks``) and what failed (``detail``).
    """

    kind: str
    time: float
    detail: str

    def __str__(self) -> str:
        if self.kind == "walks":
            return "walks"
        return f"{self.kind} ({self.detail}) at t = {self.time:.3f} s"


def _tilt(R: Array) -> Array:
    """Angle between a sole's normal and the vertical [rad], (N,)."""
    return np.arccos(np.clip(R[..., 2, 2], -1.0, 1.0))


def friction_needed(phase: NDArray[np.str_], sole_force: Array, ground_force: Array) -> Array:
    """|F_t| / F_z of the stance sole (the total in double support) per sample; inf where F_z <= 0."""
    n = phase.size
    F = ground_force.copy()
    for j, leg in enumerate(("right", "left")):
        sel = phase == f"ss-{leg}"
        F[sel] = sole_force[sel, j]
    ft, fz = np.hypot(F[:, 0], F[:, 1]), F[:, 2]
    out = np.full(n, np.inf)
    np.divide(ft, fz, out=out, where=fz > 0)
    return out


def judge(log, criteria: Criteria, contact: bool) -> Verdict:
    """The verdict of a walk log (:class:`~biped_pin.gait.log.WalkLog`).

    Args:
        log: The walk.
        criteria: The thresholds.
        contact: True when the plant simulated real contact (the soles free to
            tilt, slide and lift); False for plants that hold the soles.
    """
    t, n = log.time, log.time.size
    fails: list[tuple[int, int, str, str]] = []  # (sample, priority, kind, detail)

    def first(kind: str, mask: NDArray[np.bool_], detail) -> None:
        if np.any(mask):
            k = int(np.argmax(mask))
            fails.append((k, KINDS.index(kind), kind, detail(k) if callable(detail) else detail))

    finite = np.isfinite(log.q).all(axis=1) & np.isfinite(log.qd).all(axis=1)
    err = np.abs(log.tracking_error()).max(axis=1)
    first("diverged", ~finite | (err > criteria.tracking),
          lambda k: "non-finite state" if not finite[k] else f"tracking error {err[k]:.3g} rad")
    names = list(log.landmark_names)
    top = log.landmarks[:, names.index("torso_point" if "torso_point" in names else "base"), 2]
    z0 = top[0]
    first("falls", finite & (np.abs(top - z0) > criteria.torso_band * abs(z0)),
          lambda k: f"torso point at z = {top[k]:.3f} m, started at {z0:.3f} m")
    ss = np.char.startswith(log.phase.astype(str), "ss-")
    stance_j = np.where(log.phase == "ss-left", 1, 0)
    stance_T = log.sole_placement[np.arange(n), stance_j]
    if contact:
        tilt = _tilt(stance_T[:, :3, :3])
        first("tips", ss & (tilt > criteria.tilt),
              lambda k: f"{log.phase[k][3:]} sole, {_tilt_edge(stance_T[k], log.phase[k][3:])}, tilted {tilt[k]:.3f} rad")
        slide = np.zeros(n)
        for i in np.unique(log.step_index):
            sel = (log.step_index == i) & ss
            if sel.any():
                p0 = stance_T[np.argmax(sel), :2, 3]
                slide[sel] = np.linalg.norm(stance_T[sel, :2, 3] - p0, axis=1)
        first("slips", slide > criteria.slip_distance,
              lambda k: f"{log.phase[k][3:]} sole slid {slide[k] * 1e3:.1f} mm")
    else:
        margin = log.zmp_margin if criteria.plane == "3d" else log.sagittal_margin
        first("tips", finite & np.isfinite(margin) & (margin < 0),
              lambda k: f"{_sole_name(log.phase[k])}, {_zmp_edge(log, k, criteria.plane)}, "
                        f"ZMP {-margin[k] * 1e3:.1f} mm outside")
        mu = log.friction_needed
        first("slips", finite & ~log.lifted & (mu > criteria.friction),
              lambda k: f"{_sole_name(log.phase[k])} needs friction {mu[k]:.2f} > {criteria.friction:g}")
    fz = np.where(ss, log.sole_force[np.arange(n), stance_j, 2], log.ground_force[:, 2])
    first("lifts", finite & (log.lifted | (fz <= 0)), lambda k: f"{_sole_name(log.phase[k])}, normal force "
                                                                f"{fz[k]:.1f} N")
    low = log.sole_placement[:, :, 2, 3].min(axis=1)
    first("scuffs", finite & (low < -criteria.floor_tolerance), lambda k: f"a sole {-low[k] * 1e3:.1f} mm below the floor")
    starts = np.flatnonzero(np.diff(log.step_index)) + 1
    landing = np.zeros(n, dtype=bool)
    land_tilt = _tilt(stance_T[:, :3, :3])
    for s in starts:
        landing[s] = bool(ss[s] and land_tilt[s] > criteria.landing_tilt)
    first("scuffs", finite & landing, lambda k: f"{log.phase[k][3:]} foot landed tilted {land_tilt[k]:.3f} rad")
    if not fails:
        return Verdict("walks", float("nan"), "")
    diverged = [f for f in fails if f[2] == "diverged"]
    if diverged:
        # A run that diverges is judged diverged: what it showed before may be the
        # blow-up's first symptoms (a ground that pulls, a sole through the floor).
        at, _, kind, detail = diverged[0]
        earlier = [f for f in fails if f[0] < at]
        if earlier:
            e = min(earlier)
            detail += f"; before it, {e[2]} at t = {t[e[0]]:.3f} s ({e[3]})"
        return Verdict(kind, float(t[at]), detail)
    at, _, kind, detail = min(fails)
    return Verdict(kind, float(t[at]), detail)


def _sole_name(phase: str) -> str:
    return "both soles" if phase == "ds" else f"{phase[3:]} sole"


def _zmp_edge(log, k: int, plane: str) -> str:
    """Which edge the ZMP passed: toe, heel, inner or outer (outer: away from the other foot)."""
    ph = str(log.phase[k])
    if ph == "ds":
        p = log.zmp[k, :2] - log.sole_placement[k, :, :2, 3].mean(axis=0)
        return ("toe" if p[0] > 0 else "heel") if abs(p[0]) >= abs(p[1]) or plane == "sagittal" else "side"
    leg = ph[3:]
    j = 0 if leg == "right" else 1
    p = to_sole_frame(log.zmp[k], log.sole_placement[k, j])
    if plane == "sagittal" or log.sagittal_margin[k] <= log.lateral_margin[k]:
        return "toe" if p[0] > 0 else "heel"
    outward = -1.0 if leg == "right" else 1.0
    return "outer edge" if p[1] * outward > 0 else "inner edge"


def _tilt_edge(T: Array, leg: str) -> str:
    """The edge a tilted sole rotates about, from the vertical's lean in the sole frame:
    pitched toe-down it leans to the sole's -x; rolled about its -y edge, to +y.
    """
    n_local = T[:3, :3].T @ np.array([0.0, 0.0, 1.0])  # world vertical in sole axes
    if abs(n_local[0]) >= abs(n_local[1]):
        return "toe" if n_local[0] < 0 else "heel"
    pivot_minus_y = n_local[1] > 0
    outer_is_minus_y = leg == "right"
    return "outer edge" if pivot_minus_y == outer_is_minus_y else "inner edge"


__all__ = ["KINDS", "Criteria", "Verdict", "friction_needed", "judge"]
