"""Inverse-kinematics tasks: a frame's placement components or the centre of mass,
their errors and Jacobians, and the task lists of a single support and of the thesis robot.

Every numerical IK solver takes the same tasks: damped least squares
(:mod:`biped_pin.kinematics.numeric`) and pink (:mod:`biped_pin.kinematics.pink_ik`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidInput

Array = NDArray[np.float64]
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class Task:
    """One IK task: a frame's placement components, or the centre of mass.

    Attributes:
        kind: ``"frame"`` or ``"com"``.
        target: The goal: an SE3 for a frame, a 3-vector [m] for the CoM.
        frame: The frame's name (frame tasks).
        mask: Which of (x, y, z, rx, ry, rz) count (frame) or (x, y, z) (CoM).
        name: Shown in errors.
        weight: Row weight in the least squares; a large one makes a task all
            but a constraint (the stance sole).
    """

    kind: str
    target: object
    frame: str = ""
    mask: tuple[bool, ...] = (True,) * 6
    name: str = ""
    weight: float = 1.0


def task_error_and_jacobian(robot: pin.RobotWrapper, q: Array, task: Task) -> tuple[Array, Array]:
    """The task's error (target - current, its masked components) and its Jacobian rows at q
    (the frames' placements and the joint Jacobians already computed there).
    """
    m, d = robot.model, robot.data
    if task.kind == "com":
        c = pin.centerOfMass(m, d, q)
        J = pin.jacobianCenterOfMass(m, d, q)
        err = np.asarray(task.target, dtype=float) - c
        sel = np.array(task.mask[:3], dtype=bool)
        return err[sel], J[sel]
    fid = m.getFrameId(task.frame)
    M = d.oMf[fid]
    T = task.target
    assert isinstance(T, pin.SE3)
    err = np.concatenate([T.translation - M.translation, pin.log3(T.rotation @ M.rotation.T)])
    J = pin.getFrameJacobian(m, d, fid, _LWA)
    sel = np.array(task.mask, dtype=bool)
    return err[sel], J[sel]


def task_errors(robot: pin.RobotWrapper, q: Array, tasks: Sequence[Task]) -> list[tuple[float, str]]:
    """(largest |error| [m or rad], name) of each task at configuration q."""
    pin.computeJointJacobians(robot.model, robot.data, q)
    pin.updateFramePlacements(robot.model, robot.data)
    out = []
    for t in tasks:
        e, _ = task_error_and_jacobian(robot, q, t)
        out.append((float(np.abs(e).max()) if e.size else 0.0, t.name or t.frame or t.kind))
    return out


def single_support_tasks(b, com: Array, swing_sole: pin.SE3, stance: str = "right",
                         base_rotation: Array | None = None) -> list[Task]:
    """The tasks of single support: stance sole fixed where it is in ``b.q0``
    (flat, at the origin for the right foot), CoM and swing sole on their
    targets, the base upright (floating-base robots).
    """
    if not b.spec.floating:
        raise InvalidInput("the thesis robot has its own tasks (biped_pin.kinematics.closed_form); use thesis_tasks")
    m, d = b.robot.model, b.robot.data
    pin.framesForwardKinematics(m, d, b.q0)
    st = b.spec.right_sole if stance == "right" else b.spec.left_sole
    sw = b.spec.left_sole if stance == "right" else b.spec.right_sole
    base_frame = m.frames[2].name if m.frames[1].name == "root_joint" else m.frames[1].name
    R = np.eye(3) if base_rotation is None else base_rotation
    return [
        Task("frame", d.oMf[m.getFrameId(st)].copy(), st, name=f"stance sole {st}", weight=1e3),
        Task("frame", swing_sole, sw, name=f"swing sole {sw}"),
        Task("com", np.asarray(com, dtype=float), name="centre of mass"),
        Task("frame", pin.SE3(R, np.zeros(3)), base_frame, mask=(False, False, False, True, True, True),
             name="base orientation", weight=10.0),
    ]


def thesis_tasks(cog: Array, torso_pitch: float, foot_xz: Array, foot_pitch: float) -> list[Task]:
    """The thesis robot's 7 task coordinates as generic tasks: torso point (x, y, z),
    torso pitch (the pelvis frame's), swing sole (x, z) and its pitch.
    """
    return [
        Task("frame", pin.SE3(np.eye(3), np.asarray(cog, dtype=float)), "torso_cog",
             mask=(True, True, True, False, False, False), name="torso point"),
        Task("frame", pin.SE3(pin.utils.rotate("y", torso_pitch), np.zeros(3)), "pelvis",
             mask=(False, False, False, False, True, False), name="torso pitch"),
        Task("frame", pin.SE3(pin.utils.rotate("y", foot_pitch), np.array([foot_xz[0], 0.0, foot_xz[1]])),
             "swing_sole", mask=(True, False, True, False, True, False), name="swing sole"),
    ]


__all__ = ["Task", "single_support_tasks", "task_error_and_jacobian", "task_errors", "thesis_tasks"]
