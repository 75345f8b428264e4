"""The one gait dataclass of every walk: Table 4.2's numbers, and the double support real bipeds need."""

from __future__ import annotations

import math
from dataclasses import dataclass

from biped_pin.checks import check_fields
from biped_pin.errors import InvalidParameter


@dataclass(frozen=True)
class WalkGait:
    """Parameters of a periodic walk (Table 4.2, section 3.4; docs/gait.md).

    Attributes:
        duration: Single-support duration [s] (Table 4.2: 2).
        stride: The swing foot's travel in one step [m] (Table 4.2's 0.3 m
            "longitud de paso"). The footprints are stride / 2 apart.
        apex_height: Swing-sole apex [m] (Table 4.2: 0.04).
        lateral_shift: Torso-point travel towards the stance foot about the
            pelvis centre [m] (the thesis robot): it goes from l3 + shift to
            l3 - shift in a middle step.
        ds_duration: Double-support duration [s] at each change of base and at
            both ends. 0 is the thesis's instantaneous change of base (its
            robot only); a floating-base robot needs > 0 to carry its CoM from
            one foot to the other.
        first_ds, last_ds: The first and the last double support [s] (the weight
            shifted onto the first stance foot, and back onto both at the end);
            ``ds_duration`` when None. Floating-base robots.
        com_drop: The CoM lowered from standing for walking [m] (floating-base
            robots: the knees more bent, away from the straight-leg singularity).
        cog_bound: Bound |u| on the planned CoG acceleration of section 3.4
            [m/s^2] (the thesis: 1).
    """

    duration: float = 2.0
    stride: float = 0.3
    apex_height: float = 0.04
    lateral_shift: float = 0.04
    ds_duration: float = 0.0
    com_drop: float = 0.05
    cog_bound: float = 1.0
    first_ds: float | None = None
    last_ds: float | None = None

    def __post_init__(self) -> None:
        check_fields(self, ("duration", "stride", "apex_height", "lateral_shift", "cog_bound"), "gait", InvalidParameter)
        check_fields(self, ("ds_duration", "com_drop"), "gait", InvalidParameter, positive=False)
        for name in ("ds_duration", "com_drop"):
            if getattr(self, name) < 0:
                raise InvalidParameter(f"gait {name} = {getattr(self, name)!r}, expected a finite number >= 0")
        for name in ("first_ds", "last_ds"):
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                                  or v <= 0):
                raise InvalidParameter(f"gait {name} = {v!r}, expected a finite number > 0 [s] or None")

    def double_support(self, which: str) -> float:
        """The duration [s] of the ``"first"``, a ``"middle"`` or the ``"last"`` double support."""
        v = {"first": self.first_ds, "last": self.last_ds}.get(which)
        return self.ds_duration if v is None else float(v)

    @property
    def advance(self) -> float:
        """Footprint spacing s = stride / 2: how far the robot moves per step [m]."""
        return self.stride / 2

    @property
    def cog_sweep(self) -> float:
        """a = s / 2: the CoG goes from -a to +a about the stance ankle [m]."""
        return self.advance / 2


FLOATING_GAIT = WalkGait(stride=0.2, ds_duration=2.0, cog_bound=0.5)
"""The default gait of the floating-base robots: a 0.2 m stride, 2 s double
supports, and half the thesis's bound on the CoG acceleration (with 1, the
saturated start of the plan puts the ZMP 22 mm (Talos) and 38 mm (G1) past the heel, measured)."""


BALANCED_GAITS: dict[str, WalkGait] = {
    "talos_legs": WalkGait(duration=0.6, stride=0.5, ds_duration=0.2, first_ds=0.5, last_ds=0.5, cog_bound=0.5),
    "g1": WalkGait(duration=0.5, stride=0.4, ds_duration=0.1, first_ds=0.5, last_ds=0.6, cog_bound=0.5),
}
"""Each registry robot's gait under the whole-body controller (``controller="wbc"``):
continuous walking at a real robot's pace. Talos's legs: 0.25 m steps every 0.8 s
(0.6 s single, 0.2 s double support), 0.3125 m/s between the ends; G1: 0.2 m steps
every 0.6 s (0.5 s and 0.1 s), 0.333 m/s (docs/gait.md: what each robot reaches,
measured). The first double supports are 0.5 s, the last 0.5 s (Talos) and 0.6 s (G1:
in 0.5 s the plan stops the CoM by moving the weight onto the last sole, the other left
with 8 % of it and its CoP at a corner of the QP's rectangle; docs/control.md)."""


def steps_for_distance(distance: float, gait: WalkGait) -> tuple[int, float]:
    """Fig. 4.12: the whole number of steps that covers ``distance`` [m] without
    passing it, and the distance left over [m] (the robot stops short of the target).
    """
    if isinstance(distance, bool) or not isinstance(distance, (int, float)) or not math.isfinite(distance) \
            or distance < 0:
        raise InvalidParameter(f"distance = {distance!r} m, expected a finite number >= 0")
    n = int(math.floor(distance / gait.advance + 1e-9))
    if n < 1:
        raise InvalidParameter(f"distance = {distance} m is shorter than one step ({gait.advance} m)")
    return n, distance - n * gait.advance


__all__ = ["BALANCED_GAITS", "FLOATING_GAIT", "WalkGait", "steps_for_distance"]
