"""The thesis robot's compiled MuJoCo contact plant: the ``biped-pin-native`` extension's
stand and walk of :class:`~biped_pin.sim.contact.ContactPlant` (``contact-planar`` and the
thesis robot's ``contact-3d``).

The extension (``native/src/contact_planar.cpp`` with ``welded_law.hpp`` and
``mujoco_contact.hpp``) runs the Python loop's ticks on the same ``mjModel`` and ``mjData``
(passed by address): each phase's law (PD, PD + gravity, PID or computed torque, reset at
each phase) on the stance leg's coordinates, the landing blend of a double support, the
motor inverse (4.10) with the supply limit, ``mj_step`` through MuJoCo's C API with its
warnings read after every step, and the logged sole wrenches. ``engine="python"`` runs the
reference; the tests compare the two.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]

ENGINES = ("auto", "compiled", "python")
"""``compiled``: the compiled loop (the thesis's four laws, Table 4.1's motors or ideal
actuators); ``python``: the reference loop; ``auto``: the compiled one where it applies."""


def extension():
    """The extension's module for this plant (``contactplanar``), or None when it is not
    installed or was built for another Pinocchio or MuJoCo than the ones installed.
    """
    from biped_pin.sim.native_contact import mujoco_module

    return mujoco_module("contactplanar")


def resolve(engine: str, controller, bank) -> str:
    """The loop to run, ``"compiled"`` or ``"python"``, for ``engine``, the law and the motors.

    Raises:
        InvalidParameter: an unknown engine, or ``"compiled"`` where it cannot run, saying why.
    """
    from biped_pin.sim import native
    from biped_pin.sim.native_contact import choose

    if engine not in ENGINES:
        raise InvalidParameter(f"engine = {engine!r}, expected one of {ENGINES} for the thesis robot's contact plant")
    if engine == "python":
        return "python"
    reason = native.why_not(controller, bank, "rk4", True, True)
    if reason is None and extension() is None:
        reason = "the biped-pin-native extension is not installed or not built for this pin and mujoco"
    return choose(engine, reason)


def run(links, model, data, controller, bank, phases: Sequence, feet: Sequence[set[int]], sites: Sequence[int],
        nroot: int, nvroot: int, substeps: int, settle: float, dt: float, standing_limit: float, hold: Array,
        torso: int, push, progress) -> tuple:
    """The compiled stand and walk on ``model`` and ``data`` (MuJoCo's, loaded and pressed to
    the floor), the law on its own model (``links``, the robot's, for a law without one):
    (samples logged, failure kind (0 none, 1 a MuJoCo warning while standing, 2 standing
    trouble, 3 a MuJoCo warning in the walk), the tick it happened at, the MuJoCo
    steps done in it, the soles' forces at standing trouble (2, 3) [N], then the log: q, qd,
    qdd, q_ref, V, base (N, 4, 4), sole force, sole CoP, ZMP) and the walk's ticks (time [s],
    phase, left stance) as ContactPlant's loop takes them (each phase's samples, the first
    one of every later phase skipped).
    """
    from biped_pin.sim import native
    from biped_pin.sim.motor import IdealActuators

    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    i32 = lambda a: np.ascontiguousarray(a, dtype=np.int32)  # noqa: E731
    t_log, t_law, qr, vr, ar, which, left, bt, bT, q0 = [], [], [], [], [], [], [], [], [], []
    for i, ph in enumerate(phases):
        ref, s = ph.reference, slice(0 if i == 0 else 1, None)
        n = ref.time[s].size
        t_log.append(ph.start + ref.time[s])
        t_law.append(ref.time[s])
        qr.append(ref.q[s])
        vr.append(ref.qd[s])
        ar.append(ref.qdd[s])
        which.append(np.full(n, i))
        left.append(np.full(n, ph.frame_leg == "left"))
        blended = ph.kind == "ds" and ph.stance is not None
        bt.append(ref.time[s] - ref.time[0] if blended else np.zeros(n))
        bT.append(np.full(n, float(ref.time[-1] - ref.time[0]) if blended else -1.0))
        q0.append(ref.q[0])
    geom_foot = np.full(model.ngeom, -1, dtype=np.int32)
    for j in (1, 0):  # a geom of both feet counts as the right one's, as sole_wrenches takes it
        geom_foot[list(feet[j])] = j
    one = np.ones(7)
    kind = native.LAWS[type(controller).__name__]
    gV, _ = bank.linear_coefficients()
    rf, inv, kbr = bank.inverse_coefficients()
    ideal = isinstance(bank, IdealActuators)
    push_row = np.zeros(0) if push is None else np.array([push[0], push[1], *push[2]], dtype=float)
    ticks = (np.concatenate(t_log), np.concatenate(which), np.concatenate(left))
    return extension().simulate_contact_planar(
        getattr(controller, "model", links).saveToString(), model._address, data._address, kind,
        f(controller.kp * one), f(controller.kv * one),
        f(getattr(controller, "ki", 0.0) * one), f(getattr(controller, "damping", 0.0) * one), ideal, f(rf),
        f(bank.armature), f(inv), f(kbr), f(bank.v_max), bool(np.isfinite(bank.v_max).any()), f(gV),
        f(ticks[0]), f(np.concatenate(t_law)), f(np.concatenate(qr)), f(np.concatenate(vr)),
        f(np.concatenate(ar)), i32(np.concatenate(which)), i32(np.concatenate(left)), f(np.concatenate(bt)),
        f(np.concatenate(bT)), f(np.stack(q0)), i32(sites), geom_foot, int(nroot), int(nvroot), int(substeps),
        int(round(settle / dt)), float(dt), float(standing_limit), f(hold), int(torso), push_row,
        progress or (lambda done, total: None)), ticks


__all__ = ["ENGINES", "extension", "resolve", "run"]
