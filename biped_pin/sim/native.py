"""The compiled welded-plant loop: the ``biped-pin-native`` extension, and when it applies.

The extension (``native/``, C++ on the pin wheel's libpinocchio, built by nanobind and
scikit-build-core) runs :func:`biped_pin.sim.welded.simulate`'s closed loop (the law, the
motor inverse (4.10), ABA with the motors (4.14), RK4 with held voltages) and the logged
ground reaction (3.1)-(3.5), the same floating-point operations in the same order. The
Python loop stays the reference: ``engine="python"`` runs it, and the tests compare the two.

It applies to the thesis's four laws (PD, PD + gravity, PID, computed torque) with Table
4.1's motors or ideal actuators, RK4 with the law's output held; anything else (another
law, a reference function, the scipy integrator) runs in Python.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]

ENGINES = ("auto", "closed-form", "compiled", "python")
"""``compiled``: the compiled loop on libpinocchio's ABA (any welded robot of revolute
joints); ``closed-form``: the same loop on the thesis robot's dynamics in closed form
(the corrected section 2.5, generated C++, checked against Pinocchio before use);
``python``: the reference loop; ``auto``: the first of closed-form, compiled, python
that applies."""

LAWS = {"PD": 0, "PDGravity": 1, "PID": 2, "ComputedTorque": 3}
"""The laws the compiled loops run, by class name, and their index in the extension."""


def extension():
    """The extension module, or None when it is not installed or built for another Pinocchio."""
    import pinocchio as pin  # first: the extension links to the libpinocchio this loads

    try:
        from biped_pin_native import welded
    except ImportError:
        return None
    return welded if welded.PIN_VERSION == pin.__version__ else None


def why_not(controller, bank, integrator: str, hold: bool, sampled: bool) -> str | None:
    """Why the compiled loop cannot run this simulation (None: it can)."""
    from biped_pin.sim.motor import IdealActuators, MotorBank

    if extension() is None:
        return "the biped-pin-native extension is not installed (pip install ./native) or not built for this pin"
    if type(controller).__name__ not in LAWS or type(controller).__module__ not in (
            "biped_pin.control.classical", "biped_pin.control.computed_torque"):
        return f"the law {type(controller).__name__} has no compiled form (PD, PDGravity, PID, ComputedTorque do)"
    if type(bank) not in (MotorBank, IdealActuators):
        return f"the actuators {type(bank).__name__} have no compiled form (MotorBank, IdealActuators do)"
    if type(bank) is IdealActuators and np.isfinite(np.asarray(bank.v_max, dtype=float)).any():
        return "ideal actuators with a torque limit (v_max) have no compiled form"
    if bool(controller.compensates_motor_inertia) != (type(controller).__name__ == "ComputedTorque"):
        return (f"the law {type(controller).__name__} with compensates_motor_inertia = "
                f"{controller.compensates_motor_inertia!r} has no compiled form")
    if integrator != "rk4" or not hold or not sampled:
        return "the compiled loop integrates sampled references by RK4 with the law's output held"
    return None


def resolve(engine: str, controller, bank, integrator: str, hold: bool, sampled: bool,
            robot=None) -> tuple[str, Array | None]:
    """The loop to run, ``"closed-form"``, ``"compiled"`` or ``"python"``, with the closed
    form's parameters for the first (else None): ``engine`` checked against what applies.

    Raises:
        InvalidParameter: an unknown engine, or a compiled one where it cannot run, saying why.
    """
    if engine not in ENGINES:
        raise InvalidParameter(f"engine = {engine!r}, expected one of {ENGINES}")
    if engine == "python":
        return "python", None
    reason = why_not(controller, bank, integrator, hold, sampled)
    if reason is not None:
        if engine != "auto":
            raise InvalidParameter(f"engine = {engine!r}: {reason}")
        return "python", None
    if engine == "compiled":
        return "compiled", None
    params = closed_form_parameters(robot)
    if params is None and engine == "closed-form":
        raise InvalidParameter("engine = 'closed-form': the robot is not the thesis robot its parameters describe "
                               "(its model differs from the closed form of section 2.5)")
    return ("closed-form" if params is not None else "compiled"), params


def closed_form_parameters(robot) -> Array | None:
    """The parameter vector of the generated closed form when it describes ``robot``'s model,
    else None. Checked, once per model, against Pinocchio's ABA at the robot's q0 and two
    other states to 1e-9 relative (the two agree to about 1e-14 where the model is the
    thesis's; a URDF edited by hand or a model changed in place fails the check).
    """
    import pinocchio as pin

    params = getattr(robot, "params", None)
    model = getattr(robot, "model", None)
    if params is None or model is None or model.nq != 7 or model.nv != 7 or extension() is None:
        return None
    p = np.array(list(params.symbols().values()), dtype=float)
    key = (id(model), tuple(p))
    if key in _CHECKED and _CHECKED[key][0] == model:
        return p if _CHECKED[key][1] else None
    rng = np.random.default_rng(0)
    arm = np.full(7, 0.03)
    plant = model.copy()
    plant.armature = arm
    pdata = plant.createData()
    ok = True
    for q in (np.asarray(robot.q0, dtype=float), *(rng.uniform(-1.0, 1.0, size=(2, 7)))):
        qd, u = rng.normal(size=7), rng.normal(size=7)
        ref = pin.aba(plant, pdata, q, qd, u)
        out = extension().thesis_forward_dynamics(q, qd, u, p, arm)
        ok = ok and bool(np.abs(out - ref).max() <= 1e-9 * max(1.0, np.abs(ref).max()))
    if len(_CHECKED) > 64:
        _CHECKED.clear()
    _CHECKED[key] = (model.copy(), ok)
    return p if ok else None


_CHECKED: dict[tuple, tuple[object, bool]] = {}


_CACHE: dict[int, tuple[object, object]] = {}


def dynamics(model):
    """The extension's copy of a Pinocchio model, rebuilt from its text archive (which
    round-trips every double). Cached per model object; a model changed in place since
    (Pinocchio's own ``==`` on a kept copy tells) is rebuilt.
    """
    found = _CACHE.get(id(model))
    if found is not None and found[0] == model:
        return found[1]
    if len(_CACHE) > 64:
        _CACHE.clear()
    dyn = extension().Dynamics(model.saveToString())
    _CACHE[id(model)] = (model.copy(), dyn)
    return dyn


def run_loop(links, controller, bank, drag: Array, t: Array, q_ref: Array, qd_ref: Array, qdd_ref: Array,
             q0: Array, qd0: Array, params: Array | None = None) -> tuple[Array, Array, Array, Array]:
    """The closed loop of :func:`biped_pin.sim.welded.simulate` compiled: (q, qd, qdd, V), each (N, nv).

    ``links`` is the robot's model without motors; the extension adds the motors' armature
    as :meth:`~biped_pin.sim.motor.MotorBank.with_armature` does. ``drag``: the viscous
    coefficient of (4.14) the Python loop uses (back-EMF, motor and joint friction) [N m s/rad];
    the motor inverse's coefficients come from :meth:`~biped_pin.sim.motor.MotorBank.inverse_coefficients`.
    ``params`` (from :func:`closed_form_parameters`): the plant's dynamics in closed form
    instead of ABA.
    """
    from biped_pin.sim.motor import IdealActuators

    ext = extension()
    kind = LAWS[type(controller).__name__]
    nv = links.nv
    zeros = np.zeros(nv)
    law_model = getattr(controller, "model", links)
    kp, kv = controller.kp, controller.kv
    ki = getattr(controller, "ki", zeros)
    law_damping = getattr(controller, "damping", zeros)
    ideal = isinstance(bank, IdealActuators)
    gV, _ = bank.linear_coefficients()
    rf, inv, kbr = bank.inverse_coefficients()
    limited = bool(np.isfinite(bank.v_max).any())
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    one = np.ones(nv)
    # Computed torque on the plant's own links reads its H(q) y + h(q, qd) off the closed form,
    # whose evaluation at the tick's state the first RK4 stage makes anyway.
    # (The closed form's H is the links' alone: a model given its own armature keeps RNEA.)
    law_closed_form = params is not None and kind == LAWS["ComputedTorque"] and law_model == links \
        and not np.any(np.asarray(links.armature))
    return ext.simulate_welded(
        dynamics(links), f(bank.armature), params is not None, f(params if params is not None else np.zeros(0)),
        dynamics(law_model), kind, law_closed_form, f(kp * one), f(kv * one), f(ki * one),
        f(law_damping * one), ideal, f(rf), f(bank.armature), f(inv), f(kbr), f(bank.v_max), limited, f(gV), f(drag),
        f(t), f(q_ref), f(qd_ref), f(qdd_ref), f(q0), f(qd0))


def ground_reactions(links, q: Array, qd: Array, qdd: Array) -> tuple[Array, Array, Array, NDArray[np.bool_]]:
    """:func:`biped_pin.sim.reaction.ground_reaction` for every sample, compiled: (force, moment, zmp, lifted)."""
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    return extension().ground_reactions(dynamics(links), f(q), f(qd), f(qdd))


def frame_kinematics(model, Q: Array, frames: list[int]) -> tuple[Array, Array]:
    """The CoM (N, 3) [m] and the frames' world placements (N, F x 16, row-major 4 x 4)
    over many configurations, by Pinocchio's centerOfMass and updateFramePlacement in
    one compiled loop; NaN rows where a configuration is not finite.
    """
    return extension().frame_kinematics(dynamics(model), np.ascontiguousarray(Q, dtype=float), [int(f) for f in frames])


def welded_kinematics(model, Q: Array, base_placement: Array, mirrored: NDArray[np.bool_],
                      layout) -> tuple[Array, Array, Array]:
    """The thesis robot's log kinematics in the world, compiled: CoM (N, 3), landmarks in
    their physical order (N, 10, 3) [m] and soles (N, 2, 4, 4), from the model's frames of
    ``layout`` (:func:`biped_pin.kinematics.change_of_base.landmark_layout`), each sample's
    base placement and mirroring (biped_pin/gait/record.py's numpy reference, the same
    operations in the same order); NaN where a configuration is not finite.
    """
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    n = np.shape(Q)[0]
    return extension().welded_kinematics(
        dynamics(model), f(Q), f(np.reshape(base_placement, (n, 16))), np.ascontiguousarray(mirrored, dtype=bool),
        [int(i) for i in layout.frames], int(layout.centre_index), f(layout.centre), float(layout.base_mass),
        f(layout.base_lever), float(layout.moving_mass), [int(i) for i in layout.left_order])
