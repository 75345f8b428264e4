"""Physical parameters of the thesis robot, Table 2.1 of the thesis.

Section 2.5 makes the robot symmetric: the swing leg reuses the stance leg's
links (l1 = l6, l2 = l5, lc1 = lc6, lc2 = lc5, and so m5 = m2, m6 = m1), and the
two feet are the same body (l0 = l7 = 0.0545 m, lc7 = 0.0241 m). The torso
(link 4) is a point mass. :class:`BipedParams` therefore holds five distinct
links: shin (1 = 6), thigh (2 = 5), pelvis (3), torso (4) and foot (0 = 7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from biped_pin.errors import InvalidParameter
from biped_pin.planners.gait import FOOT_LENGTH, FOOT_WIDTH

GRAVITY = 9.8  # [m/s^2], g0 of (2.52), the value the thesis uses


@dataclass(frozen=True)
class Link:
    """One rigid link of Table 2.1.

    Attributes:
        name: The link's name in the robot's words (``"shin"``, ...).
        mass: m_i [kg].
        length: l_i, distance between the link's two joints [m].
        com: l_ci, distance from the proximal joint (as the thesis measures it)
            to the link's centre of mass [m].
        ixx: I_xx about the link's centre of mass [kg m^2].
        iyy: I_yy about the link's centre of mass [kg m^2].
        izz: I_zz about the link's centre of mass [kg m^2].
    """

    name: str
    mass: float
    length: float
    com: float
    ixx: float
    iyy: float
    izz: float

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name == "name":
                continue
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidParameter(
                    f"link {self.name!r}: {f.name} = {value!r} is not a finite number"
                )
        if self.mass <= 0.0:
            raise InvalidParameter(
                f"link {self.name!r}: mass = {self.mass} kg, expected mass > 0"
            )
        if self.length <= 0.0:
            raise InvalidParameter(
                f"link {self.name!r}: length = {self.length} m, expected length > 0"
            )
        if not 0.0 <= self.com <= self.length:
            raise InvalidParameter(
                f"link {self.name!r}: centre of mass at {self.com} m lies outside the "
                f"link, expected 0 <= com <= length = {self.length} m"
            )
        moments = (self.ixx, self.iyy, self.izz)
        if min(moments) < 0.0:
            raise InvalidParameter(
                f"link {self.name!r}: inertia (Ixx, Iyy, Izz) = {moments} kg m^2 has a "
                "negative moment, expected all >= 0"
            )
        a, b, c = moments
        # Principal moments of a real body satisfy the triangle inequality; a
        # point mass (all three zero, link 4 of the thesis) satisfies it too.
        tol = 1e-12 * max(moments)
        if a + b < c - tol or b + c < a - tol or a + c < b - tol:
            raise InvalidParameter(
                f"link {self.name!r}: inertia (Ixx, Iyy, Izz) = {moments} kg m^2 "
                "violates the triangle inequality, expected each moment <= the sum "
                "of the other two"
            )

    @property
    def is_point_mass(self) -> bool:
        """True when the link has no rotational inertia about its centre of mass."""
        return self.ixx == self.iyy == self.izz == 0.0


def _table_2_1() -> dict[str, Link]:
    return {
        "shin": Link("shin", 1.25, 0.3, 0.143, 0.0136, 0.0136, 3e-4),
        "thigh": Link("thigh", 1.25, 0.3, 0.143, 0.0136, 0.0136, 3e-4),
        "pelvis": Link("pelvis", 3.0, 0.0835, 0.0835, 0.014, 0.0114, 0.024),
        "torso": Link("torso", 8.0, 0.15, 0.15, 0.0, 0.0, 0.0),
        "foot": Link("foot", 0.25, 0.0545, 0.0241, 0.002, 0.002, 0.002),
    }


@dataclass(frozen=True)
class BipedParams:
    """The thesis robot's parameters (Table 2.1, section 2.5).

    Attributes:
        shin: Links 1 and 6; ``length`` is l1 (ankle to knee), ``com`` is lc1,
            measured from the ankle on the stance leg and from the knee on the
            swing leg, as the CoG positions 0r1 and 0r6 of section 2.5 do.
        thigh: Links 2 and 5; ``length`` is l2 (knee to hip), ``com`` is lc2,
            measured from the knee on the stance leg and from the hip on the
            swing leg (0r2 and 0r5).
        pelvis: Link 3; ``length`` is l3, the lateral offset from a hip joint to
            the pelvis centre (so the hips are 2 l3 apart); ``com`` is lc3,
            lateral, from the stance hip.
        torso: Link 4, a point mass at l4 from the torso roll axis.
        foot: Links 0 and 7 (the stance foot is the fixed base); ``length`` is
            l0 = l7, sole to ankle; ``com`` is lc7, from the ankle towards the sole.
        gravity: g0 [m/s^2].
        foot_length: Length of the sole along x, centred on the ankle [m]. Not in
            the thesis; chosen in :data:`planners.gait.FOOT_LENGTH`.
        foot_width: Width of the sole along y, centred on the ankle [m]. Not in
            the thesis (:data:`planners.gait.FOOT_WIDTH`).
    """

    shin: Link = field(default_factory=lambda: _table_2_1()["shin"])
    thigh: Link = field(default_factory=lambda: _table_2_1()["thigh"])
    pelvis: Link = field(default_factory=lambda: _table_2_1()["pelvis"])
    torso: Link = field(default_factory=lambda: _table_2_1()["torso"])
    foot: Link = field(default_factory=lambda: _table_2_1()["foot"])
    gravity: float = GRAVITY
    foot_length: float = FOOT_LENGTH
    foot_width: float = FOOT_WIDTH

    def __post_init__(self) -> None:
        for name in ("gravity", "foot_length", "foot_width"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidParameter(f"{name} = {value!r} is not a finite number")
        if self.gravity < 0.0:
            raise InvalidParameter(f"gravity = {self.gravity} m/s^2, expected >= 0")
        for name in ("foot_length", "foot_width"):
            if getattr(self, name) <= 0.0:
                raise InvalidParameter(
                    f"{name} = {getattr(self, name)} m, expected > 0"
                )
        for name in ("shin", "thigh", "pelvis", "torso", "foot"):
            if not isinstance(getattr(self, name), Link):
                raise InvalidParameter(f"{name} must be a Link, got {type(getattr(self, name)).__name__}")

    @property
    def total_mass(self) -> float:
        """Mass of the whole robot, both feet included [kg] (M of Table 3.1)."""
        return (
            2 * self.shin.mass
            + 2 * self.thigh.mass
            + self.pelvis.mass
            + self.torso.mass
            + 2 * self.foot.mass
        )

    def symbols(self) -> dict[str, float]:
        """The thesis's symbols (l1, lc1, m1, Iyy1, ..., g0) for these parameters."""
        return {
            "l0": self.foot.length,
            "l1": self.shin.length,
            "l2": self.thigh.length,
            "l3": self.pelvis.length,
            "l4": self.torso.length,
            "lc1": self.shin.com,
            "lc2": self.thigh.com,
            "lc3": self.pelvis.com,
            "lc7": self.foot.com,
            "m1": self.shin.mass,
            "m2": self.thigh.mass,
            "m3": self.pelvis.mass,
            "m4": self.torso.mass,
            "m7": self.foot.mass,
            "Iyy1": self.shin.iyy,
            "Iyy2": self.thigh.iyy,
            "Iyy3": self.pelvis.iyy,
            "Iyy7": self.foot.iyy,
            "g0": self.gravity,
        }


THESIS_PARAMS = BipedParams()
"""Table 2.1 with g0 = 9.8 m/s^2."""

JOINT_NAMES = (
    "stance_ankle",
    "stance_knee",
    "stance_hip",
    "pelvis_torso_roll",
    "swing_hip",
    "swing_knee",
    "swing_ankle",
)
"""Joints q1..q7 in the thesis's order (section 2.3, Fig. 2.3)."""
