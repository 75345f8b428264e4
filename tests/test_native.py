"""The compiled welded-plant loop (native/) against the Python loop it reproduces.

The reference is biped_pin.sim.welded.simulate's own loop (engine="python"); the
compiled one must give the same walk to 1e-12. CI builds the extension
(scripts/test), so there a missing extension fails instead of skipping.
"""

import numpy as np
import pinocchio as pin
import pytest

from biped_pin.control import PD, PID, ComputedTorque, PDGravity
from biped_pin.control.adaptive import SlotineLi
from biped_pin.control.gains import effective_inertia
from biped_pin.errors import InvalidParameter
from biped_pin.gait.engine import walk
from biped_pin.sim import native
from biped_pin.sim.held import WeldedPlant
from biped_pin.sim.motor import IdealActuators, Motor, MotorBank
from biped_pin.sim.welded import simulate_step, thesis_step
from tests.helpers import require_extension

TOL = 1e-12


@pytest.fixture(scope="module", autouse=True)
def extension():
    require_extension(native.extension())


@pytest.fixture(scope="module")
def step(robot):
    return thesis_step(robot)[1]


def _diff(a, b, names):
    return {k: float(np.max(np.abs(getattr(a, k) - getattr(b, k)))) for k in names}


def _relative(a, b, names):
    """Largest difference of each signal, relative to the signal's own largest magnitude
    (NaN where both are NaN, as a sole's CoP where it does not press; anywhere else, inf)."""
    out = {}
    for k in names:
        x, y = np.asarray(getattr(a, k)), np.asarray(getattr(b, k))
        out[k] = float(np.nanmax(np.abs(x - y)) / max(1.0, np.nanmax(np.abs(x)))) \
            if np.array_equal(np.isnan(x), np.isnan(y)) else float("inf")
    return out


RUN_SIGNALS = ("q", "qd", "qdd", "tau", "voltage", "current", "zmp", "ground_force", "sole_force", "sole_cop",
               "base_placement")


@pytest.mark.parametrize("engine", ["compiled", "closed-form"])
@pytest.mark.parametrize("controller", ["ct", "pd", "pdg", "pid"])
def test_the_thesis_walk_is_the_python_loops_walk(robot, controller, engine):
    """The plant's whole 4-step run, every sample (the walk's log ends at its verdict: with
    the default judge at t = 0, where the thesis's lateral ZMP is off the sole), then the
    walks' verdicts under both judges."""
    from biped_pin.control.gains import thesis_controllers
    from biped_pin.gait.engine import plan
    from biped_pin.gait.verdict import Criteria

    phases, _ = plan(robot, 4)
    runs = [WeldedPlant(e).run(robot, phases, thesis_controllers(robot, None)[controller], None, 1e-3)
            for e in ("python", engine)]
    assert runs[0].time.size == 10001 and np.isfinite(runs[0].q).all()
    d = _relative(*runs, RUN_SIGNALS)
    assert max(d.values()) <= TOL, d
    assert np.abs(runs[1].q - runs[0].q).max() <= TOL  # joint angles: absolutely [rad]
    for crit in (None, Criteria(plane="sagittal")):
        ref = walk(robot, 4, controller=controller, plant=WeldedPlant("python"), criteria=crit)
        out = walk(robot, 4, controller=controller, plant=WeldedPlant(engine), criteria=crit)
        assert out.verdict_line() == ref.verdict_line()


def test_the_closed_form_is_pinocchios_forward_dynamics(robot):
    import pinocchio as pin

    ext = native.extension()
    p = native.closed_form_parameters(robot)
    assert p is not None
    rng = np.random.default_rng(7)
    arm = MotorBank().armature
    plant = robot.model.copy()
    plant.armature = arm
    data = plant.createData()
    for _ in range(50):
        q, qd, u = rng.uniform(-np.pi, np.pi, 7), 5 * rng.normal(size=7), 20 * rng.normal(size=7)
        ref = pin.aba(plant, data, q, qd, u)
        assert np.abs(ext.thesis_forward_dynamics(q, qd, u, p, arm) - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max())


