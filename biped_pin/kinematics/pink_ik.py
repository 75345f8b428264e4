"""Numerical IK through pink (task-based differential IK on Pinocchio, a QP per iteration).

The same :class:`~biped_pin.kinematics.tasks.Task` list as the damped least
squares of :mod:`biped_pin.kinematics.numeric`, solved by pink: each task a
weighted pink task (a frame's placement or the CoM), the model's joint limits as
the QP's inequality constraints, DAQP as the solver. Iterates full steps
(``dt`` = 1) until every task's error is below ``tol``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import ModelLoadError, UnreachableTarget
from biped_pin.kinematics.tasks import Task, task_errors

Array = NDArray[np.float64]


def _pink_tasks(tasks: Sequence[Task]) -> list:
    from pink.tasks import ComTask, FrameTask

    out = []
    for t in tasks:
        mask = np.asarray(t.mask, dtype=float)
        if t.kind == "com":
            task = ComTask(cost=t.weight * mask[:3])
            task.set_target(np.asarray(t.target, dtype=float))
        else:
            # pink's frame error is in the frame's own axes; the masks used here are
            # whole groups (position, orientation), for which the axes do not matter.
            task = FrameTask(t.frame, position_cost=t.weight * mask[:3], orientation_cost=t.weight * mask[3:])
            task.set_target(t.target)
        out.append(task)
    return out


def solve_pink_ik(robot: pin.RobotWrapper, tasks: Sequence[Task], q_init: Array, tol: float = 1e-9,
                  max_iter: int = 200, solver: str = "daqp") -> tuple[Array, int]:
    """Solve the tasks with pink; returns (q, iterations).

    Raises:
        ModelLoadError: pink (``pin-pink``) or the QP solver is not installed.
        UnreachableTarget: Not converged: names the task with the largest error.
    """
    try:
        import pink
    except ImportError as exc:
        raise ModelLoadError("pink is not installed (pip install 'biped-pin[pink]')") from exc
    m = robot.model
    ptasks = _pink_tasks(tasks)
    cfg = pink.Configuration(m, m.createData(), np.array(q_init, dtype=float))
    worst = max(task_errors(robot, cfg.q, tasks))
    for it in range(max_iter):
        if worst[0] < tol:
            return cfg.q.copy(), it
        v = pink.solve_ik(cfg, ptasks, 1.0, solver=solver, damping=1e-12, safety_break=False)
        cfg.integrate_inplace(v, 1.0)
        worst = max(task_errors(robot, cfg.q, tasks))
    raise UnreachableTarget(
        f"pink IK did not reach its targets in {max_iter} iterations: task {worst[1]!r} still misses by "
        f"{worst[0]:.3g} (m or rad); the target is out of reach or against a joint limit"
    )


__all__ = ["solve_pink_ik"]
