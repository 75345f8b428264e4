"""Running MuJoCo honestly: its own warnings read after every step, and a loaded start.

MuJoCo does not stop a simulation that goes bad. When an acceleration turns
non-finite or huge it warns once and, unless told otherwise, resets the state and
carries on, so a log of finite numbers can hide a blow-up. The contact plants
build their models with that reset disabled (``autoreset="disable"``,
:mod:`biped_pin.sim.mujoco_model`), and :class:`Watch` reads MuJoCo's warning
counters (``mjData.warning``: bad acceleration, position, velocity or control,
contact or constraint buffers full, bad inertia) after every step: the first one
ends the run as ``diverged``, with the warning's name and its text.

:func:`press_to_floor` starts a robot loaded: its soles pressed into the floor to
the depth at which the contact carries the robot at rest.
"""

from __future__ import annotations

import re
from collections.abc import Callable

import numpy as np

_CLOCK = re.compile(r"\s*Time = [-0-9.eE+]+\.?")

WARNING_NAMES = {
    "mjWARN_INERTIA": "a body's inertia is not positive definite",
    "mjWARN_CONTACTFULL": "the contact buffer is full",
    "mjWARN_CNSTRFULL": "the constraint buffer is full",
    "mjWARN_BADQPOS": "a bad (non-finite or huge) position",
    "mjWARN_BADQVEL": "a bad (non-finite or huge) velocity",
    "mjWARN_BADQACC": "a bad (non-finite or huge) acceleration",
    "mjWARN_BADCTRL": "a bad (non-finite or huge) control",
}
"""The MuJoCo warnings that end a run, and what each says."""


class Watch:
    """MuJoCo's warnings during a run: collected (not written to ``MUJOCO_LOG.TXT``,
    not printed) and reported by :meth:`check`. A context manager: it installs its
    handler on entry and restores the previous one on exit.
    """

    def __init__(self) -> None:
        self.messages: list[str] = []
        self._previous: Callable[[str], None] | None = None

    def __enter__(self) -> Watch:
        import mujoco

        self._previous = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(self.messages.append)
        return self

    def __exit__(self, *exc) -> None:
        import mujoco

        mujoco.set_mju_user_warning(self._previous)

    def check(self, data) -> str | None:
        """What went wrong, or None: the first of MuJoCo's warnings that ``data`` counted."""
        import mujoco

        counted = [(name, meaning, data.warning[int(getattr(mujoco.mjtWarning, name))])
                   for name, meaning in WARNING_NAMES.items()]
        counted = [c for c in counted if c[2].number > 0]
        if not counted:
            return None
        name, meaning, w = counted[0]
        also = "".join(f", then {c[0]}" for c in counted[1:])
        # MuJoCo's own text, without its clock (which counts the standing phase too).
        text = f"; {_CLOCK.sub('', self.messages[0]).strip()}" if self.messages else ""
        return f"MuJoCo {name} ({meaning}, index {w.lastinfo}{also}{text})"


MAX_SETTLE = 600.0
"""[s] The longest stand before a walk."""


def check_settle(settle) -> float:
    """A MuJoCo plant's stand before the walk [s], checked: a finite number from 0 to
    :data:`MAX_SETTLE`.

    Raises:
        InvalidParameter: Anything else.
    """
    from biped_pin.errors import InvalidParameter

    if isinstance(settle, bool) or not isinstance(settle, (int, float)) or not np.isfinite(settle) \
            or not 0 <= settle <= MAX_SETTLE:
        raise InvalidParameter(f"settle = {settle!r} s, expected a finite number >= 0 and <= {MAX_SETTLE:g}")
    return float(settle)


STANDING_FORCE = 10.0
"""A standing robot whose ground force passes this many times its weight has blown up
(the verdict's default ``Criteria.ground_force``)."""


def contact_parameters(solref, solimp) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """MuJoCo's contact ``solref`` (time constant [s] > 0, damping ratio > 0) and ``solimp``
    (d0, d_width in (0, 1), width [m] > 0, midpoint, power), checked.

    Raises:
        InvalidParameter: Another shape or value.
    """
    from biped_pin.errors import InvalidParameter

    try:
        ref, imp = tuple(float(v) for v in solref), tuple(float(v) for v in solimp)
    except (TypeError, ValueError):
        raise InvalidParameter(f"solref = {solref!r}, solimp = {solimp!r}: expected sequences of numbers") from None
    if len(ref) != 2 or not all(np.isfinite(v) and v > 0 for v in ref):
        raise InvalidParameter(f"solref = {solref!r}, expected (time constant [s] > 0, damping ratio > 0)")
    if len(imp) != 5 or not all(np.isfinite(imp)) or not (0 < imp[0] < 1 and 0 < imp[1] < 1 and imp[2] > 0):
        raise InvalidParameter(f"solimp = {solimp!r}, expected (d0, d_width in (0, 1), width [m] > 0, midpoint, power)")
    return ref, imp


def standing_trouble(force, soles: tuple[int, ...], weight: float) -> str | None:
    """What went wrong while a robot stood before its walk, or None: a sole of ``soles``
    (0 right, 1 left) that should carry it lifted off the floor, or the ground's force
    passed :data:`STANDING_FORCE` times the ``weight`` [N]. ``force``: each sole's
    ground force (2, 3) [N], world.
    """
    total = float(np.linalg.norm(np.sum(force, axis=0)))
    if not total <= STANDING_FORCE * weight:
        return f"ground force {total:.4g} N, {total / weight:.3g} times the robot's weight"
    for j in soles:
        if not force[j][2] > 0.0:
            return f"the {('right', 'left')[j]} sole lifted off the floor"
    return None


def press_to_floor(model, data, height: int, vertical: int, ctrl: np.ndarray | None = None,
                   deepest: float = 1e-3) -> float:
    """Lower the robot (its root's height ``qpos[height]``) into the floor until the
    contact holds it at rest: the root's vertical acceleration ``qacc[vertical]`` is
    zero at zero velocity, with ``ctrl`` applied. Returns that depth [m].

    A robot that starts with its soles just touching carries nothing on them while
    its joints already hold its weight: the floor's first millisecond is a fall.
    MuJoCo's soft contact carries a load at a penetration set by its ``solref`` and
    ``solimp``; this finds it by bisection (to 1e-9 m) between 0 and ``deepest`` [m].
    """
    import mujoco

    z0 = float(data.qpos[height])
    data.qvel[:] = 0.0
    if ctrl is not None:
        data.ctrl[:] = ctrl

    def accel(depth: float) -> float:
        data.qpos[height] = z0 - depth
        mujoco.mj_forward(model, data)
        return float(data.qacc[vertical])

    lo, hi = 0.0, deepest
    if accel(hi) <= 0.0:  # never deep enough: leave it at the deepest (the walk's verdict will tell)
        return hi
    while hi - lo > 1e-9:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if accel(mid) < 0.0 else (lo, mid)
    accel(hi)
    return hi


__all__ = ["MAX_SETTLE", "STANDING_FORCE", "WARNING_NAMES", "Watch", "check_settle", "contact_parameters",
           "press_to_floor", "standing_trouble"]
