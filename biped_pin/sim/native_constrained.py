"""The compiled constrained plant: the ``biped-pin-native`` extension's closed loop of
:func:`biped_pin.sim.constrained.simulate_biped`, and when it applies.

The extension (``native/src/constrained.cpp``) runs the same loop as the Python reference:
the plan read as :class:`~biped_pin.control.whole_body.PlanReference` reads it, the
contact-consistent computed torque of :class:`~biped_pin.control.whole_body.ContactConsistentCT`
(its double-support split by the QP of :mod:`biped_pin.sim.wrench_qp`, solved by the same
DAQP release, built from its sources), Pinocchio's ``constraintDynamics`` with the soles'
6D constraints, semi-implicit Euler, and the logged sole wrenches, centres of pressure and
ZMP. ``engine="python"`` runs the reference; the tests compare the two on Talos and G1.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]

ENGINES = ("auto", "compiled", "python")
"""``compiled``: the compiled loop; ``python``: the reference loop; ``auto``: the compiled
one where the extension is installed."""

_SIDES = {("right",): 1, ("left",): 2, ("right", "left"): 3}


def extension():
    """The extension's constrained module, or None when it is not installed or built for another Pinocchio."""
    import pinocchio as pin  # first: the extension links to the libpinocchio this loads

    try:
        from biped_pin_native import constrained
    except ImportError:
        return None
    return constrained if constrained.PIN_VERSION == pin.__version__ else None


def resolve(engine: str) -> str:
    """The loop to run, ``"compiled"`` or ``"python"``, for ``engine``.

    Raises:
        InvalidParameter: an unknown engine, or ``"compiled"`` without the extension.
    """
    if engine not in ENGINES:
        raise InvalidParameter(f"engine = {engine!r}, expected one of {ENGINES} for a floating-base biped")
    if engine == "python":
        return "python"
    if extension() is None:
        if engine == "compiled":
            raise InvalidParameter("engine = 'compiled': the biped-pin-native extension is not installed "
                                   "(pip install ./native) or not built for this pin")
        return "python"
    return "compiled"


def side_codes(plan_sides: Sequence[tuple[str, ...]]) -> NDArray[np.int32]:
    """The soles on the floor per plan sample as the extension's codes: 1 right, 2 left, 3 both."""
    try:
        return np.array([_SIDES[tuple(s)] for s in plan_sides], dtype=np.int32)
    except KeyError as exc:
        raise InvalidParameter(f"plan sides {exc.args[0]!r}, expected ('right',), ('left',) or ('right', 'left')") \
            from None


def run(model, times: Array, plan_time: Array, plan_q: Array, plan_v: Array, plan_a: Array,
        plan_sides: Sequence[tuple[str, ...]], soles: tuple[int, int], kp: float, kv: float, dt: float,
        baumgarte: tuple[float, float], prox: tuple[float, float, int], law) -> tuple[int, int, tuple[Array, ...]]:
    """The compiled loop: (samples run before the state diverged, ticks whose
    double-support split took the least-squares fallback, (q, v, a, q_ref, tau, force,
    sole_force, sole_cop, zmp, error)), each (N, ...) as :class:`~biped_pin.sim.constrained.ConstrainedRun`.

    ``model``: the plant's model (the law sees the same one); ``soles``: the right and left
    sole frame ids; ``prox``: constraintDynamics' (accuracy, mu, max_iter); ``law``: the
    :class:`~biped_pin.control.whole_body.ContactConsistentCT` whose split constraints and weights it uses.
    """
    from biped_pin.sim.wrench_qp import REGULARISATION

    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    n_run, fallbacks, *out = extension().simulate_constrained(
        model.saveToString(), f(times), f(plan_time), f(plan_q), f(plan_v), f(plan_a), side_codes(plan_sides),
        int(soles[0]), int(soles[1]), float(kp), float(kv), float(dt), float(baumgarte[0]), float(baumgarte[1]),
        float(prox[0]), float(prox[1]), int(prox[2]), law.wrench == "qp", f(law.G_ds), f(law.h_ds), f(law.w_ds),
        REGULARISATION)
    return int(n_run), int(fallbacks), tuple(out)


__all__ = ["ENGINES", "extension", "resolve", "run", "side_codes"]
