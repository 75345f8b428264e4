"""The compiled MuJoCo contact plant: the ``biped-pin-native`` extension's stand and walk of
:class:`~biped_pin.sim.contact_floating.FloatingContactPlant` under the law ``"wbc"``.

The extension (``native/src/contact3d.cpp`` and ``wbc_law.hpp``) runs the Python loop's
ticks on the same ``mjModel`` and ``mjData`` (passed by address): the plan read as
:class:`~biped_pin.control.whole_body.PlanReference` reads it, the law of
:class:`~biped_pin.control.balance.BalancedWholeBody` (its contact transitions, the DCM
stabiliser, the step adjuster, the QP of :class:`~biped_pin.control.task_qp.WholeBodyQP`
solved by the DAQP release the Python law calls through qpsolvers), ``mj_step`` through
MuJoCo's C API with its warnings read after every step, and the logged sole wrenches.
Every constant comes from the Python law (:func:`law_parameters`). ``engine="python"``
runs the reference; the tests compare the two on Talos and G1.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]

ENGINES = ("auto", "compiled", "python")
"""``compiled``: the compiled loop (the law ``"wbc"``); ``python``: the reference loop;
``auto``: the compiled one where the extension is installed and the law is ``"wbc"``."""


def mujoco_module(name: str):
    """The extension's MuJoCo module ``name`` (``"contact3d"``, ``"contactplanar"``), or None when
    it is not installed or was built for another Pinocchio or MuJoCo than the ones installed.
    """
    import importlib

    import mujoco  # first: the extension links to the libmujoco this loads
    import pinocchio as pin  # and to this libpinocchio

    try:
        module = importlib.import_module(f"biped_pin_native.{name}")
    except ImportError:
        return None
    if module.PIN_VERSION != pin.__version__ or module.MUJOCO_VERSION != mujoco.mj_version():
        return None
    return module


def extension():
    """The extension's contact module (:func:`mujoco_module` ``"contact3d"``), or None."""
    return mujoco_module("contact3d")


def choose(engine: str, reason: str | None) -> str:
    """``"compiled"``, or ``"python"`` where the compiled loop cannot run for ``reason``.

    Raises:
        InvalidParameter: ``engine = "compiled"`` with a reason.
    """
    if reason is None:
        return "compiled"
    if engine == "compiled":
        raise InvalidParameter(f"engine = 'compiled': {reason}")
    return "python"


def resolve(engine: str, law: str) -> str:
    """The loop to run, ``"compiled"`` or ``"python"``, for ``engine`` and the law's name.

    Raises:
        InvalidParameter: an unknown engine, or ``"compiled"`` where it cannot run, saying why.
    """
    if engine not in ENGINES:
        raise InvalidParameter(f"engine = {engine!r}, expected one of {ENGINES} for the MuJoCo contact plant")
    if engine == "python":
        return "python"
    reason = None
    if law != "wbc":
        reason = f"the law {law!r} runs in Python here (the compiled contact plant runs 'wbc')"
    elif extension() is None:
        reason = ("the biped-pin-native extension is not installed (pip install ./native) or not built for this "
                  "pin and mujoco")
    return choose(engine, reason)


def law_parameters(law) -> dict:
    """Every constant of a :class:`~biped_pin.control.balance.BalancedWholeBody` the compiled
    law needs, by the names ``native/src/contact3d.cpp`` reads.
    """
    from dataclasses import asdict

    from biped_pin.control import balance, task_qp
    from biped_pin.sim.wrench_qp import regularisation_weights

    qp, st, adj = law.qp, law.stabiliser, law.adjuster
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    p: dict[str, object] = {k: float(v) for k, v in asdict(law.w).items()}
    p.update(fid_right=int(qp.fid["right"]), fid_left=int(qp.fid["left"]), mass=qp.mass, weight=float(law.weight),
             effort=f(qp.effort), speed=f(qp.speed), pos_lo=f(qp.position[0]), pos_hi=f(qp.position[1]),
             headroom=task_qp.TORQUE_HEADROOM, speed_horizon=task_qp.SPEED_HORIZON, no_bound=task_qp.NO_BOUND,
             force_w1=f(regularisation_weights(0, 1)), force_w2=f(regularisation_weights(0, 2)),
             omega=st.omega, k_dcm=st.k_dcm, kp_z=st.kp_z, kv_z=st.kv_z, adjust=adj is not None,
             room=f(adj.room if adj else np.zeros(2)), reach=f(adj.reach if adj else np.zeros(2)),
             inward=float(adj.inward) if adj else 0.0, touch_height=balance.TOUCH_HEIGHT,
             landing_speed=balance.LANDING_SPEED, late_limit=balance.LATE_LIMIT, force_ramp=balance.FORCE_RAMP,
             landing_freeze=balance.LANDING_FREEZE, recovery_error=balance.RECOVERY_ERROR,
             corners_right=f(law.corners["right"]), corners_left=f(law.corners["left"]))
    for name, sides in (("right", ("right",)), ("left", ("left",)), ("both", ("right", "left"))):
        for tail, recovering in (("", False), ("_recovery", True)):
            G, h = qp.sole_rows(sides, recovering)
            p[f"G_{name}{tail}"], p[f"h_{name}{tail}"] = f(G), f(h)
    return p


def run(pin_model, model, data, law, times: Array, plan, which: Array, starts: Array, ends: Array,
        sides: list[tuple[str, ...]], lifting: list[str | None], smap, feet: list[set[int]], base: int,
        substeps: int, n_stand: int, standing_limit: float, push, progress) -> tuple:
    """The compiled stand and walk on ``model`` and ``data`` (MuJoCo's, loaded and pressed to
    the floor): (samples logged, failure kind (0 none, 1 a MuJoCo warning while standing, 2
    standing trouble, 3 a MuJoCo warning in the walk), the tick it happened at, the MuJoCo
    steps done in it, the soles' forces at standing trouble (2, 3) [N], the QP's ticks
    without its torque bounds, then the log: q, v, a, q_ref, tau, step, sole force, sole CoP,
    ZMP, and the soles' force and CoP over each control period).
    """
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    i32 = lambda a: np.ascontiguousarray(a, dtype=np.int32)  # noqa: E731
    mask = {("right",): 1, ("left",): 2, ("right", "left"): 3}
    geom_foot = np.full(model.ngeom, -1, dtype=np.int32)
    for j in (1, 0):  # a geom of both feet counts as the right one's, as sole_wrenches takes it
        geom_foot[list(feet[j])] = j
    push_row = np.zeros(0) if push is None else np.array([push[0], push[1], *push[2]], dtype=float)
    args = (
        pin_model.saveToString(), model._address, data._address, law_parameters(law), f(times), f(plan.time),
        f(plan.q), f(plan.v), f(plan.a), i32(which), f(starts), f(ends), i32([mask[tuple(s)] for s in sides]),
        i32([-1 if s is None else ("right", "left").index(s) for s in lifting]), i32(smap.pin_q), i32(smap.pin_v),
        i32(smap.mj_q), i32(smap.mj_v), i32(smap.act), geom_foot, int(base), int(substeps), int(n_stand),
        float(standing_limit), push_row, progress or (lambda done, total: None))
    return extension().simulate_contact3d(*args)


__all__ = ["ENGINES", "choose", "extension", "law_parameters", "mujoco_module", "resolve", "run"]