def test_the_closed_form_is_refused_for_a_model_it_does_not_describe(robot, step):
    import pinocchio as pin

    from biped_pin import load_robot

    heavy = load_robot()  # the same parameters, then the torso made heavier in the model only
    heavy.model.inertias[-1] = pin.Inertia(2 * heavy.model.inertias[-1].mass, heavy.model.inertias[-1].lever,
                                           heavy.model.inertias[-1].inertia)
    assert native.closed_form_parameters(heavy) is None
    with pytest.raises(InvalidParameter, match="closed form"):
        simulate_step(heavy, step, PD(np.full(7, 400.0), np.full(7, 40.0)), engine="closed-form")
    law = PD(np.full(7, 400.0), np.full(7, 40.0))
    auto = simulate_step(heavy, step, law, engine="auto")  # falls back to ABA, which sees the heavy torso
    ref = simulate_step(heavy, step, law, engine="python")
    assert np.abs(auto.q - ref.q).max() <= TOL


def _laws(robot, bank):
    # Laws that believe in a wrong model: the torso 30 % heavier than the plant's; gains
    # from the joints' effective inertia m (the thesis's tuning, section 2.6).
    wrong = robot.model.copy()
    wrong.inertias[-1].mass = 1.3 * wrong.inertias[-1].mass
    m, w = effective_inertia(robot, bank), np.linspace(20.0, 30.0, 7)
    return [ComputedTorque(wrong, 900.0, 60.0, damping=0.01), PD(w**2 * m, 2 * w * m),
            PDGravity(w**2 * m, 2 * w * m, wrong), PID(w**2 * m, 2 * w * m, 5 * w**2 * m)]


@pytest.mark.parametrize("motors", ["thesis", "ideal", "4 V supply"])
def test_every_law_motor_model_and_damping_match(robot, step, motors):
    bank = {"thesis": MotorBank(), "ideal": IdealActuators(), "4 V supply": MotorBank(Motor(max_voltage=4.0))}[motors]
    q0 = step.q[0] + 0.01  # off the reference, so every gain acts
    for law in _laws(robot, bank):
        ref = simulate_step(robot, step, law, bank, q0=q0, damping=0.02, engine="python")
        out = simulate_step(robot, step, law, bank, q0=q0, damping=0.02, engine="compiled")
        d = _diff(ref, out, ("q", "qd", "qdd", "tau", "voltage", "ground_force", "ground_moment", "zmp"))
        assert max(d.values()) <= TOL, (law.name, d)
        assert np.array_equal(ref.lifted, out.lifted)
        assert np.all(np.isfinite(ref.q)) and np.all(np.isfinite(ref.voltage))  # numbers compared, not NaNs
    if motors == "4 V supply":
        assert np.abs(out.voltage).max() == pytest.approx(4.0)  # the limit binds, in both loops


def test_computed_torque_on_another_model_keeps_its_own_dynamics_in_the_closed_form_loop(robot, step):
    """The closed-form loop reads computed torque's H(q) y + h(q, qd) off the plant's closed
    form only when the law's model is the plant's: a law on a heavier torso must give the
    Python loop's walk (its own RNEA), not the plant's."""
    wrong = robot.model.copy()
    wrong.inertias[-1].mass = 1.3 * wrong.inertias[-1].mass
    law = ComputedTorque(wrong, 900.0, 60.0, damping=0.01)
    q0 = step.q[0] + 0.01
    ref = simulate_step(robot, step, law, q0=q0, engine="python")
    out = simulate_step(robot, step, law, q0=q0, engine="closed-form")
    d = _relative(ref, out, ("q", "qd", "qdd", "tau", "voltage", "ground_force", "zmp"))
    assert max(d.values()) <= TOL, d
    right = simulate_step(robot, step, ComputedTorque(robot.model, 900.0, 60.0, damping=0.01), q0=q0,
                          engine="closed-form")
    assert np.abs(right.tau - out.tau).max() > 0.1  # the heavier torso does change the torques [N m]


def test_a_model_given_its_own_armature_keeps_computed_torque_s_rnea_in_the_closed_form_loop(robot, step):
    """The closed form's H(q) is the links' alone; Pinocchio's RNEA adds a model's own
    armature. A probe set it in place and the closed-form loop's computed torque left it out
    (3.3e-4 rad off the Python loop over 2 steps)."""
    from biped_pin.control.gains import thesis_controllers

    m = robot.model
    before = m.armature.copy()
    try:
        m.armature = np.full(7, 0.02)
        law = thesis_controllers(robot)["ct"]
        ref = simulate_step(robot, step, law, engine="python")
        out = simulate_step(robot, step, law, engine="closed-form")
    finally:
        m.armature = before
    d = _relative(ref, out, ("q", "qd", "qdd", "tau", "voltage"))
    assert max(d.values()) <= TOL, d


