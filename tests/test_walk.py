"""Section 4.2.2: the state machine of Fig. 4.13 and multi-step walks."""

import numpy as np
import pytest

from biped_pin import InvalidParameter, WalkGait, WalkLog, walk, walk_to
from biped_pin.gait.params import steps_for_distance
from biped_pin.gait.state_machine import StepStateMachine
from tests.helpers import SAGITTAL


@pytest.mark.parametrize("n, expected", [
    (1, [0, 1, 2, 3, 0]),
    (2, [0, 1, 2, 4, 5, 6, 0]),
    (3, [0, 1, 2, 4, 5, 7, 8, 3, 0]),
    (4, [0, 1, 2, 4, 5, 7, 8, 4, 5, 6, 0]),
])
def test_state_sequence_follows_fig_4_13(n, expected):
    assert StepStateMachine(n).sequence() == expected


def test_bad_step_count():
    with pytest.raises(InvalidParameter, match="n_steps"):
        StepStateMachine(0)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_walk_visits_states_with_the_right_leg_in_support(robot, n):
    log = walk(robot, n, criteria=SAGITTAL)
    seq = [int(s) for s in log.transitions[:, 2]]
    assert [0] + seq == StepStateMachine(n).sequence()
    legs = {1: "right", 4: "left", 7: "right", 3: "left", 6: "right"}
    for state, leg in legs.items():
        mask = log.state == state
        if mask.any():
            assert set(log.stance_leg[mask]) == {leg}, state


def test_four_steps_advance_four_footprints_and_end_in_the_initial_posture(robot, walk4):
    g = WalkGait()
    # Final stance: the right foot (state 6), advanced n s along x.
    np.testing.assert_allclose(walk4.landmark("right_sole")[-1], [4 * g.advance, 0, 0], atol=1e-5)
    np.testing.assert_allclose(walk4.q[-1], robot.q0, atol=5e-4)  # tracking tolerance of the CT law
    np.testing.assert_allclose(walk4.landmark("torso_point")[-1][0] - walk4.landmark("torso_point")[0][0],
                               4 * g.advance, atol=5e-4)


def test_cog_world_trajectory_is_continuous(walk4):
    dt = walk4.time[1] - walk4.time[0]
    assert np.allclose(np.diff(walk4.time), dt)
    cog = walk4.landmark("torso_point")
    vel = np.diff(cog, axis=0) / dt
    acc = np.diff(vel, axis=0) / dt
    # Position: no jump anywhere (steps of at most the CoG's speed times dt).
    assert np.abs(np.diff(cog, axis=0)).max() < 0.5 * dt
    # Velocity: no jump at the changes of base beyond those inside a step (the
    # largest change of velocity between two samples away from any swap).
    swaps = np.flatnonzero(np.diff(walk4.step_index)) + 1
    jumps = np.abs(np.diff(vel, axis=0)).max(axis=1)
    away = np.ones(jumps.size, dtype=bool)
    for k in swaps:
        away[max(k - 3, 0):k + 3] = False
    inside = jumps[away].max()
    for k in swaps:
        assert np.abs(vel[k] - vel[k - 1]).max() <= 2 * inside
    assert np.isfinite(acc).all()


def test_every_link_is_continuous_across_changes_of_base(walk4):
    swaps = np.flatnonzero(np.diff(walk4.step_index)) + 1
    for k in swaps:
        jump = np.abs(walk4.landmarks[k] - walk4.landmarks[k - 1]).max()
        typical = np.abs(walk4.landmarks[k + 1] - walk4.landmarks[k]).max()
        assert jump < 2 * typical + 1e-9


def test_feet_never_penetrate_the_floor_and_land_flat(robot, walk4):
    for name in ("right_sole", "left_sole"):
        assert walk4.landmark(name)[:, 2].min() > -2e-4  # (4.15)'s own sole sits 0.12 mm low
    g = WalkGait()
    soles = walk4.landmark("left_sole")
    # The left foot lands where the plan says: s, 3 s ahead.
    for k, x in ((2000, g.advance), (6000, 3 * g.advance)):
        np.testing.assert_allclose(soles[k][[0, 2]], [x, 0.0], atol=5e-4)


@pytest.mark.parametrize("law", ["ct", "pdg", "pid", "pd"])
def test_zmp_over_a_four_step_walk(robot, law):
    """docs/gait.md's table: computed torque and PD + gravity walk the 4 steps; PD and PID
    scuff their swing sole 1 mm into the floor at its lift-off, about 60 ms in (the log
    ends there); the sagittal ZMP stays on the sole while each walks; laterally it leaves."""
    log = walk4_log = walk(robot, 4, controller=law, criteria=SAGITTAL)
    if law in ("ct", "pdg"):
        assert log.verdict == "walks", log.verdict_line()
    else:
        assert log.verdict == "scuffs" and 0.05 < log.verdict_time < 0.07, log.verdict_line()
    assert walk4_log.sagittal_margin.min() > 0.0, f"{law}: sagittal ZMP leaves the sole"
    assert log.lateral_margin.min() < 0.0  # the documented lateral result (docs/errata.md)
    # The real support polygon (the sole's rectangle) is left sideways: its margin is the lateral one.
    np.testing.assert_allclose(log.zmp_margin, np.minimum(log.sagittal_margin, log.lateral_margin), atol=1e-15)


def test_walk_to_a_distance(robot):
    n, rest = steps_for_distance(0.5, WalkGait())
    assert (n, round(rest, 12)) == (3, 0.05)
    log = walk_to(robot, 0.3, criteria=SAGITTAL)
    assert log.step_index.max() == 2  # 2 steps: 3 single supports


