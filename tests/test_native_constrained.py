"""The compiled constrained plant (native/src/constrained.cpp) against the Python loop it
reproduces (biped_pin.sim.constrained.simulate_biped with engine="python").

Both solve the double-support split with the same DAQP release; the QP they solve has a
diagonal Hessian, so rounding differences (numpy's BLAS against Eigen) move its answer by
rounding only, and the two walks must agree to 1e-12. CI builds the extension
(scripts/test), so there a missing extension fails instead of skipping.
"""

import numpy as np
import pytest

from biped_pin.errors import InvalidParameter
from biped_pin.gait.engine import walk
from biped_pin.robot.registry import load_robot
from biped_pin.sim import native_constrained
from biped_pin.sim.held import ConstrainedPlant

pytest.importorskip("example_robot_data")
pytest.importorskip("qpsolvers")

from tests.helpers import require_extension  # noqa: E402

TOL = 1e-12


@pytest.fixture(scope="module", autouse=True)
def extension():
    require_extension(native_constrained.extension())


def _relative(a, b, names):
    """Largest difference of each signal, relative to the signal's own largest magnitude
    (NaN where both are NaN: a sole off the floor has no centre of pressure)."""
    out = {}
    for k in names:
        x, y = getattr(a, k), getattr(b, k)
        assert np.array_equal(np.isnan(x), np.isnan(y)), k
        out[k] = float(np.nanmax(np.abs(x - y)) / max(1.0, np.nanmax(np.abs(x))))
    return out


@pytest.fixture(scope="module")
def talos():
    return load_robot("talos_legs")


_WALKS: dict = {}


@pytest.fixture(scope="module", params=[("talos_legs", 2), ("g1", 1)], ids=["talos", "g1"])
def walks(request):
    """A walk of each floating robot in both loops (cached: several tests read them)."""
    return _walks(*request.param)


def _walks(name, n):
    if name not in _WALKS:
        robot = load_robot(name)
        _WALKS[name] = robot, {e: walk(robot, n, plant=ConstrainedPlant(engine=e)) for e in ("python", "compiled")}
    return _WALKS[name]


STATES_AND_WRENCHES = ("tau", "zmp", "ground_force", "sole_force", "sole_cop")


def test_a_walk_is_the_python_loops_walk(walks):
    """The configurations to 1e-12 [rad, m], the torques, forces, ZMP and centres of
    pressure to 1e-12 relative, the same verdict. The rates are the plant's response
    to the torques (next test)."""
    _, runs = walks
    ref, out = runs["python"], runs["compiled"]
    assert out.time.size == ref.time.size
    assert np.abs(out.q - ref.q).max() <= TOL
    d = _relative(ref, out, STATES_AND_WRENCHES)
    assert max(d.values()) <= TOL, d
    assert out.verdict_line() == ref.verdict_line()


def test_the_accelerations_differ_by_what_the_torques_differ_by(walks):
    """The states of the two loops differ by rounding; the law's gains (400 / s^2,
    40 / s) turn that into torques that differ by ~1e-12 N m, and light links (a
    Talos ankle, G1's wrists) accelerate on that by up to ~1e-9 rad/s^2. So where qdd
    differs most, Pinocchio's constraintDynamics, fed the two loops' torques at one
    state, must account for the difference."""
    import pinocchio as pin

    robot, runs = walks
    ref, out = runs["python"], runs["compiled"]
    m = robot.robot.model
    d = m.createData()
    S_T = np.vstack([np.zeros((6, m.nv - 6)), np.eye(m.nv - 6)])
    prox = pin.ProximalSettings(1e-12, 1e-10, 10)
    worst = np.argsort(np.abs(out.qdd - ref.qdd).max(axis=1))[-5:]
    for k in worst:
        pin.framesForwardKinematics(m, d, ref.q[k])
        models, datas = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
        for side, force in zip(("right", "left"), ref.sole_force[k]):
            if force[2] > 0:  # the soles the plant held at that sample
                fid = m.getFrameId(robot.sole_frame(side))
                f = m.frames[fid]
                models.append(pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, m, f.parentJoint, f.placement, 0,
                                                       d.oMf[fid], pin.ReferenceFrame.LOCAL))
        for cm in models:
            datas.append(cm.createData())
        pin.initConstraintDynamics(m, d, models, datas)
        a_ref = pin.constraintDynamics(m, d, ref.q[k], ref.qd[k], S_T @ ref.tau[k], models, datas, prox).copy()
        a_out = pin.constraintDynamics(m, d, ref.q[k], ref.qd[k], S_T @ out.tau[k], models, datas, prox).copy()
        explained = np.abs(a_out - a_ref).max()
        observed = np.abs(out.qdd[k] - ref.qdd[k]).max()
        assert observed <= 2.0 * explained + TOL, (k, observed, explained)


