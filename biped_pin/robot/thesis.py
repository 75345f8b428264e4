"""Load the thesis robot into Pinocchio."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidInput, InvalidParameter, ModelLoadError
from biped_pin.robot.interface import LEGS, BipedSpec
from biped_pin.robot.params import JOINT_NAMES, THESIS_PARAMS, BipedParams
from biped_pin.robot.support import rectangle
from biped_pin.robot.urdf import URDF_PATH, urdf_string

Array = NDArray[np.float64]

INITIAL_STATE = np.array([0.007, -0.32, 0.31, 0.0, -0.22, 0.44, -0.22])
"""The thesis's initial configuration (4.15) in its consistent reading [rad].

(4.15) is printed as [0.007, -0.32, 0.31, -0.22, 0.44, -0.22, 0]. Read in the
order q1..q7 it breaks the flat-foot condition (2.38) (q5 + q6 + q7 = 0.22 rad)
and bends the swing knee backwards. Read as (q1, q2, q3, q5, q6, q7, q4), the
torso-roll value printed last, it satisfies (2.37) to the printed rounding and
(2.38) exactly, keeps the torso upright over the pelvis centre (q4 = 0) and puts
the swing sole on the floor 0.088 m behind the stance ankle: a double-support
posture at the start of a step. See docs/errata.md.
"""

INITIAL_STATE_AS_PRINTED = np.array([0.007, -0.32, 0.31, -0.22, 0.44, -0.22, 0.0])
"""(4.15) exactly as printed, read as q1..q7 [rad]."""


class BipedRobot(pin.RobotWrapper):
    """A Pinocchio :class:`~pinocchio.RobotWrapper` of the thesis robot.

    Follows the ``example_robot_data.load()`` convention (``.model``, ``.data``,
    ``.visual_model``, ``.q0``), plus the parameters it was built from.

    Attributes:
        params: The parameters of the robot, or None when it was loaded from a
            URDF file whose parameters are not known.
        q0: The thesis's initial configuration (4.15), consistent reading.
    """

    params: BipedParams | None
    spec = BipedSpec("thesis", "this package, Table 2.1", "stance_sole", "swing_sole", 0.34, 0.10, "stance_hip",
                     floating=False, foot_note="the sole length chosen in biped_pin.planners.gait.FOOT_LENGTH "
                                               "(the thesis gives none), centred on the ankle")

    ik = "closed_form"
    """The IK provider: the closed form (2.8)-(2.38) with its rates."""

    @property
    def name(self) -> str:
        """Registry name: ``"thesis"``."""
        return "thesis"

    @property
    def base(self) -> str:
        """The stance sole is the base, re-based at every change of support (2.39)-(2.40)."""
        return "welded"

    @property
    def robot(self) -> pin.RobotWrapper:
        """This robot (it is its own Pinocchio wrapper)."""
        return self

    @property
    def mass(self) -> float:
        """Total mass, the stance foot included [kg]."""
        return float(sum(i.mass for i in self.model.inertias))

    def sole_frame(self, leg: str) -> str:
        """The model's sole frames are by role: the right leg is the stance leg of state 1."""
        if leg not in LEGS:
            raise InvalidInput(f"leg = {leg!r}, expected one of {LEGS}")
        return "stance_sole" if leg == "right" else "swing_sole"

    def support_polygon(self, leg: str) -> Array:
        """The flat sole foot_length x foot_width centred on the ankle [m] (both legs alike)."""
        if leg not in LEGS:
            raise InvalidInput(f"leg = {leg!r}, expected one of {LEGS}")
        p = self.params if self.params is not None else THESIS_PARAMS
        return rectangle(p.foot_length, p.foot_width)


def _check_structure(model: pin.Model, source: str) -> None:
    names = tuple(model.names[1:])
    if names != JOINT_NAMES:
        raise ModelLoadError(
            f"{source}: joints are {names}, expected the thesis's seven joints "
            f"{JOINT_NAMES} in that order"
        )
    if model.nq != 7 or model.nv != 7:
        raise ModelLoadError(
            f"{source}: configuration size nq={model.nq}, nv={model.nv}, expected 7 "
            "revolute joints (no continuous or floating joints)"
        )
    for frame in ("torso_cog", "swing_sole", "stance_sole"):
        if not model.existFrame(frame):
            raise ModelLoadError(f"{source}: has no frame {frame!r}")


MAX_LINK_MASS = 1e6
"""[kg] the heaviest link a URDF may give (a 1000 t link is a typo, not a biped)."""

MAX_URDF_BYTES = 10_000_000
"""The largest URDF file read [bytes] (the thesis robot's is 6 kB)."""


