"""The compiled MuJoCo contact plant (native/src/contact3d.cpp, wbc_law.hpp) against the
Python loop it reproduces (FloatingContactPlant(engine="python"), the law
biped_pin.control.balance.BalancedWholeBody).

Both loops perform the same operations on the same MuJoCo model; they differ by the
rounding of Eigen against numpy's BLAS in the law (measured: 5e-12 m or rad in the
states over 8 steps of either robot), so the states are compared to 1e-9 and the
torques, forces and ZMP to 1e-7 of each signal's largest magnitude.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("example_robot_data")
pytest.importorskip("qpsolvers")

from biped_pin import InvalidParameter, load_robot, walk  # noqa: E402
from biped_pin.gait.engine import plan  # noqa: E402
from biped_pin.sim import native_contact  # noqa: E402
from biped_pin.sim.contact_floating import FloatingContactPlant  # noqa: E402
from tests.helpers import require_extension  # noqa: E402

STATE_TOL = 1e-9  # [m, rad]
SIGNAL_TOL = 1e-7  # relative


@pytest.fixture(scope="module", autouse=True)
def extension():
    require_extension(native_contact.extension())


def both(robot, n, **kw):
    return {e: walk(robot, n, plant=FloatingContactPlant(engine=e, **kw)) for e in ("python", "compiled")}


def assert_same(ref, out):
    assert out.time.size == ref.time.size
    assert np.abs(out.q - ref.q).max() <= STATE_TOL
    assert np.abs(out.qd - ref.qd).max() <= 1e3 * STATE_TOL  # [m/s, rad/s]: a light joint's rate
    for k in ("tau", "zmp", "ground_force", "sole_force", "sole_cop", "period_sole_force", "period_sole_cop"):
        x, y = getattr(ref, k), getattr(out, k)
        assert np.array_equal(np.isnan(x), np.isnan(y)), k
        assert np.nanmax(np.abs(x - y)) <= SIGNAL_TOL * max(1.0, np.nanmax(np.abs(x))), k
    assert out.verdict_line() == ref.verdict_line()


@pytest.mark.parametrize("name, n", [("talos_legs", 2), ("g1", 2)])
def test_a_walk_is_the_python_loops_walk(name, n):
    """States, torques, wrenches, ZMP and verdict of the default wbc walk, both loops."""
    runs = both(load_robot(name), n)
    assert runs["python"].verdict == "walks"
    assert_same(runs["python"], runs["compiled"])


def test_a_pushed_walk_adjusts_its_step_the_same_way_in_both_loops():
    """A 0.2 m/s lateral push in Talos's first single support (the step adjuster moves the
    landing, then the plan at touchdown): the same walk in both loops."""
    b = load_robot("talos_legs")
    push = (2.35 - 1.6, 2.35 - 1.5, (0.0, 0.2 * b.mass / 0.1, 0.0))  # [s], [N]: 0.25 s into the single support
    runs = both(b, 2, push=push)
    assert_same(runs["python"], runs["compiled"])
    ref = walk(b, 2, plant=FloatingContactPlant(engine="python"))
    assert np.abs(ref.q - runs["python"].q).max() > 1e-3  # the push moved the walk


def test_a_push_towards_the_stance_side_recovers_the_same_way_in_both_loops(monkeypatch):
    """The same push towards the stance sole's outside (-y on the right sole): the
    recovery's rectangles and CoM weight (balance.RECOVERY_ERROR) act alike in both loops,
    and they act: without them the Python loop's walk is another."""
    from biped_pin.control import balance

    b = load_robot("talos_legs")
    push = (2.35 - 1.6, 2.35 - 1.5, (0.0, -0.2 * b.mass / 0.1, 0.0))
    runs = both(b, 2, push=push)
    assert runs["python"].verdict == "walks"
    assert_same(runs["python"], runs["compiled"])
    monkeypatch.setattr(balance, "RECOVERY_ERROR", float("inf"))
    plain = walk(b, 2, plant=FloatingContactPlant(engine="python", push=push))
    assert plain.time.size != runs["python"].time.size or np.abs(plain.q - runs["python"].q).max() > 1e-3


