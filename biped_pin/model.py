"""Load the thesis robot into Pinocchio."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pinocchio as pin

from biped_pin.errors import ModelLoadError
from biped_pin.params import JOINT_NAMES, THESIS_PARAMS, BipedParams
from biped_pin.urdf import URDF_PATH, urdf_string

INITIAL_STATE = np.array([0.007, -0.32, 0.31, 0.0, -0.22, 0.44, -0.22])
"""The thesis's initial configuration (4.15) in its consistent reading [rad].

(4.15) is printed as [0.007, -0.32, 0.31, -0.22, 0.44, -0.22, 0]. Read in the
order q1..q7 it breaks the flat-foot condition (2.38) (q5 + q6 + q7 = 0.22 rad)
and bends the swing knee backwards. Read as (q1, q2, q3, q5, q6, q7, q4), the
torso-roll value printed last, it satisfies (2.37) to the printed rounding and
(2.38) exactly, keeps the torso upright over the pelvis centre (q4 = 0) and puts
the swing sole on the floor 0.18 m behind the stance ankle: a double-support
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


def load_robot(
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
        if not path.is_file():
            raise ModelLoadError(f"URDF file {source!r} does not exist")
        text = path.read_text(encoding="utf-8")
    else:
        source = "generated URDF"
        text = urdf_string(params)
    try:
        model = pin.buildModelFromXML(text)
        visual = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
        collision = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.COLLISION)
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ModelLoadError(f"{source}: not a valid URDF ({first})") from exc
    _check_structure(model, source)
    g0 = known.gravity if known is not None else THESIS_PARAMS.gravity
    model.gravity.linear = np.array([0.0, 0.0, -g0])
    robot = BipedRobot(model, collision, visual)
    robot.params = known
    robot.q0 = INITIAL_STATE.copy()
    return robot
