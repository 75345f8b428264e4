"""Floating-base walks with the ZMP planners: margins in both axes, walks on MuJoCo's floor,
and the LIPM layer against PlaCo's."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("example_robot_data")

from biped_pin import InvalidParameter, load_robot, walk  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", ["talos_legs", "g1"])
@pytest.mark.parametrize("planner", ["preview", "mpc"])
def test_four_steps_with_a_positive_margin_in_both_axes(name, planner):
    """The constrained plant (the feet held, the floating robots' welded plant): 4 steps,
    the ZMP inside the real support polygon sagittally and laterally all along, where the
    thesis planner takes G1 4.4 mm past its heel."""
    log = walk(load_robot(name), 4, planner=planner)
    assert log.verdict == "walks", log.verdict_line()
    assert log.min_margin("sagittal")[0] > 0.005
    assert log.min_margin("lateral")[0] > 0.005


@pytest.mark.parametrize("name, planner", [("g1", "mpc"), ("talos_legs", "preview")])
def test_they_walk_on_mujocos_floor(name, planner):
    """Nothing holds the feet: 4 steps, verdict walks (G1's thesis-planned walk tips there)."""
    pytest.importorskip("mujoco")
    log = walk(load_robot(name), 4, planner=planner, plant="contact-3d")
    assert log.verdict == "walks", log.verdict_line()
    assert log.min_margin("zmp")[0] > 0.005


def test_the_thesis_robot_with_the_qp_planner_sagittally(robot):
    """The thesis robot's 4-step walk with the ZMP-constrained QP planning the torso point:
    it walks (judged sagittally, as the thesis does) with twice the thesis planner's
    heel-toe margin; laterally nothing changes (its one roll joint), and preview control,
    which cannot end a step at rest, is refused."""
    from biped_pin.gait.verdict import Criteria

    sag = Criteria(plane="sagittal")
    thesis, mpc = walk(robot, 4, criteria=sag), walk(robot, 4, planner="mpc", criteria=sag)
    assert thesis.verdict == mpc.verdict == "walks"
    assert mpc.min_margin("sagittal")[0] > 1.5 * thesis.min_margin("sagittal")[0] > 0.03
    assert walk(robot, 1, planner="mpc").verdict == "tips"  # in 3-D: over the inner edge, as with the thesis's
    with pytest.raises(InvalidParameter, match="preview"):
        walk(robot, 1, planner="preview")
    with pytest.raises(InvalidParameter, match="planner"):
        walk(load_robot("talos_legs"), 1, planner="kajita")


def _placo_compare():
    spec = importlib.util.spec_from_file_location("placo_compare", ROOT / "benchmarks" / "placo_compare.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["placo_compare"] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.skipif(not (ROOT / ".venv-placo" / "bin" / "python").exists(),
                    reason="PlaCo's environment is not set up (scripts/test creates .venv-placo)")
def test_our_lipm_qp_agrees_with_placos_on_the_same_supports():
    """The same supports, timing, CoM height and ZMP margin (10 mm) in both: PlaCo's LIPM
    chained over the supports with its walk pattern generator's constraints, and our QP.
    Both keep the ZMP 10 mm inside every support; their CoMs agree to 2 mm and their ZMPs
    to 10 mm: the same constraints, objectives that differ in their regularisation (ours a
    1e-6 jerk weight, PlaCo its own), which shows where the soft ZMP reference cannot be met
    (the final stop)."""
    from biped_pin.planners.lipm_mpc import ZMP_MARGIN, plan_lipm, resample

    pc = _placo_compare()
    _, sup, h = pc.talos_supports()
    t = np.arange(0, sup[-1].end, 0.01)
    ours = resample(plan_lipm(sup, h, dt=0.05), t)
    theirs = pc.run_placo(sup, h, 0.05, ZMP_MARGIN, t)
    assert np.abs(ours.com - theirs["com"]).max() < 2e-3
    assert np.abs(ours.zmp - theirs["zmp"]).max() < 1e-2
    assert pc.margins(theirs["zmp"], t, sup).min() > ZMP_MARGIN - 2e-3
    assert pc.margins(ours.zmp, t, sup).min() > ZMP_MARGIN - 1e-9


def _standing_feet(b):
    import pinocchio as pin

    from biped_pin.planners.footsteps import Footstep

    d = b.model.createData()
    pin.framesForwardKinematics(b.model, d, b.q0)
    P = {leg: d.oMf[b.model.getFrameId(b.sole_frame(leg))].translation for leg in ("right", "left")}
    return Footstep("right", *P["right"][:2]), Footstep("left", *P["left"][:2])


def _sole_pose(log, j):
    T = log.sole_placement[-1, j]
    return T[0, 3], T[1, 3], np.arctan2(T[1, 0], T[0, 0])


def test_side_steps_and_a_walk_to_a_target_pose():
    """Talos legs steps 8 cm to the left twice; G1 walks to (0.15 m, 0.05 m, 0.3 rad) with its
    hips' yaw. Both walk (feet held), with their ZMP inside, and end on their footsteps."""
    from biped_pin import WalkGait
    from biped_pin.planners.footsteps import side_steps, to_target

    talos = load_robot("talos_legs")
    fs = side_steps(*_standing_feet(talos), 2, 0.08)
    log = walk(talos, len(fs) - 1, planner="mpc", footsteps=fs, plant="constrained")
    assert log.verdict == "walks", log.verdict_line()
    assert log.min_margin("zmp")[0] > 0.005
    for j, leg in enumerate(("right", "left")):
        last = [f for f in fs if f.side == leg][-1]
        np.testing.assert_allclose(_sole_pose(log, j), (last.x, last.y, last.yaw), atol=1e-4)
    g1 = load_robot("g1")
    fs = to_target(*_standing_feet(g1), 0.15, 0.05, 0.3, max_length=0.1, max_yaw=0.2)
    quick = WalkGait(duration=1.0, stride=0.2, ds_duration=0.6, cog_bound=0.5)
    log = walk(g1, len(fs) - 1, quick, planner="mpc", footsteps=fs, plant="constrained")
    assert log.verdict == "walks", log.verdict_line()
    r, left = _sole_pose(log, 0), _sole_pose(log, 1)
    np.testing.assert_allclose([(r[0] + left[0]) / 2, (r[1] + left[1]) / 2, r[2], left[2]], [0.15, 0.05, 0.3, 0.3],
                               atol=1e-4)


def test_footsteps_are_checked():
    from biped_pin.planners.footsteps import side_steps

    talos = load_robot("talos_legs")
    fs = side_steps(*_standing_feet(talos), 1, 0.05)
    with pytest.raises(InvalidParameter, match="need planner"):
        walk(talos, len(fs) - 1, footsteps=fs, controller="ct")
    with pytest.raises(InvalidParameter, match="footsteps for"):
        walk(talos, len(fs), planner="mpc", footsteps=fs)
    with pytest.raises(InvalidParameter, match="alternate"):
        walk(talos, 1, planner="mpc", footsteps=[fs[0], fs[0]])