def test_what_the_compiled_loops_do_not_model_runs_in_python(robot, step):
    """Ideal actuators with a torque limit (the compiled loops never clip them), and a
    computed torque told not to compensate the motors' inertia: "compiled" refuses each with
    the reason, "auto" runs the Python loop (the same walk as engine="python")."""
    limited = IdealActuators()
    limited.v_max = np.full(7, 5.0)
    plain = ComputedTorque(robot.model, 900.0, 60.0)
    plain.compensates_motor_inertia = False
    for law, bank, match in ((PD(np.full(7, 400.0), np.full(7, 40.0)), limited, "torque limit"),
                             (plain, MotorBank(), "compensates_motor_inertia")):
        with pytest.raises(InvalidParameter, match=match):
            simulate_step(robot, step, law, bank, engine="compiled")
        auto = simulate_step(robot, step, law, bank, engine="auto")
        ref = simulate_step(robot, step, law, bank, engine="python")
        assert np.array_equal(auto.q, ref.q)
    assert np.abs(simulate_step(robot, step, PD(np.full(7, 400.0), np.full(7, 40.0)), limited).tau).max() <= 5.0


def test_a_model_changed_in_place_is_not_served_from_the_cache(robot, step):
    law = PD(np.full(7, 400.0), np.full(7, 40.0))
    m = robot.model
    before = simulate_step(robot, step, law, engine="compiled")
    mass = m.inertias[-1].mass
    try:
        m.inertias[-1].mass = 2 * mass
        ref = simulate_step(robot, step, law, engine="python")
        out = simulate_step(robot, step, law, engine="compiled")
    finally:
        m.inertias[-1].mass = mass
    assert np.abs(out.q - ref.q).max() <= TOL
    assert np.abs(out.q - before.q).max() > 1e-3  # the heavier torso did change the run


def test_compiled_refuses_what_it_cannot_run_by_name(robot, step):
    with pytest.raises(InvalidParameter, match="SlotineLi"):
        simulate_step(robot, step, SlotineLi(robot.model), engine="compiled")
    with pytest.raises(InvalidParameter, match="RK4"):
        simulate_step(robot, step, PD(np.ones(7), np.ones(7)), integrator="scipy", engine="compiled")
    with pytest.raises(InvalidParameter, match="engine = 'fast'"):
        WeldedPlant("fast")


def test_auto_runs_python_for_a_law_without_a_compiled_form(robot, step):
    # Two fresh laws: an adaptive law's estimate carries over from one run to the next.
    a = simulate_step(robot, step, SlotineLi(robot.model), engine="auto")
    b = simulate_step(robot, step, SlotineLi(robot.model), engine="python")
    assert np.abs(a.q - b.q).max() <= TOL


@pytest.mark.parametrize("bound", [1.0, 0.4, 5.0])
def test_the_compiled_cog_plan_is_the_python_plan(bound):
    from biped_pin.planners import SpringFootPendulum, observer_gains, plan_cog_x, state_feedback_gains

    p = SpringFootPendulum()
    k, ell = state_feedback_gains(p), observer_gains(p)
    ref = plan_cog_x(p, k, ell, u_max=bound, compiled=False)
    out = plan_cog_x(p, k, ell, u_max=bound, compiled=True)
    assert np.abs(out.state - ref.state).max() <= TOL
    assert np.abs(out.estimate - ref.estimate).max() <= TOL
    assert np.abs(out.xdd_cg - ref.xdd_cg).max() <= 1e-10  # u = k (target - estimate): gains ~1e2 times the state
    assert np.abs(out.xdd_cg).max() <= bound  # the bound holds
    # Saturated samples agree except where |u| sits at the bound within rounding.
    differ = out.saturated != ref.saturated
    assert np.all(np.abs(np.abs(ref.xdd_cg[differ]) - bound) <= 1e-10)
    rk4 = plan_cog_x(p, k, ell, u_max=bound, method="rk4")
    assert np.abs(out.state - rk4.state).max() <= 1e-6  # the bound against the RK4 plan