def check_urdf_numbers(text: str, source: str) -> None:
    """Every link's mass a finite number > 0 [kg] and every inertia and origin entry a finite
    number, before Pinocchio reads the file (urdfdom would print its own errors and take a
    NaN or a negative mass as it is).

    Raises:
        ModelLoadError: Not XML, or a value as above, named with its link.
    """
    import math
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ModelLoadError(f"{source}: not a valid URDF (not XML: {exc})") from None
    for link in root.iter("link"):
        name = link.get("name", "?")
        for inertial in link.iter("inertial"):
            for tag, keys in (("mass", ("value",)), ("inertia", ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))):
                for el in inertial.iter(tag):
                    for key in keys:
                        try:
                            v = float(el.get(key, "0"))
                        except ValueError:
                            v = math.nan
                        if not math.isfinite(v) or (tag == "mass" and not 0 < v <= MAX_LINK_MASS) \
                                or (tag == "inertia" and abs(v) > MAX_LINK_MASS):
                            raise ModelLoadError(f"{source}: link {name!r} has {tag} {key} = {el.get(key)!r}, "
                                                 "expected a finite number"
                                                 f"{f' > 0 and at most {MAX_LINK_MASS:g} [kg]' if tag == 'mass' else ''}"
                                                 f"{f' of at most {MAX_LINK_MASS:g} [kg m^2]' if tag == 'inertia' else ''}")
                for el in inertial.iter("inertia"):  # each link's own tensor: fixed links merge into others
                    I = np.array([[float(el.get(a, "0")) for a in row] for row in
                                  (("ixx", "ixy", "ixz"), ("ixy", "iyy", "iyz"), ("ixz", "iyz", "izz"))])
                    if np.linalg.eigvalsh(I).min() < -1e-12 * max(1.0, np.abs(I).max()):
                        raise ModelLoadError(f"{source}: link {name!r} has an inertia tensor that is not positive "
                                             f"semi-definite (eigenvalues {np.round(np.linalg.eigvalsh(I), 6).tolist()} "
                                             "kg m^2)")
    for el in root.iter("origin"):
        for key in ("xyz", "rpy"):
            try:
                ok = all(math.isfinite(float(x)) for x in el.get(key, "0 0 0").split())
            except ValueError:
                ok = False
            if not ok:
                raise ModelLoadError(f"{source}: an origin's {key} = {el.get(key)!r}, expected three finite numbers")


def load_thesis_robot(
    urdf: str | os.PathLike[str] | None = None,
    params: BipedParams | None = None,
) -> BipedRobot:
    """Load the seven-joint biped into Pinocchio.

    Args:
        urdf: Path of a URDF file. When omitted, the robot is generated from
            ``params`` (or, with neither given, the committed ``urdf/biped7.urdf``
            of Table 2.1 is read).
        params: Parameters to generate the URDF from. Not allowed together with
            ``urdf``.

    Returns:
        The robot, with gravity g0 along -z and ``q0`` set to (4.15).

    Raises:
        ModelLoadError: The file is missing or malformed, or its joints are not
            the thesis's q1..q7.
    """
    if urdf is not None and params is not None:
        raise ModelLoadError("give either urdf or params, not both")
    if params is not None and not isinstance(params, BipedParams):
        raise InvalidParameter(f"params = {params!r}, expected a biped_pin.BipedParams")
    known: BipedParams | None
    if urdf is None and params is None:
        # The committed file when the source tree is at hand (editable install),
        # else the same robot generated from Table 2.1.
        known = THESIS_PARAMS
        if URDF_PATH.is_file():
            urdf = URDF_PATH
        else:
            params = THESIS_PARAMS
    else:
        known = params
    if urdf is not None:
        path = Path(urdf)
        source = str(path)
        if not path.exists():
            raise ModelLoadError(f"URDF file {source!r} does not exist")
        if not path.is_file():
            raise ModelLoadError(f"URDF file {source!r} is not a regular file")
        if path.stat().st_size > MAX_URDF_BYTES:
            raise ModelLoadError(f"URDF file {source!r} has {path.stat().st_size} bytes, more than {MAX_URDF_BYTES}")
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError) as exc:
            raise ModelLoadError(f"URDF file {source!r} is not UTF-8 text ({exc})") from None
    else:
        source = "generated URDF"
        text = urdf_string(params)
    check_urdf_numbers(text, source)
    try:
        model = pin.buildModelFromXML(text)
        visual = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
        collision = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.COLLISION)
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ModelLoadError(f"{source}: not a valid URDF ({first})") from exc
    _check_structure(model, source)
    for j in range(1, model.njoints):
        if np.linalg.eigvalsh(model.inertias[j].inertia).min() < -1e-12:
            raise ModelLoadError(f"{source}: link {model.names[j]!r} has an inertia tensor that is not positive "
                                 "semi-definite")
    g0 = known.gravity if known is not None else THESIS_PARAMS.gravity
    model.gravity.linear = np.array([0.0, 0.0, -g0])
    robot = BipedRobot(model, collision, visual)
    robot.params = known
    robot.q0 = INITIAL_STATE.copy()
    return robot
