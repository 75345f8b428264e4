"""The robots a gait study can load: the thesis robot and bipeds from example-robot-data.

:func:`load_robot` loads any registry entry by name (or the thesis robot from a
URDF file or parameters). A floating-base entry is a :class:`FloatingBiped`:
its Pinocchio robot, its :class:`~biped_pin.robot.interface.BipedSpec`, and its
standing posture with the right sole flat on the floor at the origin. Adding a
robot is one registry entry: a spec and a loader returning a RobotWrapper.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidInput, ModelLoadError
from biped_pin.robot.erd import erd_loader, g1_with_soles, sphere_contact_points
from biped_pin.robot.interface import LEGS, Biped, BipedSpec
from biped_pin.robot.params import BipedParams
from biped_pin.robot.support import convex_hull, rectangle
from biped_pin.robot.thesis import BipedRobot, load_thesis_robot

Array = NDArray[np.float64]


REGISTRY: dict[str, tuple[BipedSpec, Callable[[], pin.RobotWrapper]]] = {
    "thesis": (BipedRobot.spec, load_thesis_robot),
    "talos_legs": (BipedSpec("talos_legs", "example-robot-data", "right_sole_link", "left_sole_link", 0.20, 0.13,
                             "leg_right_1_joint",
                             foot_note="the contact rectangle of TSID's Talos examples (0.1 m ahead and behind "
                                       "the sole frame, 0.065 m to each side)"), erd_loader("talos_legs")),
    "g1": (BipedSpec("g1", "example-robot-data", "right_sole", "left_sole", 0.0, 0.0, "right_hip_pitch_joint",
                     contact="spheres",
                     foot_note="the floor contact points of the four collision spheres of each foot (the point below "
                               "each centre), their convex hull"), g1_with_soles),
    "bolt": (BipedSpec("bolt", "example-robot-data", "FR_FOOT", "FL_FOOT", 0.0, 0.0, "FR_HAA", walkable=False,
                       why="point feet without ankle joints: it cannot hold a ZMP in single support (the thesis's "
                           "stance foot neither rotates nor slides), so the walk does not apply"), erd_loader("bolt")),
}

STANDING = {
    # Unitree's nominal standing angles for the G1 legs (knees bent; the neutral
    # posture has them straight, a singular start for the IK) [rad].
    "g1": {"left_hip_pitch_joint": -0.1, "left_knee_joint": 0.3, "left_ankle_pitch_joint": -0.2,
           "right_hip_pitch_joint": -0.1, "right_knee_joint": 0.3, "right_ankle_pitch_joint": -0.2},
}


@dataclass
class FloatingBiped:
    """A loaded floating-base biped: the Pinocchio robot, its spec, its standing posture ``q0``,
    its soles' support polygons (sole frame, (K, 2) CCW [m], right then left), and its IK
    provider ``ik``: ``"dls"`` (damped least squares, the default) or ``"pink"``
    (docs/robots.md measures both).
    """

    robot: pin.RobotWrapper
    spec: BipedSpec
    q0: Array = field(default_factory=lambda: np.zeros(0))
    polygons: tuple[Array, Array] = field(default_factory=lambda: (np.zeros((0, 2)), np.zeros((0, 2))))
    ik: str = "dls"

    @property
    def name(self) -> str:
        """Registry name."""
        return self.spec.name

    @property
    def base(self) -> str:
        """``"floating"``: a free flyer held by the soles' contacts."""
        return "floating"

    @property
    def model(self) -> pin.Model:
        """The Pinocchio model."""
        return self.robot.model

    @property
    def data(self) -> pin.Data:
        """The model's data."""
        return self.robot.data

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(i.mass for i in self.robot.model.inertias))

    def sole_frame(self, leg: str) -> str:
        """The frame of a leg's sole."""
        if leg not in LEGS:
            raise InvalidInput(f"leg = {leg!r}, expected one of {LEGS}")
        return self.spec.right_sole if leg == "right" else self.spec.left_sole

    def support_polygon(self, leg: str) -> Array:
        """The sole's support polygon in its own frame (K, 2) [m]."""
        if leg not in LEGS:
            raise InvalidInput(f"leg = {leg!r}, expected one of {LEGS}")
        return self.polygons[LEGS.index(leg)]


def list_robots() -> list[BipedSpec]:
    """The registry's entries."""
    return [spec for spec, _ in REGISTRY.values()]


def load_robot(source: str | os.PathLike[str] | None = None, params: BipedParams | None = None) -> Biped:
    """Load a biped: a registry name (``"thesis"``, ``"talos_legs"``, ``"g1"``), or the
    thesis robot from a URDF file or from parameters.

    Args:
        source: A registry name, or the path of a thesis-robot URDF; the thesis
            robot of Table 2.1 when omitted.
        params: Parameters to generate the thesis robot from.

    Raises:
        ModelLoadError: An unknown name, or a model that does not load.
        InvalidParameter: ``params`` is not a :class:`BipedParams`.
    """
    if source is None or source == "thesis":
        return load_thesis_robot(params=params)
    if isinstance(source, str) and not source.endswith(".urdf") and os.sep not in source:
        if params is not None:
            raise ModelLoadError(f"params describe the thesis robot; {source!r} is loaded as it is")
        return _load_registered(source)
    return load_thesis_robot(source, params=params)


def _load_registered(name: str) -> FloatingBiped:
    if name not in REGISTRY:
        raise ModelLoadError(f"unknown robot {name!r}; expected one of {sorted(REGISTRY)}")
    spec, loader = REGISTRY[name]
    robot = loader()
    m = robot.model
    for frame in (spec.right_sole, spec.left_sole):
        if not m.existFrame(frame):
            raise ModelLoadError(f"{name}: no frame {frame!r}")
    q0 = np.array(robot.q0, dtype=float) if getattr(robot, "q0", None) is not None else pin.neutral(m)
    q0 = _apply_standing(robot, name, q0)
    if spec.floating:
        q0 = _stand(robot, spec, q0)
    if spec.contact == "spheres":
        polygons = tuple(convex_hull(sphere_contact_points(robot, f, q0)) for f in (spec.right_sole, spec.left_sole))
        ext = np.ptp(polygons[0], axis=0)
        spec = replace(spec, foot_length=float(ext[0]), foot_width=float(ext[1]))
    else:
        polygons = (rectangle(spec.foot_length, spec.foot_width),) * 2
    return FloatingBiped(robot, spec, q0, polygons)  # type: ignore[arg-type]


def _stand(robot: pin.RobotWrapper, spec: BipedSpec, q: Array) -> Array:
    """The posture q with its base moved so that the right sole lies on the floor at
    the origin, flat (z = 0, no roll or pitch).
    """
    m, d = robot.model, robot.data
    pin.framesForwardKinematics(m, d, q)
    sole = d.oMf[m.getFrameId(spec.right_sole)]
    yaw = math.atan2(sole.rotation[1, 0], sole.rotation[0, 0])
    target = pin.SE3(pin.utils.rotate("z", yaw), np.zeros(3))
    new_base = target * sole.inverse() * pin.XYZQUATToSE3(q[:7])
    out = q.copy()
    out[:7] = pin.SE3ToXYZQUAT(new_base)
    return out


def _apply_standing(robot: pin.RobotWrapper, name: str, q: Array) -> Array:
    q = q.copy()
    for joint, value in STANDING.get(name, {}).items():
        jid = robot.model.getJointId(joint)
        q[robot.model.joints[jid].idx_q] = value
    return q


__all__ = ["REGISTRY", "STANDING", "FloatingBiped", "list_robots", "load_robot"]
