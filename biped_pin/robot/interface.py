"""What a walk needs of a biped: the :class:`Biped` protocol and its :class:`BipedSpec`.

A biped is its Pinocchio model, its two soles with their support polygons, its
standing posture, an inverse-kinematics provider and a base model:

- ``"welded"``: the stance sole is the model's fixed base and every change of
  support re-bases the model on the other foot, (2.39)-(2.40) (the thesis
  robot);
- ``"floating"``: a free-flyer base held up by contacts (Talos, G1).

The thesis robot (:class:`biped_pin.robot.thesis.BipedRobot`) and the
registry's floating-base robots (:class:`biped_pin.robot.registry.FloatingBiped`)
implement it; a user adds a robot with one :class:`BipedSpec` and a loader in
the registry, or by writing a class with these attributes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

Array = NDArray[np.float64]

LEGS = ("right", "left")
"""The physical legs, in the order of every per-leg array."""


@dataclass(frozen=True)
class BipedSpec:
    """What the gait study needs to know of a biped besides its model.

    Attributes:
        name: Registry name (``"talos_legs"``).
        source: Where the model comes from.
        right_sole: Frame of the right sole (its origin on the sole plane).
        left_sole: Frame of the left sole.
        foot_length: Extent of the support polygon along the sole's x [m].
        foot_width: Its extent along y [m].
        right_hip: The first joint of the right leg (for the leg length).
        floating: True for a floating-base model (base model ``"floating"``).
        walkable: Whether biped-pin's walk applies; if not, ``why``.
        why: The reason when ``walkable`` is False.
        foot_note: Where the sole's contact geometry comes from.
        contact: ``"rectangle"`` (a flat sole foot_length x foot_width about the
            sole frame) or ``"spheres"`` (the ground contact points of the foot's
            collision spheres).
    """

    name: str
    source: str
    right_sole: str
    left_sole: str
    foot_length: float
    foot_width: float
    right_hip: str
    floating: bool = True
    walkable: bool = True
    why: str = ""
    foot_note: str = ""
    contact: str = "rectangle"


@runtime_checkable
class Biped(Protocol):
    """The robot interface of the walk engine (see the module docstring)."""

    spec: BipedSpec
    q0: Array
    ik: str  # the IK provider: "closed_form" (the thesis robot), "dls" or "pink"

    @property
    def name(self) -> str:
        """Registry name."""

    @property
    def base(self) -> str:
        """Base model: ``"welded"`` or ``"floating"``."""

    @property
    def robot(self) -> pin.RobotWrapper:
        """The Pinocchio robot (model, data, visual and collision models)."""

    @property
    def mass(self) -> float:
        """Total mass [kg]."""

    def sole_frame(self, leg: str) -> str:
        """The frame of a leg's sole (``"right"`` or ``"left"``)."""

    def support_polygon(self, leg: str) -> Array:
        """The sole's support polygon in its own frame, (K, 2) CCW vertices [m]."""


__all__ = ["LEGS", "Biped", "BipedSpec"]