def test_the_talos_walk_loads_both_soles_in_double_support():
    """In double support both soles carry load and none pulls; Talos walks."""
    out = _walks("talos_legs", 2)[1]["compiled"]
    ds = np.all(np.isfinite(out.sole_cop[:, :, 0]), axis=1)
    assert ds.sum() > 100
    assert np.all(out.sole_force[ds, :, 2] > 0)
    assert out.verdict == "walks"


def test_the_minimum_norm_split_matches(talos):
    ref = walk(talos, 1, plant=ConstrainedPlant(engine="python", wrench="lstsq"))
    out = walk(talos, 1, plant=ConstrainedPlant(engine="compiled", wrench="lstsq"))
    assert np.abs(out.q - ref.q).max() <= TOL
    d = _relative(ref, out, STATES_AND_WRENCHES)
    assert max(d.values()) <= TOL, d


def _runs(robot, friction):
    from biped_pin.gait.engine import plan
    from biped_pin.sim.constrained import simulate_biped

    phases, _ = plan(robot, 1, planner="thesis")
    plan_time = np.concatenate([ph.start + ph.reference.time for ph in phases])
    Q, V, A = (np.concatenate([getattr(ph.reference, k) for ph in phases]) for k in ("q", "qd", "qdd"))
    sides = [("right", "left") if ph.phase == "ds" else (ph.phase[3:],) for ph in phases for _ in ph.reference.time]
    return {e: simulate_biped(robot, plan_time, Q, V, A, sides, friction=friction, engine=e)
            for e in ("python", "compiled")}


def test_where_no_split_meets_the_constraints_both_take_the_closest(talos):
    """On a floor of friction 0.035 some double-support demands have no split inside the
    friction pyramids: both loops count them and take the closest split. That QP's
    Hessian has the condition of 1/eps, so its internal forces (which move nothing)
    are determined to ~1e-8 only; the motion, and so every state, to rounding."""
    runs = _runs(talos, 0.035)
    ref, out = runs["python"], runs["compiled"]
    assert ref.split_fallbacks > 0
    assert out.split_fallbacks == ref.split_fallbacks
    for k in ("q", "v", "zmp", "force"):
        x, y = getattr(ref, k), getattr(out, k)
        assert np.abs(x - y).max() <= TOL * max(1.0, np.abs(x).max()), k


def test_engines_are_checked_by_name(talos, monkeypatch):
    with pytest.raises(InvalidParameter, match="closed-form"):
        ConstrainedPlant(engine="closed-form")
    monkeypatch.setattr(native_constrained, "extension", lambda: None)
    with pytest.raises(InvalidParameter, match="not installed"):
        native_constrained.resolve("compiled")
    assert native_constrained.resolve("auto") == "python"


def test_a_diverging_walk_ends_the_same_way_in_both_loops():
    """Gains far beyond what 1 kHz can integrate (Kp = 4e6 / s^2), with no torque limit
    (the effort limits raised to 1e9 N m): the state blows up within 10 ms (its first
    sign, the ZMP leaving the sole, is the verdict); both loops stop at the same sample
    and give the same verdict."""
    talos = load_robot("talos_legs")
    talos.robot.model.effortLimit[:] = 1e9
    runs = {e: walk(talos, 1, plant=ConstrainedPlant(kp=4e6, kv=4e3, engine=e)) for e in ("python", "compiled")}
    ref, out = runs["python"], runs["compiled"]
    assert not ref.walks and ref.verdict_time < 0.01
    assert out.time.size == ref.time.size
    assert out.verdict_line() == ref.verdict_line()
