"""Numerical inverse kinematics on frame and centre-of-mass tasks, for robots with no closed form.

:func:`solve_numeric_ik` is damped least squares on the stacked tasks with the
joint limits enforced by projection: the reference the pink-based provider is
measured against (docs/robots.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidInput, UnreachableTarget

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


def _task_error_and_jacobian(robot: pin.RobotWrapper, q: Array, task: Task) -> tuple[Array, Array]:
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
        e, _ = _task_error_and_jacobian(robot, q, t)
        out.append((float(np.abs(e).max()) if e.size else 0.0, t.name or t.frame or t.kind))
    return out


def solve_numeric_ik(robot: pin.RobotWrapper, tasks: Sequence[Task], q_init: Array, tol: float = 1e-9,
                     max_iter: int = 200, damping: float = 1e-10) -> tuple[Array, int]:
    """Damped least squares on stacked tasks, the joint limits enforced by projection.

    Each iteration solves dq = J^T (J J^T + damping I)^-1 e over all tasks
    together, integrates q on the model's configuration space, and clips the
    joints to their limits. Stops when every task error is below ``tol``.

    Returns:
        (q, iterations).

    Raises:
        UnreachableTarget: Not converged in ``max_iter`` iterations: names the task
            with the largest remaining error and its size.
    """
    m, d = robot.model, robot.data
    q = np.array(q_init, dtype=float)
    lo, hi = m.lowerPositionLimit, m.upperPositionLimit
    finite = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    if robot.model.nq > robot.model.nv:
        finite[:7] = False  # the free flyer's position and quaternion are not limited
    worst: tuple[float, str] = (math.inf, "")
    for it in range(max_iter):
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        errs, jacs, sizes = [], [], []
        for t in tasks:
            e, J = _task_error_and_jacobian(robot, q, t)
            errs.append(t.weight * e)
            jacs.append(t.weight * J)
            sizes.append((float(np.abs(e).max()) if e.size else 0.0, t.name or t.frame or t.kind))
        worst = max(sizes)
        if worst[0] < tol:
            return q, it
        E, J = np.concatenate(errs), np.vstack(jacs)
        dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(J.shape[0]), E)
        q = pin.integrate(m, q, dq)
        q[finite] = np.clip(q[finite], lo[finite], hi[finite])
    raise _unreachable(max_iter, worst[1], worst[0], tol)


def _unreachable(max_iter: int, task: str, error: float, tol: float) -> UnreachableTarget:
    return UnreachableTarget(
        f"numerical IK did not reach its targets in {max_iter} iterations: task {task!r} still misses by "
        f"{error:.3g} (m or rad), expected < {tol:g}; the target is out of reach or against a joint limit")


def compiled_ik():
    """The extension's IK module, or None when it is not installed or built for another Pinocchio."""
    try:
        from biped_pin_native import ik
    except ImportError:
        return None
    return ik if ik.PIN_VERSION == pin.__version__ else None


def solve_numeric_ik_sequence(robot: pin.RobotWrapper, task_lists: Sequence[Sequence[Task]], q_init: Array,
                              tol: float = 1e-9, max_iter: int = 200, damping: float = 1e-10,
                              compiled: bool | None = None) -> Array:
    """:func:`solve_numeric_ik` for each task list in turn, each warm-started from the
    last answer: the configurations (N, nq).

    ``compiled``: the same iteration in the biped-pin-native extension (True), this
    module's loop (False, the reference), or compiled when installed (None). The task
    lists must all have the same kinds of task, in the same order, with the same masks
    (the targets, the frames and the weights may change).

    Raises:
        UnreachableTarget: A sample did not converge (as :func:`solve_numeric_ik`).
        InvalidInput: ``compiled=True`` without the extension, or task lists of other shapes.
    """
    ext = compiled_ik() if compiled is not False else None
    if compiled and ext is None:
        raise InvalidInput("compiled = True: the biped-pin-native extension is not installed (pip install ./native) "
                           "or not built for this pin")
    q = np.array(q_init, dtype=float)
    if ext is None or not task_lists:
        out = np.empty((len(task_lists), robot.model.nq))
        for n, tasks in enumerate(task_lists):
            q, _ = solve_numeric_ik(robot, tasks, q, tol, max_iter, damping)
            out[n] = q
        return out
    m = robot.model
    first = task_lists[0]
    shape = [(t.kind, tuple(t.mask)) for t in first]
    N, T = len(task_lists), len(first)
    frame, weight, target = np.empty((N, T), dtype=np.intc), np.empty((N, T)), np.zeros((N, T, 12))
    for n, tasks in enumerate(task_lists):
        if [(t.kind, tuple(t.mask)) for t in tasks] != shape:
            raise InvalidInput(f"task list {n} has other kinds or masks than the first: {[t.name for t in tasks]}")
        for j, t in enumerate(tasks):
            weight[n, j] = t.weight
            if t.kind == "com":
                frame[n, j] = -1
                target[n, j, 9:] = np.asarray(t.target, dtype=float)
            else:
                frame[n, j] = m.getFrameId(t.frame)
                target[n, j, :9] = t.target.rotation.reshape(9)  # type: ignore[attr-defined]
                target[n, j, 9:] = t.target.translation  # type: ignore[attr-defined]
    mask = np.array([[*t.mask[:3], False, False, False] if t.kind == "com" else list(t.mask) for t in first],
                    dtype=bool)
    lo, hi = m.lowerPositionLimit, m.upperPositionLimit
    limited = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    if m.nq > m.nv:
        limited[:7] = False  # the free flyer's position and quaternion are not limited
    Q, _, failed, slot, error = ext.solve_sequence(m.saveToString(), q, frame, mask, weight, target, limited,
                                                   float(tol), int(max_iter), float(damping))
    if failed >= 0:
        t = task_lists[failed][slot]
        raise _unreachable(max_iter, t.name or t.frame or t.kind, error, tol)
    return np.asarray(Q)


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




def numeric_ik(name: str):
    """The numerical IK provider ``name``: ``"dls"`` (:func:`solve_numeric_ik`, the
    default) or ``"pink"`` (:func:`biped_pin.kinematics.pink_ik.solve_pink_ik`).
    Both take (robot, tasks, q_init, tol=...) and return (q, iterations).
    """
    if name == "dls":
        return solve_numeric_ik
    if name == "pink":
        from biped_pin.kinematics.pink_ik import solve_pink_ik

        return solve_pink_ik
    raise InvalidInput(f"ik = {name!r}, expected 'dls' or 'pink'")


__all__ = ["Task", "compiled_ik", "numeric_ik", "single_support_tasks", "solve_numeric_ik", "solve_numeric_ik_sequence",
           "task_errors", "thesis_tasks"]
