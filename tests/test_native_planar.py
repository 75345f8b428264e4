"""The thesis robot's compiled MuJoCo contact plant (native/src/contact_planar.cpp) against
the Python loop it reproduces (ContactPlant(engine="python")).

Both loops perform the same floating-point operations in the same order on the same MuJoCo
model (the laws as the welded loop computes them, which is bitwise the Python loop's), so
their runs are compared to 1e-12 of each signal's largest magnitude, over the plant's
whole run (every sample, before any verdict cuts the log).
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from biped_pin import InvalidParameter, WalkGait, load_robot, walk  # noqa: E402
from biped_pin.control.adaptive import SlotineLi  # noqa: E402
from biped_pin.control.gains import thesis_controllers  # noqa: E402
from biped_pin.gait.engine import plan  # noqa: E402
from biped_pin.gait.verdict import Criteria  # noqa: E402
from biped_pin.sim import native_planar  # noqa: E402
from biped_pin.sim.contact import ContactPlant  # noqa: E402
from biped_pin.sim.motor import IdealActuators, MotorBank  # noqa: E402
from tests.helpers import require_extension  # noqa: E402

TOL = 1e-12
SIGNALS = ("time", "q", "qd", "qdd", "q_ref", "tau", "voltage", "current", "ground_force", "sole_force", "sole_cop",
           "zmp", "base_placement")


@pytest.fixture(scope="module", autouse=True)
def extension():
    require_extension(native_planar.extension())


@pytest.fixture(scope="module")
def thesis():
    return load_robot()


def runs(robot, n_steps, law="ct", gait=None, motors=None, **plant):
    """The plant's run in both loops, and how many phases reported progress in each."""
    phases, _ = plan(robot, n_steps, gait)
    out = {}
    for engine in ("python", "compiled"):
        done: list[tuple[int, int]] = []
        out[engine] = ContactPlant(engine=engine, **plant).run(
            robot, phases, thesis_controllers(robot, motors)[law], motors, 1e-3,
            lambda i, n, done=done: done.append((i, n)))
        out[engine + " progress"] = done
    return out


def assert_same(ref, out):
    assert out.time.size == ref.time.size
    for name in SIGNALS:
        a, b = np.asarray(getattr(ref, name)), np.asarray(getattr(out, name))
        assert a.shape == b.shape and np.array_equal(np.isnan(a), np.isnan(b)), name
        if not np.isnan(a).all():  # (a stand's failure logs the start alone, its qdd NaN)
            assert np.nanmax(np.abs(a - b)) <= TOL * max(1.0, np.nanmax(np.abs(a))), name
    assert np.array_equal(ref.step_index, out.step_index) and np.array_equal(ref.mirrored, out.mirrored)
    assert np.array_equal(ref.lifted, out.lifted)
    assert out.failure == ref.failure


@pytest.mark.parametrize("law", ["ct", "pd", "pdg", "pid"])
def test_each_law_with_double_supports_is_the_python_loops_run(thesis, law):
    """Two steps with a 0.2 s double support after each change of base (the landing blend),
    both stances, the phases' law resets (PID's integral), Table 4.1's motors."""
    r = runs(thesis, 2, law, WalkGait(ds_duration=0.2))
    ref, out = r["python"], r["compiled"]
    assert ref.time.size == 6401 and ref.mirrored.any() and ref.failure is None
    assert_same(ref, out)
    assert r["compiled progress"] == r["python progress"] and r["compiled progress"][-1] == (5, 5)


def test_the_default_walk_in_3d_and_a_push_are_the_python_loops(thesis):
    """The thesis robot's contact-3d plant (a free base), and a push on its torso."""
    r = runs(thesis, 1, "ct", mode="3d")
    assert_same(r["python"], r["compiled"])
    r = runs(thesis, 1, "ct", push=(1.0, 1.1, (30.0, 0.0, 0.0)))
    assert_same(r["python"], r["compiled"])
    unpushed = runs(thesis, 1, "ct")["python"]
    assert np.abs(r["python"].q - unpushed.q).max() > 1e-3  # the push did act [rad]


