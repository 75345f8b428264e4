"""The gait interface users expect: step length, double-support time, a push, in the API, the
CLI and the sweep alike; the default gait at the package's top."""

import numpy as np
import pytest

from biped_pin import InvalidParameter, WalkGait, default_gait, expand, load_robot, plan, walk
from biped_pin.study.sample_values import gait_values, push_value
from tests.helpers import SAGITTAL, run_cli


def test_default_gait_is_exported_and_says_each_robot_s_own(robot):
    assert default_gait(robot) == WalkGait()  # Table 4.2
    assert default_gait(robot).advance == pytest.approx(0.15)  # the footprint spacing: half the stride
    talos = load_robot("talos_legs")
    floating = default_gait(talos, "ct")  # computed torque's slow walk in the plants that hold the soles
    assert floating.ds_duration > 0 and floating.advance == pytest.approx(0.1)
    paced = default_gait(talos)  # the whole-body QP's, a floating robot's default law on MuJoCo's floor
    assert paced.advance / (paced.duration + paced.ds_duration) >= 0.25


def test_step_length_is_half_the_stride_in_the_cli(tmp_path):
    """--step-length L walks exactly as --stride 2L (the same log), and the two cannot be given together."""
    a = run_cli("walk", "--steps", "1", "--step-length", "0.12", "--judge", "sagittal", "--out", str(tmp_path / "a"))
    b = run_cli("walk", "--steps", "1", "--stride", "0.24", "--judge", "sagittal", "--out", str(tmp_path / "b"))
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    la, lb = (np.load(tmp_path / k / "walk.npz") for k in "ab")
    np.testing.assert_array_equal(la["q"], lb["q"])
    c = run_cli("walk", "--step-length", "0.1", "--stride", "0.2", "--out", str(tmp_path / "c"))
    assert c.returncode == 2 and "not allowed with" in c.stderr and not (tmp_path / "c").exists()


def test_ds_duration_sets_a_floating_robot_s_double_supports_and_the_thesis_robot_s_at_its_changes_of_base(tmp_path):
    r = run_cli("walk", "--ds-duration", "0.0005", "--out", str(tmp_path / "t"))  # not a whole number of its 1 ms
    assert r.returncode == 2 and "--dt" in r.stderr and "double-support duration" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "t").exists()
    talos = load_robot("talos_legs")
    g = default_gait(talos, "ct")

    def timing(gait):
        phases, _ = plan(talos, 1, gait, planner="thesis")
        return [(p.phase, round(float(p.reference.time[-1] - p.reference.time[0]), 6)) for p in phases]

    full, short = timing(g), timing(WalkGait(stride=g.stride, ds_duration=1.0, cog_bound=g.cog_bound))
    # two single supports of 2 s, and the double supports before, between and after them
    assert [T for label, T in full if label == "ds"] == pytest.approx([2.0] * 3, abs=0.011)
    assert [T for label, T in short if label == "ds"] == pytest.approx([1.0] * 3, abs=0.011)
    assert [x for x in full if x[0] != "ds"] == [x for x in short if x[0] != "ds"]
    ends = timing(WalkGait(stride=g.stride, ds_duration=1.0, first_ds=0.5, last_ds=3.0, cog_bound=g.cog_bound))
    assert [T for label, T in ends if label == "ds"] == pytest.approx([0.5, 1.0, 3.0], abs=0.011)
    r = run_cli("walk", "--first-ds", "0.5", "--out", str(tmp_path / "f"))
    assert r.returncode == 2 and "argument --first-ds" in r.stderr and "standing on both feet" in r.stderr
    with pytest.raises(InvalidParameter, match="first_ds"):
        WalkGait(first_ds=0.0)


def test_a_push_acts_at_its_time_and_is_refused_where_no_plant_takes_it(robot, tmp_path):
    """60 N forward on the torso for 0.1 s from t = 1 s lifts a sole after the push starts; the
    same walk unpushed walks. A push needs a MuJoCo contact plant."""
    calm = walk(robot, 1, plant="contact-planar", criteria=SAGITTAL)
    pushed = walk(robot, 1, plant="contact-planar", criteria=SAGITTAL, push=(1.0, 1.1, (60.0, 0.0, 0.0)))
    assert calm.walks and not pushed.walks
    assert 1.0 <= pushed.verdict_time < 1.5
    np.testing.assert_array_equal(calm.q[calm.time < 1.0], pushed.q[pushed.time < 1.0])  # nothing before it
    with pytest.raises(InvalidParameter, match="contact plant"):
        walk(robot, 1, push=(1.0, 1.1, (60.0, 0.0, 0.0)))
    with pytest.raises(InvalidParameter, match="push force"):
        walk(robot, 1, plant="contact-planar", push=(1.0, 1.1, (float("nan"), 0.0, 0.0)))
    r = run_cli("walk", "--steps", "1", "--push", "1,0.1,60,0,0", "--plant", "contact-planar", "--judge", "sagittal",
                "--out", str(tmp_path / "p"))
    assert r.returncode == 1 and "pushed with (60, 0, 0) N from t = 1 s to 1.1 s (6 N s)" in r.stdout, r.stdout
    for bad, words in (("1,0,5,0,0", "argument --push"), ("1,0.1,5", "argument --push"), ("1,0.1,5,0,0", "--plant")):
        r = run_cli("walk", "--push", bad, "--out", str(tmp_path / "x"))
        assert r.returncode == 2 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "x").exists()