def test_a_walk_the_push_ends_ends_at_the_same_time_and_verdict_in_both_loops():
    """A push no law survives (600 N for 0.1 s): both loops judge the same failure at the
    same time, and log the same samples up to it."""
    b = load_robot("talos_legs")
    runs = both(b, 2, push=(0.75, 0.85, (0.0, 600.0, 0.0)))
    assert runs["python"].verdict != "walks"
    assert_same(runs["python"], runs["compiled"])


def test_the_progress_is_reported_per_phase_in_both_loops():
    b = load_robot("g1")
    phases, _ = plan(b, 1)
    seen = {}
    for e in ("python", "compiled"):
        calls = []
        FloatingContactPlant(engine=e).run(b, phases, "wbc", None, 1e-3, lambda i, n, calls=calls: calls.append((i, n)))
        seen[e] = calls
    assert seen["compiled"] == seen["python"] == [(i + 1, len(phases)) for i in range(len(phases))]


def test_a_model_changed_in_place_is_the_model_both_loops_walk():
    """The extension reads the model the plant is given at every run (no cache): a heavier
    torso walks the same in both, and not as the unchanged robot does."""
    b = load_robot("g1")
    before = walk(b, 1, plant=FloatingContactPlant(engine="compiled"))
    inertia = b.model.inertias[1].copy()
    heavier = inertia.copy()
    heavier.mass *= 1.05
    b.model.inertias[1] = heavier
    try:
        runs = both(b, 1)
    finally:
        b.model.inertias[1] = inertia
    assert_same(runs["python"], runs["compiled"])
    assert np.abs(before.tau - runs["compiled"].tau).max() > 0.1  # [N m]


def test_engines_are_checked_by_name(monkeypatch):
    with pytest.raises(InvalidParameter, match="engine = 'fast'"):
        FloatingContactPlant(engine="fast")
    with pytest.raises(InvalidParameter, match="runs in Python"):
        native_contact.resolve("compiled", "ct")
    assert native_contact.resolve("auto", "ct") == "python"
    assert native_contact.resolve("auto", "wbc") == "compiled"
    monkeypatch.setattr(native_contact, "extension", lambda: None)
    with pytest.raises(InvalidParameter, match="not installed"):
        native_contact.resolve("compiled", "wbc")
    assert native_contact.resolve("auto", "wbc") == "python"


@pytest.mark.parametrize("kw", [{"settle": float("nan")}, {"settle": 1e9}, {"settle": -0.1}, {"kp": float("nan")},
                                {"kv": -1.0}, {"settle": True}])
def test_the_plant_refuses_a_bad_stand_or_gain_before_any_work(kw):
    name = next(iter(kw))
    with pytest.raises(InvalidParameter, match=f"{name} = "):
        FloatingContactPlant(**kw)


@pytest.mark.parametrize("engine", ["python", "compiled"])
def test_the_sweep_runs_the_contact_plant_s_loop_its_engine_names(engine, monkeypatch):
    """``engine`` in a sweep reaches the MuJoCo contact plant: "python" never calls the
    extension, "compiled" runs its loop (the rows walk either way)."""
    pytest.importorskip("pandas")
    from biped_pin import sweep

    calls = []
    run = native_contact.run
    monkeypatch.setattr(native_contact, "run", lambda *a, **k: calls.append(1) or run(*a, **k))
    table = sweep([{"engine": engine}], executor="serial", progress=False,
                  fixed={"robot": "g1", "plant": "contact-3d", "n_steps": 1, "controller": "wbc"})
    assert list(table["verdict"]) == ["walks"]
    assert len(calls) == (engine == "compiled")


def test_an_engine_in_a_sweep_keeps_the_plant_and_law_the_walk_would_take():
    """A floating robot's sample with an engine and no plant walks where the same sample
    without it walks (the law's own plant, MuJoCo's floor for wbc), the same walk."""
    pytest.importorskip("pandas")
    from biped_pin import sweep

    rows = sweep([{}, {"engine": "auto"}, {"engine": "python"}], executor="serial", progress=False,
                 fixed={"robot": "g1", "n_steps": 1})
    assert list(rows["verdict"]) == ["walks"] * 3
    assert np.allclose(rows["distance_m"], rows["distance_m"][0], rtol=1e-9)