def test_ideal_actuators_and_a_walk_that_fails_are_the_python_loops(thesis):
    r = runs(thesis, 1, "pd", motors=IdealActuators())
    assert_same(r["python"], r["compiled"])
    r = runs(thesis, 2, "pd")  # PD lifts at the instantaneous change of base (test_contact_plant)
    assert_same(r["python"], r["compiled"])
    ref = walk(thesis, 2, controller="pd", plant=ContactPlant(engine="python"), criteria=Criteria(plane="sagittal"))
    out = walk(thesis, 2, controller="pd", plant=ContactPlant(engine="compiled"), criteria=Criteria(plane="sagittal"))
    assert out.verdict == ref.verdict == "lifts" and out.verdict_line() == ref.verdict_line()


def test_a_mujoco_warning_ends_both_runs_at_the_same_tick(thesis):
    """A push far past what the robot takes, on ideal actuators: MuJoCo's warning (or a
    non-finite acceleration) ends the run, its time and text the Python loop's."""
    r = runs(thesis, 1, "ct", motors=IdealActuators(), push=(0.5, 0.6, (0.0, 0.0, -1e4)))
    assert r["python"].failure is not None and "mjWARN_BADQACC" in r["python"].failure[1], r["python"].failure
    assert_same(r["python"], r["compiled"])


def test_a_failure_while_standing_is_the_python_loops(thesis):
    """A floor 200 times stiffer than the default, stepped once per period, under computed
    torque on ideal actuators: the right sole bounces off while standing."""
    r = runs(thesis, 1, "ct", motors=IdealActuators(), substeps=1, solref=(1e-4, 1.0))
    assert r["python"].failure is not None and r["python"].failure[0] < 0, r["python"].failure
    assert "while standing" in r["python"].failure[1] and r["python"].time.size == 1
    assert_same(r["python"], r["compiled"])


def test_the_engine_is_checked_and_a_law_without_a_compiled_form_runs_in_python(thesis):
    with pytest.raises(InvalidParameter, match="engine"):
        ContactPlant(engine="fast")
    phases, _ = plan(thesis, 1)
    law = SlotineLi(thesis.model)
    with pytest.raises(InvalidParameter, match="SlotineLi"):
        native_planar.resolve("compiled", law, MotorBank())
    assert native_planar.resolve("auto", law, MotorBank()) == "python"
    assert native_planar.resolve("auto", thesis_controllers(thesis)["ct"], MotorBank()) == "compiled"


@pytest.mark.parametrize("engine", ["python", "compiled"])
def test_the_sweep_runs_the_thesis_contact_plant_s_loop_its_engine_names(engine, monkeypatch):
    """``engine`` in a sweep reaches the thesis robot's contact plant (a probe found the
    compiled loop run whatever the sample said)."""
    pytest.importorskip("pandas")
    from biped_pin import sweep

    calls = []
    run = native_planar.run
    monkeypatch.setattr(native_planar, "run", lambda *a, **k: calls.append(1) or run(*a, **k))
    table = sweep([{"engine": engine}], executor="serial", progress=False,
                  fixed={"plant": "contact-planar", "n_steps": 1, "controller": "pdg", "judge": "sagittal"})
    assert list(table["verdict"]) == ["walks"]
    assert len(calls) == (engine == "compiled")


@pytest.mark.parametrize("settle", [float("nan"), float("inf"), -0.2, 1e9, True, "0.5"])
def test_a_stand_that_is_not_a_duration_is_refused(settle):
    with pytest.raises(InvalidParameter, match="settle"):
        ContactPlant(settle=settle)


def test_a_push_with_a_plant_object_says_where_it_goes(thesis):
    with pytest.raises(InvalidParameter, match=r"ContactPlant\(push=\.\.\.\)"):
        walk(thesis, 1, plant=ContactPlant(), push=(0.5, 0.6, (10.0, 0.0, 0.0)))