def test_the_sweep_takes_the_same_gait_and_push_parameters():
    samples = expand({"step_length": [0.1, 0.12], "push": [[1.0, 0.1, 12.0, 0.0, 0.0]]},
                     fixed={"plant": "contact-planar"})
    assert len(samples) == 2
    assert gait_values(samples[0]) == {"stride": 0.2}
    assert push_value(samples[0]) == (1.0, 1.1, (12.0, 0.0, 0.0))
    with pytest.raises(InvalidParameter, match="both stride and step_length"):
        expand({"step_length": [0.1], "stride": [0.2]})
    with pytest.raises(InvalidParameter, match="push"):
        expand({"push": [[1.0, 0.1, 12.0]]})


def test_the_readme_names_every_sweep_parameter():
    import re
    from pathlib import Path

    from biped_pin.study.space import PARAMETERS

    text = Path(__file__).resolve().parents[1].joinpath("README.md").read_text(encoding="utf-8")
    para = text[text.index("Parameters: gait"):].split("Each row reports")[0]
    assert set(re.findall(r"`(\w+)`", para)) == set(PARAMETERS)


def test_the_largest_push_is_found_by_bisection_at_the_edge_the_scan_found(robot):
    """docs/contact.md scanned every whole newton: computed torque on the 2-step walk in
    contact-planar survives 12 N forward for 0.1 s from t = 1 s and lifts at 13 N. The
    bisection (8 walks, 16 fails, 12 walks, 14 and 13 fail) lands on the same edge."""
    from biped_pin import largest_push

    lim = largest_push(robot, (1.0, 0.0, 0.0), criteria=SAGITTAL)
    assert (lim.survived, lim.failed) == (12.0, 13.0)
    assert lim.impulse == pytest.approx(1.2) and lim.failure.startswith("lifts (right sole")
    assert [f for f, _ in lim.tried] == [0.0, 8.0, 16.0, 12.0, 14.0, 13.0]
    with pytest.raises(InvalidParameter, match="direction"):
        largest_push(robot, (0.0, 0.0, 0.0))
    with pytest.raises(InvalidParameter, match="resolution"):
        largest_push(robot, resolution=0.0)


def test_timing_and_push_that_cannot_act_are_refused_before_any_walk(robot, tmp_path):
    """A push that starts after the walk's end would never act; a floating robot's double
    support must be a whole number of its 0.01 s plan steps; the sweep refuses the same at
    parse time, and a thesis sample with a first or last double support (it starts and ends
    standing) or a push without a contact plant."""
    with pytest.raises(InvalidParameter, match="would never act"):
        walk(robot, 1, plant="contact-planar", push=(50.0, 51.0, (500.0, 0.0, 0.0)))
    with pytest.raises(InvalidParameter, match="holds no control tick"):  # 0.2-0.6 ms: between two 1 ms ticks
        walk(robot, 1, plant="contact-planar", push=(0.0002, 0.0006, (1e4, 0.0, 0.0)))
    talos = load_robot("talos_legs")
    g = default_gait(talos)
    with pytest.raises(InvalidParameter, match="last_ds = 1.005 s is not a whole number"):
        walk(talos, 1, WalkGait(stride=g.stride, ds_duration=2.0, last_ds=1.005, cog_bound=g.cog_bound))
    for args, words in ((["--steps", "1", "--plant", "contact-planar", "--push", "50,1,500,0,0"], "argument --push"),
                        (["--steps", "1", "--plant", "contact-planar", "--push", "0.0002,0.0004,1e4,0,0"],
                         "argument --push"),
                        (["--steps", "1", "--plant", "contact-planar", "--push", "0.5,-0.1,10,0,0"],
                         "DURATION = -0.1 s: expected a push lasting > 0 s"),
                        (["--robot", "talos_legs", "--ds-duration", "0.015"], "argument --ds-duration"),
                        (["--robot", "talos_legs", "--first-ds", "0.0001"], "argument --first-ds")):
        r = run_cli("walk", *args, "--out", str(tmp_path / "x"))
        assert r.returncode == 2 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "x").exists()
    for space, words in (({"push": [[50.0, 1.0, 500.0, 0.0, 0.0]], "plant": ["contact-planar"]}, "never act"),
                         ({"first_ds": [0.5]}, "standing on both feet"),
                         ({"ds_duration": [0.0005]}, "whole number"),
                         ({"push": [[1.0, 0.1, 10.0, 0.0, 0.0]]}, "contact plant"),
                         ({"robot": ["talos_legs"], "ds_duration": [0.015]}, "whole number")):
        with pytest.raises(InvalidParameter, match=words):
            expand(space)
    from biped_pin import largest_push

    with pytest.raises(InvalidParameter, match="sets the walk's push itself"):
        largest_push(robot, push=(1.0, 1.1, (1.0, 0.0, 0.0)))
