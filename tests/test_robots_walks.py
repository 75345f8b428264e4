"""The registry's robots beside the thesis robot: pendulum, comparison table, walks."""


import numpy as np
import pytest

from biped_pin.gait.params import FLOATING_GAIT
from biped_pin.robot.compare import compare
from biped_pin.robot.pendulum import com_height, derived_pendulum
from biped_pin.robot.registry import load_robot as load_biped

pytest.importorskip("example_robot_data")
FLOATING = ["talos_legs", "g1"]


def test_derived_pendulum_of_the_thesis_robot():
    b = load_biped("thesis")
    pend = derived_pendulum(b)
    assert pend.mass == pytest.approx(16.5)
    # Kr / (M g l) is the thesis's 12.4; l is the robot's own CoM height.
    assert pend.spring_stiffness / (pend.mass * pend.gravity * pend.length) == pytest.approx(1500 / (16.5 * 9.8 * 0.75))
    assert pend.length == pytest.approx(com_height(b))


def test_comparison_table():
    rows = {r["robot"]: r for r in compare()}
    assert set(rows) == {"thesis", "talos_legs", "g1"}
    assert rows["talos_legs"]["mass_kg"] == pytest.approx(48.707, abs=1e-3)
    # The thesis robot's pendulum plan fits its 0.34 m sole; the others' soles are
    # too short for the thesis's timing: the test states the limit they hit.
    assert rows["thesis"]["pendulum_zmp_margin_m"] > 0
    assert rows["talos_legs"]["pendulum_zmp_margin_m"] < 0 and rows["g1"]["pendulum_zmp_margin_m"] < 0
    assert rows["thesis"]["achievable_stride_m"] > 0.3  # Table 4.2's stride is within reach


# The ZMP's single-support margin in the real support polygon (the planned motion,


# perfect tracking): Talos's 0.2 x 0.13 m rectangle holds it; G1's sphere feet
# touch the floor below the sphere centres only, and the plan passes that hull's
# heel by 4.4 mm (docs/robots.md).
PLANNED_MARGIN_MM = {"talos_legs": (13.3, 13.4)}


@pytest.mark.parametrize("name", FLOATING)
def test_two_step_walk_zmp_in_the_real_support_polygon(name):
    from biped_pin import walk
    from biped_pin.gait.state_machine import StepStateMachine

    b = load_biped(name)
    log = walk(b, 2, plant="ideal")
    margin, t, phase = log.min_margin()
    if name == "g1":  # its plan passes the hull's heel as its first single support starts: the log ends there
        assert log.verdict == "tips" and "heel" in log.verdict_detail and 2.0 < log.verdict_time < 2.05
        assert margin < 0 and t == log.verdict_time and log.time[-1] == t
        return
    lo, hi = PLANNED_MARGIN_MM[name]
    assert lo < margin * 1e3 < hi, f"{name}: minimum margin {margin * 1e3:.2f} mm at t = {t:.2f} s ({phase})"
    # Two changes of base, three single supports: the feet end where the plan put
    # them, the right 0.2 m and the left 0.3 m ahead; the states follow Fig. 4.13.
    np.testing.assert_allclose(log.sole_placement[-1, :, 0, 3], [0.2, 0.3], atol=1e-6)
    assert set(log.phase) == {"ds", "ss-right", "ss-left"}
    assert [0] + [int(x) for x in log.transitions[:, 2]] == StepStateMachine(2).sequence()
    assert set(log.state[log.phase == "ds"]) == {0, 2, 5}


@pytest.mark.parametrize("name", FLOATING)
def test_at_the_thesis_bound_the_zmp_passes_the_heel(name):
    """The limit they hit: with |u| <= 1 m/s^2, the thesis's bound, the plan's
    saturated start demands a ZMP behind the stance heel."""
    from dataclasses import replace

    from biped_pin import walk

    log = walk(load_biped(name), 1, replace(FLOATING_GAIT, cog_bound=1.0), plant="ideal")
    margin, t, phase = log.min_margin("sagittal")
    assert log.verdict == "tips" and "heel" in log.verdict_detail and t == log.verdict_time, log.verdict_line()
    assert margin < 0 and phase.startswith("ss-")
    starts = log.time[1:][(log.phase[1:] != log.phase[:-1]) & (log.phase[1:] == phase)]
    assert np.min(np.abs(starts - t)) < 0.02  # at the start of a single support


@pytest.mark.parametrize("name", FLOATING)
def test_closed_loop_simulation_tracks_the_walk_and_agrees_on_the_zmp(name):
    """Constrained floating-base dynamics with contact-consistent computed torque:
    tracking to 0.2 mrad, the contact force equals the weight, and the simulated
    ZMP margin matches the plan's inverse-dynamics one."""
    from biped_pin import walk

    b = load_biped(name)
    plan = walk(b, 1, plant="ideal")
    sim = walk(b, 1, plant="constrained")  # under computed torque, its law in a plant that holds the soles
    assert sim.plant == "constrained"
    assert np.abs(sim.q - sim.q_ref).max() < 2e-4
    g = -b.robot.model.gravity.linear[2]
    np.testing.assert_allclose(sim.ground_force[:, 2], b.mass * g, rtol=2e-3)  # quasi-static vertical motion
    if name == "g1":  # both tip over the heel as the first single support starts, within one plan sample
        assert plan.verdict == sim.verdict == "tips" and "heel" in sim.verdict_detail
        assert abs(plan.verdict_time - sim.verdict_time) <= 0.01
    else:
        assert sim.zmp_margin.min() == pytest.approx(plan.zmp_margin.min(), abs=2e-3)


def test_rotor_inertia_option_changes_the_torques():
    from dataclasses import replace

    from biped_pin import InvalidParameter
    from biped_pin.gait.engine import plan
    from biped_pin.sim.constrained import simulate_biped

    b = load_biped("talos_legs")
    assert np.allclose(b.robot.model.armature[6:], 0.1)  # Talos's SRDF: 1e-5 kg m^2 x 100^2
    phases, _ = plan(b, 1, replace(FLOATING_GAIT, ds_duration=1.0))
    args = (np.concatenate([ph.start + ph.reference.time for ph in phases]),
            np.concatenate([ph.reference.q for ph in phases]), np.concatenate([ph.reference.qd for ph in phases]),
            np.concatenate([ph.reference.qdd for ph in phases]),
            [("right", "left") if ph.phase == "ds" else (ph.phase[3:],) for ph in phases
             for _ in range(ph.reference.time.size)])
    with_rotors = simulate_biped(b, *args)
    bare = simulate_biped(b, *args, rotors=False)
    assert np.abs(with_rotors.tau - bare.tau).max() > 1e-3
    with pytest.raises(InvalidParameter, match="armature"):
        simulate_biped(b, *args, armature=np.ones(3))