def test_the_generated_header_is_what_the_thesis_module_generates():
    """native/src/thesis_dynamics.hpp is generated from biped_pin.thesis; a change there
    without regenerating it would leave the compiled closed form stale."""
    import importlib.util
    from pathlib import Path

    tool = Path(__file__).resolve().parents[1] / "native" / "tools" / "generate_thesis_dynamics.py"
    spec = importlib.util.spec_from_file_location("generate_thesis_dynamics", tool)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert f"sources with SHA-256 {module.source_digest()}" in module.HEADER.read_text(encoding="utf-8")


def test_the_floating_logs_kinematics_compiled_are_pinocchios_per_sample():
    pytest.importorskip("example_robot_data")
    from biped_pin import load_robot
    from biped_pin.gait.engine import plan
    from biped_pin.gait.record import floating_kinematics
    from biped_pin.sim.factory import get_plant

    talos = load_robot("talos_legs")
    phases, _ = plan(talos, 1, planner="thesis")
    run = get_plant("constrained", talos.base).run(talos, phases, "ct", None, 1e-3)
    run.q[7] = np.nan  # a diverged sample gives NaN rows in both
    ref = floating_kinematics(talos, run, compiled=False)
    out = floating_kinematics(talos, run, compiled=True)
    for a, b in zip(ref[:3], out[:3]):
        assert np.array_equal(np.isnan(a), np.isnan(b))
        assert np.nanmax(np.abs(a - b)) <= TOL
    assert out[3] == ref[3]


def test_the_welded_logs_landmarks_compiled_are_the_numpy_batchs(robot):
    """model_landmarks through the compiled frame kinematics (Pinocchio per sample, the
    stance foot's own mass added to Pinocchio's centre of mass) against the numpy batch."""
    from biped_pin.kinematics.change_of_base import model_landmarks

    Q = np.asarray(robot.q0) + np.random.default_rng(4).uniform(-1.0, 1.0, (2000, 7))
    ref = model_landmarks(robot, Q)
    out = model_landmarks(robot, Q, native.frame_kinematics)
    for name, a, b in zip(("points", "swing rotation", "com"), ref, out):
        assert a.shape == b.shape and np.abs(a - b).max() <= TOL, name


def test_the_welded_logs_world_kinematics_compiled_are_the_numpy_references(robot):
    """The thesis walk's world CoM, landmarks and soles in one compiled pass against
    record.py's numpy composition, on a walk's run (both stances, so the mirrored mapping
    and the left-stance order are used) with bases moved and turned and a diverged sample."""
    from biped_pin.gait.engine import plan
    from biped_pin.gait.record import welded_kinematics

    phases, _ = plan(robot, 2)
    run = WeldedPlant().run(robot, phases, ComputedTorque(robot.model, 1e4, 200.0), MotorBank(), 1e-3)
    assert run.mirrored.any() and not run.mirrored.all()
    rng = np.random.default_rng(5)
    for k in rng.choice(run.time.size, 50, replace=False):  # bases anywhere, turned about any axis
        run.base_placement[k] = pin.SE3.Random().homogeneous
    run.q[11] = np.nan
    ref = welded_kinematics(robot, run, compiled=False)
    out = welded_kinematics(robot, run, compiled=True)
    for name, a, b in zip(("com", "soles", "landmarks"), ref[:3], out[:3]):
        assert a.shape == b.shape, name
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        assert np.nanmax(np.abs(a - b)) <= TOL * max(1.0, np.nanmax(np.abs(a))), name
    assert np.isnan(out[2][11]).all() and np.isfinite(out[2][10]).all()
    assert out[3] == ref[3]


def test_the_compiled_joint_rates_are_the_numpy_formulas():
    """qd and qdd from the extension's closed forms of J and Jdot qd against the numpy
    reference, on postures far from the walking one and rates of a walk's size."""
    from biped_pin.kinematics.task_space import joint_rates

    rng = np.random.default_rng(8)
    Q = np.array([0.1, 0.5, -0.4, 0.05, -0.3, 0.6, -0.2]) + rng.uniform(-0.4, 0.4, (3000, 7))
    Xd, Xdd = rng.normal(size=(3000, 7)), 10.0 * rng.normal(size=(3000, 7))
    ref = joint_rates(Q, Xd, Xdd, compiled=False)
    out = joint_rates(Q, Xd, Xdd, compiled=True)
    for name, a, b in zip(("qd", "qdd"), ref, out):
        assert np.abs(a - b).max() <= TOL * np.abs(a).max(), name
