"""Does it walk? The physical verdict of a walk, from whatever its plant could observe.

A walk ``walks``, or it fails first in one of these ways, at a time:

- ``diverged``: a blow-up the plant saw (MuJoCo's warnings), a non-finite state, a
  tracking error past ``Criteria.tracking``, a ground force past
  ``Criteria.ground_force`` times the robot's weight, or a joint moving faster than
  ``Criteria.joint_speed`` between two samples (no motor does: the state jumped);
- ``saturates``: an actuator at its limit (:class:`Limits`): a motor at its supply
  voltage or a joint torque at its effort limit (the law asked for more than it got)
  in a plant that cannot fail physically (welded, constrained, ideal); in a contact
  plant the saturated effort is applied and the physics shows what the shortfall
  does. In every plant, a joint faster than its velocity limit;
- ``falls``: the torso point (the base for a floating robot) leaves its height band;
- ``tips``: a sole rotates about one of its edges (toe, heel, inner, outer). A
  contact plant sees a standing sole tilt (the stance sole, or either in double
  support, where it presses from its touchdown to its lift-off:
  :mod:`biped_pin.gait.standing`); the welded, constrained and ideal plants hold the
  soles flat by construction, so there the ZMP leaving the real support polygon is the
  tipping (the foot would rotate about that edge);
- ``slips``: a standing sole (its frame, or any corner of its polygon where given)
  presses more than ``Criteria.slip_distance`` from where it stood at its touchdown (in
  double support too), or (a plant that holds the soles) the friction ratio
  |F_t| / F_z it needs exceeds the floor's friction;
- ``lifts``: the stance sole's normal force reaches zero (the ground would have to
  pull; a stance sole still landing within ``Criteria.late_landing`` of its span's start
  is not yet counted, the other sole may carry the robot), or (a contact plant, the
  soles' polygons given) a standing sole's lowest corner rises more than
  ``Criteria.lift_height`` above the lowest it stood since its touchdown (in double
  support too: the whole sole has left the floor; a tipping sole keeps its edge down);
- ``scuffs``: a sole passes below the floor by more than ``Criteria.floor_tolerance``,
  or a foot lands tilted by more than ``Criteria.landing_tilt`` (in a contact plant,
  each time it comes back onto the floor).

The first failure in time is the verdict; at equal times the order above decides.
Nothing after it counts: a robot that tips and then hits the floor hard ``tips``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_pin.checks import check_fields
from biped_pin.errors import InvalidParameter
from biped_pin.gait.standing import standing_soles, tilt_of
from biped_pin.robot.support import to_sole_frame

Array = NDArray[np.float64]

KINDS = ("walks", "diverged", "saturates", "falls", "tips", "slips", "lifts", "scuffs", "unreachable")
"""Every verdict a walk can get."""


@dataclass(frozen=True)
class Criteria:
    """The thresholds of the verdict.

    Attributes:
        friction: The floor's friction coefficient mu (Coulomb) [-].
        slip_distance: How far a standing sole may slide, from touchdown to lift-off, before
            it slips [m].
        tilt: How far a standing sole may rotate off the floor before it tips [rad].
        lift_height: How far a standing sole's lowest corner may rise above the lowest it
            stood since its touchdown before the sole has left the floor [m].
        late_landing: How long [s] into its contact span a stance sole may still be landing
            (no normal force yet) before its single support counts it as lifted.
        floor_tolerance: How far a sole may pass below the floor [m].
        landing_tilt: How tilted a foothold may land [rad].
        tracking: The largest joint tracking error before the walk has diverged [rad].
        torso_band: The torso point's height may change by this fraction of its start.
        ground_force: The largest ground force, in multiples of the robot's weight [-],
            before the walk has diverged (a running human's impacts peak near 3).
        joint_speed: The fastest a joint may move between two samples before the
            state has jumped [rad/s] (100 rad/s: 6 times the no-load speed of
            Table 4.1's motor at 24 V, 2.7 times G1's fastest joint limit).
        plane: ``"3d"`` judges tipping in the sole's polygon; ``"sagittal"`` only
            at the heel and toe (the thesis's planar criterion, (3.4)-(3.5)).
    """

    friction: float = 1.0
    slip_distance: float = 0.005
    tilt: float = 0.05
    lift_height: float = 0.005
    late_landing: float = 0.05
    floor_tolerance: float = 0.001
    landing_tilt: float = 0.02
    tracking: float = 0.5
    torso_band: float = 0.5
    ground_force: float = 10.0
    joint_speed: float = 100.0
    plane: str = "3d"

    def __post_init__(self) -> None:
        check_fields(self, ("friction", "slip_distance", "tilt", "lift_height", "late_landing", "floor_tolerance",
                            "landing_tilt", "tracking", "torso_band", "ground_force", "joint_speed"), "criteria",
                     InvalidParameter)
        if self.plane not in ("3d", "sagittal"):
            raise InvalidParameter(f"criteria plane = {self.plane!r}, expected '3d' or 'sagittal'")


@dataclass(frozen=True)
class Limits:
    """What the actuators can give, per actuated joint (None: no such limit).

    Attributes:
        names: The joints' names (nu,).
        voltage: The motors' supply voltage [V] (nu,): the thesis robot's motors.
        torque: The joint torque limit [N m] (nu,): the model's ``effortLimit``.
        speed: The joint velocity limit [rad/s] (nu,): the model's ``velocityLimit``.
    """

    names: tuple[str, ...]
    voltage: Array | None = None
    torque: Array | None = None
    speed: Array | None = None


SATURATED = 1.0 - 1e-9
"""An effort at this fraction of its limit or beyond is saturated (the plants clip exactly at the limit)."""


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


def judge(log, criteria: Criteria, contact: bool, *, weight: float | None = None, limits: Limits | None = None,
          failure: tuple[float, str] | None = None, soles: tuple[Array, Array] | None = None) -> Verdict:
    """The verdict of a walk log (:class:`~biped_pin.gait.log.WalkLog`).

    Args:
        log: The walk.
        criteria: The thresholds.
        contact: True when the plant simulated real contact (the soles free to
            tilt, slide and lift); False for plants that hold the soles.
        weight: The robot's weight [N] (the ground-force check; none without it).
        limits: The actuators' limits (``saturates``; none without them).
        failure: (time [s], what) of a blow-up the plant saw (it stopped there).
        soles: The right and left soles' polygons in their own frames, (K, 2) each [m]
            (``Biped.support_polygon``): a contact plant's soles lifting off the floor is
            judged with them, not without.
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
    if weight is not None and weight > 0:
        force = np.linalg.norm(log.ground_force, axis=1)
        first("diverged", ~(force <= criteria.ground_force * weight),
              lambda k: f"ground force {force[k]:.4g} N, {force[k] / weight:.3g} times the robot's weight"
              if np.isfinite(force[k]) else "a non-finite ground force (the law's torques or the state went bad)")
    nu = log.tau.shape[1]
    if n > 1:
        speed = np.zeros((n, nu))
        speed[1:] = np.abs(np.diff(log.q[:, -nu:], axis=0)) / np.diff(t)[:, None]
        speed[1:][log.mirrored[1:] != log.mirrored[:-1]] = 0.0  # a change of base relabels q (2.39)-(2.40)
        fast = speed.max(axis=1)
        first("diverged", fast > criteria.joint_speed,
              lambda k: f"joint {_joint(limits, int(np.argmax(speed[k])))} moved {fast[k] * (t[k] - t[k - 1]):.3g} rad "
                        f"in {(t[k] - t[k - 1]) * 1e3:.3g} ms")
    if limits is not None:
        _saturation(log, limits, first, efforts=not contact)
    names = list(log.landmark_names)
    top = log.landmarks[:, names.index("torso_point" if "torso_point" in names else "base"), 2]
    z0 = top[0]
    first("falls", finite & (np.abs(top - z0) > criteria.torso_band * abs(z0)),
          lambda k: f"torso point at z = {top[k]:.3f} m, started at {z0:.3f} m")
    ss = np.char.startswith(log.phase.astype(str), "ss-")
    stance_j = np.where(log.phase == "ss-left", 1, 0)
    if contact:
        stood = standing_soles(log, soles)
        slide, tilt, rise = stood.slide, stood.tilt, stood.rise
        tilted = tilt > criteria.tilt
        first("tips", np.any(tilted, axis=1), lambda k: _tip_detail(log, k, tilted[k], tilt[k]))
        slid = slide > criteria.slip_distance
        first("slips", np.any(slid, axis=1), lambda k: _slip_detail(log, k, slid[k], slide[k]))
    else:
        margin = log.zmp_margin if criteria.plane == "3d" else log.sagittal_margin
        first("tips", finite & np.isfinite(margin) & (margin < 0),
              lambda k: f"{_sole_name(log.phase[k])}, {_zmp_edge(log, k, criteria.plane)}, "
                        f"ZMP {-margin[k] * 1e3:.1f} mm outside")
        mu = log.friction_needed
        first("slips", finite & ~log.lifted & (mu > criteria.friction),
              lambda k: f"{_sole_name(log.phase[k])} needs friction {mu[k]:.2f} > {criteria.friction:g}")
    fz = np.where(ss, log.sole_force[np.arange(n), stance_j, 2], log.ground_force[:, 2])
    if contact:  # a stance sole still landing, within the allowance: the other may carry the robot
        i = np.arange(n)
        late = ss & stood.waiting[i, stance_j] & (stood.since[i, stance_j] <= criteria.late_landing + 1e-9)  # [s]
        fz = np.where(late, log.ground_force[:, 2], fz)
    first("lifts", finite & (log.lifted | (fz <= 0)), lambda k: f"{_sole_name(log.phase[k])}, normal force "
                                                                f"{fz[k]:.1f} N")
    if contact and soles is not None:
        risen = rise > criteria.lift_height
        first("lifts", np.any(risen, axis=1), lambda k: _rise_detail(log, k, risen[k], rise[k]))
    low = log.sole_placement[:, :, 2, 3].min(axis=1)
    first("scuffs", finite & (low < -criteria.floor_tolerance), lambda k: f"a sole {-low[k] * 1e3:.1f} mm below the floor")
    # A foot lands at its touchdown: in a contact plant each time it comes back onto the floor
    # after time in the air; in the others (the soles held where planned) where a single
    # support starts on it and where the double support after the other's starts.
    landing = np.zeros(n, dtype=bool)
    land_j = stance_j.copy()
    if contact:
        for k, j in stood.landings:
            landing[k], land_j[k] = True, j
    else:
        for s in np.flatnonzero(np.diff(log.step_index)) + 1:
            landing[s] = bool(ss[s] or ss[s - 1])
            if not ss[s] and log.phase[s] == "ds" and ss[s - 1]:
                land_j[s] = 0 if log.phase[s - 1] == "ss-left" else 1
    land_tilt = tilt_of(log.sole_placement[np.arange(n), land_j, :3, :3])
    landing &= land_tilt > criteria.landing_tilt
    first("scuffs", finite & landing,
          lambda k: f"{('right', 'left')[land_j[k]]} foot landed tilted {land_tilt[k]:.3f} rad")
    if failure is not None:  # the plant stopped at it: nothing after it was simulated
        k = int(np.searchsorted(t, failure[0], side="right")) - 1  # the last sample before it (-1: none)
        fails.append((max(k, 0), KINDS.index("diverged"), "diverged", failure[1]))
        fails = [f for f in fails if t[f[0]] < failure[0] or f[2] == "diverged"]
    if not fails:
        return Verdict("walks", float("nan"), "")
    at, _, kind, detail = min(fails)
    if failure is not None and detail == failure[1]:
        return Verdict(kind, float(failure[0]), detail)
    return Verdict(kind, float(t[at]), detail)


def _which_sole(log, k: int, hit: NDArray[np.bool_], value: Array) -> tuple[int, str]:
    """(index, name) of the sole a failure at sample ``k`` belongs to: the one past the
    threshold, the larger if both; "in double support" said where both stand.
    """
    j = int(np.argmax(np.where(hit, value, -np.inf)))
    leg = ("right", "left")[j]
    return j, f"{leg} sole" + (" in double support" if log.phase[k] == "ds" else "")


def _tip_detail(log, k: int, hit: NDArray[np.bool_], tilt: Array) -> str:
    j, name = _which_sole(log, k, hit, tilt)
    return f"{name}, {_tilt_edge(log.sole_placement[k, j], ('right', 'left')[j])}, tilted {tilt[j]:.3f} rad"


def _slip_detail(log, k: int, hit: NDArray[np.bool_], slide: Array) -> str:
    j, name = _which_sole(log, k, hit, slide)
    return f"{name} slid {slide[j] * 1e3:.1f} mm"


def _rise_detail(log, k: int, hit: NDArray[np.bool_], rise: Array) -> str:
    j, name = _which_sole(log, k, hit, rise)
    return f"{name} rose {rise[j] * 1e3:.1f} mm off the floor"


def _joint(limits: Limits | None, j: int) -> str:
    return limits.names[j] if limits is not None else f"{j + 1}"


def _saturation(log, limits: Limits, first, efforts: bool) -> None:
    """The first sample where an actuator is at its limit, for each kind of limit (the
    voltage and the torque only with ``efforts``).
    """
    nu = log.tau.shape[1]
    for what, value, limit, unit in (("motor voltage", log.voltage, limits.voltage, "V"),
                                     ("torque", log.tau, limits.torque, "N m"),
                                     ("speed", log.qd[:, -nu:], limits.speed, "rad/s")):
        if limit is None or not np.isfinite(limit).any() or (what != "speed" and not efforts):
            continue
        ratio = np.abs(value) / limit
        hit = ratio >= (SATURATED if what != "speed" else 1.0 + 1e-9)
        if not hit.any():
            continue
        over = np.where(hit, ratio, 0.0)

        def detail(k: int, over=over, value=value, limit=limit, what=what, unit=unit) -> str:
            j = int(np.argmax(over[k]))
            at = "at" if abs(value[k, j]) <= limit[j] * (1 + 1e-9) else "past"
            return f"{limits.names[j]} {what} {abs(value[k, j]):.4g} {unit}, {at} its limit {limit[j]:.4g} {unit}"
        first("saturates", hit.any(axis=1), detail)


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


__all__ = ["KINDS", "SATURATED", "Criteria", "Limits", "Verdict", "friction_needed", "judge"]