@pytest.mark.parametrize("d", [-0.1, 0.1, float("nan")])
def test_bad_distance(d):
    with pytest.raises(InvalidParameter, match="distance"):
        steps_for_distance(d, WalkGait())


def test_unreachable_gait_is_refused(robot):
    from biped_pin import BipedError

    with pytest.raises(BipedError, match="reach"):
        walk(robot, 1, WalkGait(stride=0.7))


def test_walk_log_round_trips(tmp_path, walk4):
    p = walk4.save(tmp_path / "walk.npz")
    back = WalkLog.load(p)
    np.testing.assert_array_equal(back.landmarks, walk4.landmarks)
    assert list(back.stance_leg[:2]) == ["right", "right"]
    c = walk4.save_csv(tmp_path / "walk.csv")
    lines = c.read_text().splitlines()
    assert len(lines) == walk4.time.size + 1 and lines[0].startswith("time_s,state,step,phase")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["walk.csv", "walk.npz"]


@pytest.mark.parametrize("change", [{"gravity": 0.0}, {"mass": 1e-6}])
def test_physically_meaningless_robots_are_refused(change):
    from dataclasses import replace

    from biped_pin import THESIS_PARAMS, load_robot

    p = THESIS_PARAMS
    if "gravity" in change:
        p = replace(p, gravity=0.0)
    else:
        p = replace(p, **{k: replace(getattr(p, k), mass=1e-6) for k in ("shin", "thigh", "pelvis", "torso", "foot")})
    with pytest.raises(InvalidParameter, match="a walk needs gravity"):
        walk(load_robot(params=p), 1)


@pytest.mark.parametrize("bad", [dict(controller="foo"), dict(n_steps=True), dict(plant="rigid"), dict(dt=0.5)])
def test_bad_walk_arguments_are_typed_errors(robot, bad):
    kw = {"n_steps": 1, **bad}
    with pytest.raises(InvalidParameter):
        walk(robot, **kw)


def test_bad_load_robot_arguments_are_typed_errors():
    from biped_pin import ModelLoadError, load_robot

    with pytest.raises(InvalidParameter, match="expected a biped_pin.BipedParams"):
        load_robot(params="x")
    with pytest.raises(ModelLoadError, match="unknown robot"):
        load_robot("atlas")


def test_the_zmp_follows_the_com_in_the_sagittal_plane(walk4):
    """The sign of the ZMP's x: in the slow single supports the ZMP stays near the
    CoM's ground projection (the ZMP of a static robot is that projection); the
    margins alone use |x| and would not see a flipped sign."""
    from biped_pin.robot.support import to_sole_frame

    ss = walk4.phase != "ds"
    j = np.where(walk4.phase == "ss-left", 1, 0)
    T = walk4.sole_placement[np.arange(walk4.time.size), j]
    zmp_x = np.array([to_sole_frame(walk4.zmp[k], T[k])[0] for k in np.flatnonzero(ss)])
    com_x = np.array([to_sole_frame(walk4.com[k], T[k])[0] for k in np.flatnonzero(ss)])
    assert np.corrcoef(zmp_x, com_x)[0, 1] > 0.8
    assert np.median(np.abs(zmp_x - com_x)) < 0.03  # [m]


def test_a_lifted_sample_never_scores_a_margin(robot):
    from biped_pin.gait.record import support_margins

    phase = np.array(["ss-right", "ss-right"])
    soles = np.repeat(np.eye(4)[None, None], 2, axis=0).repeat(2, axis=1)
    zm, sm, lm = support_margins(robot, phase, np.zeros((2, 3)), soles, np.array([False, True]))
    assert zm[0] == pytest.approx(0.05) and sm[0] == pytest.approx(0.17) and lm[0] == pytest.approx(0.05)
    assert zm[1] == sm[1] == lm[1] == -np.inf  # the ground would have to pull: no ZMP at the centre


def test_a_crushing_torso_saturates_the_motors_and_without_a_supply_limit_diverges():
    """A 1e6 kg torso: Table 4.1's motors at their 24 V supply cannot hold it, from the
    first sample (saturates, the motor named); with no supply limit the law's voltages
    hold it, but the ground cannot: the walk fails within 0.1 s all the same."""
    from dataclasses import replace

    from biped_pin import THESIS_PARAMS, load_robot
    from biped_pin.sim.motor import Motor, MotorBank

    p = THESIS_PARAMS
    heavy = load_robot(params=replace(p, torso=replace(p.torso, mass=1e6)))
    log = walk(heavy, 1, criteria=SAGITTAL)
    assert log.verdict == "saturates" and log.verdict_time == 0.0, log.verdict_line()
    assert "motor voltage 24 V, at its limit 24 V" in log.verdict_detail
    unlimited = walk(heavy, 1, criteria=SAGITTAL, motors=MotorBank(Motor(max_voltage=None)))
    assert not unlimited.walks and unlimited.verdict != "saturates" and unlimited.verdict_time < 0.1


def test_the_swing_foot_lands_softly_where_the_plan_says(walk4):
    """The swing references end at rest (the quintic blend (3.37) has zero rate at its
    ends), so with computed torque every touchdown is slower than 1 mm/s; 4 steps make
    4 touchdowns, the left foot first."""
    downs = walk4.touchdowns()
    assert [leg for _, leg, _ in downs] == ["left", "right", "left", "right"]
    assert [t for t, _, _ in downs] == pytest.approx([2.0, 4.0, 6.0, 8.0])
    assert max(float(np.linalg.norm(v)) for _, _, v in downs) < 1e-3
