"""The largest push a walk survives, by bisection on the push's force.

A push is a world force F d (d a unit direction) on the base, the thesis robot's torso,
for ``duration`` s from ``start`` s of the walk, in a MuJoCo contact plant
(:mod:`biped_pin.sim.push`). The walk survives when its verdict is ``walks``.
The search doubles the force from ``first`` N until a walk fails (or ``max_force`` N
survives), then bisects between the last survivor and the first failure down to
``resolution`` N. Bisection finds *an* edge: survival need not be monotone in the force
(docs/contact.md: PD + gravity fails at 3 N and passes at 12 N), so the result states the
two forces it rests on and every force it walked.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from biped_pin.errors import InvalidParameter

MAX_WALKS = 40  # a search's walks at most: doubling to 1e4 N takes 11, bisecting to 1e-3 N about 24 more


@dataclass(frozen=True)
class PushLimit:
    """What the search found.

    Attributes:
        survived: The largest force that walked next to a failing one [N] (0 when the
            unpushed walk fails; ``max_force`` when nothing failed).
        failed: The smallest force above ``survived`` that failed [N] (inf when none did).
        impulse: ``survived * duration`` [N s].
        failure: The verdict line of the walk at ``failed`` ("" when none failed).
        tried: Every (force [N], walked) of the search, in order.
    """

    survived: float
    failed: float
    impulse: float
    failure: str
    tried: tuple[tuple[float, bool], ...]


def largest_push(robot, direction: Sequence[float] = (1.0, 0.0, 0.0), *, start: float = 1.0, duration: float = 0.1,
                 n_steps: int = 2, plant: str | None = None, resolution: float = 1.0, first: float = 8.0,
                 max_force: float = 2000.0, **walk_options) -> PushLimit:
    """The largest push along ``direction`` that the walk survives, within ``resolution`` N.

    Args:
        robot: The robot.
        direction: The push's world direction (normalised here).
        start: When the push begins [s of the walk].
        duration: For how long it pushes [s].
        n_steps: The walk's steps.
        plant: A MuJoCo contact plant (``"contact-planar"`` for the thesis robot by default,
            ``"contact-3d"`` for a floating one).
        resolution: The search's resolution [N].
        first: The first force tried [N].
        max_force: The largest force tried [N].
        walk_options: The rest of :func:`biped_pin.walk`'s arguments (controller, criteria, gait...).

    Raises:
        InvalidParameter: A zero or non-finite direction, or bounds that are not
            0 < resolution <= first <= max_force, finite.
    """
    from biped_pin.gait.engine import walk
    from biped_pin.sim.push import MAX_PUSH_FORCE

    if "push" in walk_options:
        raise InvalidParameter("largest_push sets the walk's push itself; expected no push= among the walk's options")
    d = np.asarray(direction, dtype=float)
    if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0:
        raise InvalidParameter(f"direction = {direction!r}, expected three finite numbers, not all zero")
    d = d / np.linalg.norm(d)
    if not (all(math.isfinite(x) for x in (resolution, first, max_force))
            and 0 < resolution <= first <= max_force <= MAX_PUSH_FORCE):
        raise InvalidParameter(f"resolution {resolution} N, first {first} N, max_force {max_force} N: expected "
                               f"0 < resolution <= first <= max_force <= {MAX_PUSH_FORCE:g}")
    if plant is None:
        plant = "contact-planar" if robot.base == "welded" else "contact-3d"
    tried: list[tuple[float, bool]] = []
    lines: dict[float, str] = {}

    def walks(force: float) -> bool:
        if len(tried) >= MAX_WALKS:
            raise InvalidParameter(f"the search took {MAX_WALKS} walks; give a coarser resolution")
        push = None if force == 0 else (start, start + duration, tuple(float(x) for x in force * d))
        log = walk(robot, n_steps, plant=plant, push=push, **walk_options)
        tried.append((force, log.walks))
        lines[force] = log.verdict_line()
        return log.walks

    if not walks(0.0):
        return PushLimit(0.0, 0.0, 0.0, lines[0.0], tuple(tried))
    lo, hi = 0.0, first
    while walks(hi):
        if hi >= max_force:
            return PushLimit(hi, math.inf, hi * duration, "", tuple(tried))
        lo, hi = hi, min(2 * hi, max_force)
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        if walks(mid):
            lo = mid
        else:
            hi = mid
    return PushLimit(lo, hi, lo * duration, lines[hi], tuple(tried))


__all__ = ["MAX_WALKS", "PushLimit", "largest_push"]
