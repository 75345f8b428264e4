"""Numerical inverse kinematics on frame and centre-of-mass tasks, for robots with no closed form.

:func:`solve_numeric_ik` is damped least squares on the stacked tasks
(:mod:`biped_pin.kinematics.tasks`) with the joint limits enforced by
projection: the reference the pink-based provider is measured against
(docs/robots.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidInput, UnreachableTarget
from biped_pin.kinematics.tasks import Task, task_error_and_jacobian

Array = NDArray[np.float64]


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
            e, J = task_error_and_jacobian(robot, q, t)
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
    raise _unreachable(max_iter, worst[1], worst[0], tol, at_limits(m, q))


def at_limits(model: pin.Model, q: Array) -> list[str]:
    """The joints of ``q`` at one of their position limits, as "name at its limit x rad"."""
    out = []
    for j in range(1, model.njoints):
        if model.joints[j].nq != 1:
            continue
        i = model.joints[j].idx_q
        lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        if np.isfinite(lo) and np.isfinite(hi) and hi > lo:
            for bound in (lo, hi):
                if abs(q[i] - bound) < 1e-9:
                    out.append(f"{model.names[j]} at its limit {bound:.4g} rad")
    return out


def _unreachable(max_iter: int, task: str, error: float, tol: float, limits: Sequence[str] = ()) -> UnreachableTarget:
    shown = ", ".join(limits[:4]) + (f" and {len(limits) - 4} more" if len(limits) > 4 else "")
    at = f" ({shown})" if limits else ""
    return UnreachableTarget(
        f"numerical IK did not reach its targets in {max_iter} iterations: task {task!r} still misses by "
        f"{error:.3g} (m or rad), expected < {tol:g}; the target is out of reach or against a joint limit{at}")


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
    if failed >= 0:  # the Python loop from the last sample solved names the joints at their limits
        start = np.asarray(Q)[failed - 1] if failed > 0 else q
        solve_numeric_ik(robot, task_lists[failed], start, tol, max_iter, damping)  # raises, naming them
        t = task_lists[failed][slot]  # (if the Python loop converged where the compiled one did not)
        raise _unreachable(max_iter, t.name or t.frame or t.kind, error, tol)
    return np.asarray(Q)


__all__ = ["at_limits", "compiled_ik", "solve_numeric_ik", "solve_numeric_ik_sequence"]
