"""Forward kinematics of the torso point and the swing foot, section 2.4.1.

All positions are in the stance-sole frame P1 (the base), in metres; Jacobians
are expressed in that frame (``LOCAL_WORLD_ALIGNED``) with one column per joint
q1..q7.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.checks import vector

TORSO_FRAME = "torso_cog"
SWING_SOLE_FRAME = "swing_sole"
_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _frame_placement(robot: pin.RobotWrapper, q: ArrayLike, frame: str) -> pin.SE3:
    qv = vector(q, "q", robot.model.nq)
    fid = robot.model.getFrameId(frame)
    pin.forwardKinematics(robot.model, robot.data, qv)
    return pin.updateFramePlacement(robot.model, robot.data, fid).copy()


def cog_position(robot: pin.RobotWrapper, q: ArrayLike) -> NDArray[np.float64]:
    """Position of the torso point, the thesis's "CoG", (2.2)-(2.4) [m]."""
    return np.array(_frame_placement(robot, q, TORSO_FRAME).translation)


def swing_foot_pose(robot: pin.RobotWrapper, q: ArrayLike) -> pin.SE3:
    """Pose of the swing sole in the stance-sole frame, (2.5)-(2.7).

    The frame is aligned with the stance sole when the foot is flat
    (q1 + q2 + q3 + q5 + q6 + q7 = 0), so its pitch is that sum [rad].
    """
    return _frame_placement(robot, q, SWING_SOLE_FRAME)


def swing_foot_position(robot: pin.RobotWrapper, q: ArrayLike) -> NDArray[np.float64]:
    """Position of the swing sole (x_p, 2 l3, z_p), (2.6)-(2.7) [m]."""
    return np.array(swing_foot_pose(robot, q).translation)


def com_position(robot: pin.RobotWrapper, q: ArrayLike) -> NDArray[np.float64]:
    """Whole-body centre of mass, both feet included (M = 16.5 kg for Table 2.1) [m].

    Pinocchio's ``centerOfMass`` leaves out the fixed base's own body (the
    stance foot); it is added back here. The thesis's torso point is only an
    approximation of this point (section 2.4.1).
    """
    qv = vector(q, "q", robot.model.nq)
    moving = np.array(pin.centerOfMass(robot.model, robot.data, qv))
    base = robot.model.inertias[0]
    m_moving = robot.data.mass[0]
    return (m_moving * moving + base.mass * np.array(base.lever)) / (m_moving + base.mass)


def frame_jacobian(robot: pin.RobotWrapper, q: ArrayLike, frame: str) -> NDArray[np.float64]:
    """6 x 7 Jacobian (linear on top, angular below) of a frame, in the base frame."""
    qv = vector(q, "q", robot.model.nq)
    fid = robot.model.getFrameId(frame)
    return np.array(pin.computeFrameJacobian(robot.model, robot.data, qv, fid, _WORLD))


def cog_jacobian(robot: pin.RobotWrapper, q: ArrayLike) -> NDArray[np.float64]:
    """3 x 7 Jacobian of the torso point's position [m/rad]."""
    return frame_jacobian(robot, q, TORSO_FRAME)[:3]


def swing_foot_jacobian(robot: pin.RobotWrapper, q: ArrayLike) -> NDArray[np.float64]:
    """6 x 7 Jacobian of the swing sole (linear [m/rad], angular [1])."""
    return frame_jacobian(robot, q, SWING_SOLE_FRAME)


def com_jacobian(robot: pin.RobotWrapper, q: ArrayLike) -> NDArray[np.float64]:
    """3 x 7 Jacobian of :func:`com_position` (the fixed stance foot does not move) [m/rad]."""
    qv = vector(q, "q", robot.model.nq)
    J = np.array(pin.jacobianCenterOfMass(robot.model, robot.data, qv))
    m_moving = robot.data.mass[0]
    return J * m_moving / (m_moving + robot.model.inertias[0].mass)


__all__ = [
    "cog_jacobian",
    "cog_position",
    "com_jacobian",
    "com_position",
    "frame_jacobian",
    "swing_foot_jacobian",
    "swing_foot_pose",
    "swing_foot_position",
]
