"""A push: a world-frame force on the robot's base (or the thesis robot's torso) for a while.

The contact plants (:class:`~biped_pin.sim.contact.ContactPlant`,
:class:`~biped_pin.sim.contact_floating.FloatingContactPlant`) take it as
``push=(start [s], end [s], (fx, fy, fz) [N])`` on the walk's clock (0 when the walk
starts, after the plant's standing phase).
"""

from __future__ import annotations

import math

from biped_pin.errors import InvalidParameter

MAX_PUSH_FORCE = 1e4
"""[N] the largest push component accepted (about ten robots' weight)."""

MAX_PUSH_TIME = 1e4
"""[s] the latest push start and the longest push accepted."""

Push = tuple[float, float, tuple[float, float, float]]


def check_push(push) -> Push | None:
    """``push`` as floats, or None for no push.

    Raises:
        InvalidParameter: Not (start, end, (fx, fy, fz)) with 0 <= start < end, both finite and
            at most :data:`MAX_PUSH_TIME`, and each force component finite and at most
            :data:`MAX_PUSH_FORCE` in magnitude.
    """
    if push is None:
        return None
    try:
        start, end, force = push
        fx, fy, fz = (float(f) for f in force)
        start, end = float(start), float(end)
    except (TypeError, ValueError):
        raise InvalidParameter(f"push = {push!r}, expected (start [s], end [s], (fx, fy, fz) [N])") from None
    if not (math.isfinite(start) and math.isfinite(end) and 0 <= start < end and start <= MAX_PUSH_TIME
            and end - start <= MAX_PUSH_TIME):
        raise InvalidParameter(f"push from {start} s to {end} s: expected 0 <= start < end, finite, a start and a "
                               f"length of at most {MAX_PUSH_TIME:g} s")
    if not all(math.isfinite(f) and abs(f) <= MAX_PUSH_FORCE for f in (fx, fy, fz)):
        raise InvalidParameter(f"push force ({fx}, {fy}, {fz}) N: expected finite components of at most "
                               f"{MAX_PUSH_FORCE:g} N")
    return start, end, (fx, fy, fz)


__all__ = ["MAX_PUSH_FORCE", "MAX_PUSH_TIME", "Push", "check_push"]
