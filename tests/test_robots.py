"""Other bipeds: loading, the numerical IK, the comparison with the thesis robot."""

import numpy as np
import pinocchio as pin
import pytest

from biped_pin import ModelLoadError, UnreachableTarget
from biped_pin.gait.params import FLOATING_GAIT
from biped_pin.kinematics.closed_form import solve_ik
from biped_pin.kinematics.numeric import single_support_tasks, solve_numeric_ik, thesis_tasks
from biped_pin.robot.compare import com_height, compare, derived_pendulum
from biped_pin.robot.registry import REGISTRY, list_robots
from biped_pin.robot.registry import load_robot as load_biped

pytest.importorskip("example_robot_data")
FLOATING = ["talos_legs", "g1"]


@pytest.fixture(scope="module", params=FLOATING)
def biped(request):
    return load_biped(request.param)


def test_registry_lists_the_thesis_robot_and_others():
    names = [s.name for s in list_robots()]
    assert names[0] == "thesis" and {"talos_legs", "g1", "bolt"} <= set(names)
    assert not REGISTRY["bolt"][0].walkable and "point feet" in REGISTRY["bolt"][0].why


def test_unknown_robot():
    with pytest.raises(ModelLoadError, match="unknown robot"):
        load_biped("atlas")


@pytest.mark.parametrize("name", ["talos_legs", "g1", "bolt"])
def test_mass_and_com_agree_with_pinocchio_on_the_raw_urdf(name):
    import example_robot_data as erd

    b = load_biped(name)
    raw = erd.load(name)  # the URDF as example-robot-data ships it, parsed by Pinocchio
    assert b.mass == pytest.approx(sum(i.mass for i in raw.model.inertias), rel=1e-12)
    q = b.q0.copy()
    c_ours = pin.centerOfMass(b.robot.model, b.robot.data, q)
    c_raw = pin.centerOfMass(raw.model, raw.model.createData(), q)
    np.testing.assert_allclose(c_ours, c_raw, atol=1e-12)


def test_standing_posture_puts_the_right_sole_flat_at_the_origin(biped):
    m, d = biped.robot.model, biped.robot.data
    pin.framesForwardKinematics(m, d, biped.q0)
    sole = d.oMf[m.getFrameId(biped.spec.right_sole)]
    np.testing.assert_allclose(sole.translation, 0.0, atol=1e-12)
    np.testing.assert_allclose(sole.rotation[2], [0, 0, 1], atol=1e-12)


def test_numeric_ik_reaches_planned_references(biped):
    """A middle step's references (CoM swept over the stance foot at a walking height
    5 cm below standing, swing sole on the parabola) are reached to 1e-6, sample by
    sample. (At the standing height G1's nearly straight legs cannot carry the CoM
    over one foot: the IK says so, with the task and the residual.)"""
    from biped_pin.planners import line, swing_height

    m, d = biped.robot.model, biped.robot.data
    pin.framesForwardKinematics(m, d, biped.q0)
    sw0 = d.oMf[m.getFrameId(biped.spec.left_sole)].copy()
    h = com_height(biped) - 0.05
    t = np.linspace(0, 2.0, 21)
    cx = line(t, 2.0, -0.05, 0.05)[0]
    fx = line(t, 2.0, -0.1, 0.1)[0]
    fz = swing_height(t, 2.0, 0.0, 0.0, 0.04)[0]
    q = biped.q0
    for k in range(t.size):
        target = pin.SE3(sw0.rotation, np.array([fx[k], sw0.translation[1], fz[k]]))
        q, _ = solve_numeric_ik(biped.robot, single_support_tasks(biped, [cx[k], 0.0, h], target), q, tol=1e-9)
        pin.framesForwardKinematics(m, d, q)
        np.testing.assert_allclose(pin.centerOfMass(m, d, q), [cx[k], 0.0, h], atol=1e-6)
        np.testing.assert_allclose(d.oMf[m.getFrameId(biped.spec.left_sole)].translation, target.translation, atol=1e-6)
        assert np.all(q[7:] >= m.lowerPositionLimit[7:] - 1e-12) and np.all(q[7:] <= m.upperPositionLimit[7:] + 1e-12)


def test_numeric_ik_reports_unreachable(biped):
    m, d = biped.robot.model, biped.robot.data
    pin.framesForwardKinematics(m, d, biped.q0)
    far = d.oMf[m.getFrameId(biped.spec.left_sole)].copy()
    far.translation = far.translation + np.array([3.0, 0, 0])
    # Which task is left with the largest residual depends on the floating-point
    # path the iterations take (another CPU, another BLAS); what must hold on any
    # machine is the typed error, a task named with its residual, and the reason.
    with pytest.raises(UnreachableTarget, match=r"task '.+' still misses by .* out of reach"):
        solve_numeric_ik(biped.robot, single_support_tasks(biped, [0.0, 0.0, com_height(biped)], far), biped.q0,
                         max_iter=60)


def test_thesis_robot_generic_ik_equals_closed_form(robot):
    """The thesis step's references solved by DLS give the closed form's joints."""
    from biped_pin.sim.welded import thesis_step

    refs, jt = thesis_step(robot)
    b = load_biped("thesis")
    q = robot.q0.copy()
    for k in range(0, refs.time.size, 100):
        c, f = refs.cog[0][k], refs.foot[0][k]
        q, _ = solve_numeric_ik(b.robot, thesis_tasks(c[:3], c[3], f[:2], f[2]), q, tol=1e-12)
        np.testing.assert_allclose(q, jt.q[k], atol=1e-9)
    closed = solve_ik(refs.cog[0][-1, :3], refs.foot[0][-1, :2]).q
    np.testing.assert_allclose(q, closed, atol=1e-9)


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
PLANNED_MARGIN_MM = {"talos_legs": (13.3, 13.4), "g1": (-4.5, -4.3)}


@pytest.mark.parametrize("name", FLOATING)
def test_two_step_walk_zmp_in_the_real_support_polygon(name):
    from biped_pin import walk
    from biped_pin.gait.state_machine import StepStateMachine

    b = load_biped(name)
    log = walk(b, 2, plant="ideal")
    margin, t, phase = log.min_margin()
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
    assert margin < -0.02 and phase.startswith("ss-")
    starts = log.time[1:][(log.phase[1:] != log.phase[:-1]) & (log.phase[1:] == phase)]
    assert np.min(np.abs(starts - t)) < 0.02  # at the start of a single support


def test_support_polygons_follow_the_contact_geometry():
    """Talos: its sole rectangle. G1: the hull of the points below its four contact
    spheres' centres, which lie on the sole plane in the standing posture."""
    from biped_pin.robot.erd import foot_spheres

    talos = load_biped("talos_legs")
    np.testing.assert_allclose(np.sort(talos.support_polygon("left")[:, 0]), [-0.1, -0.1, 0.1, 0.1])
    g1 = load_biped("g1")
    m = g1.robot.model
    for leg in ("right", "left"):
        poly = g1.support_polygon(leg)
        assert len(poly) == 4
        centres, radius = foot_spheres(g1.robot, m.frames[m.getFrameId(g1.sole_frame(leg))].parentFrame)
        # The polygon spans the sphere centres, not centres plus a diameter.
        np.testing.assert_allclose(np.ptp(poly, axis=0), np.ptp(centres[:, :2], axis=0), atol=1e-9)
        assert g1.spec.foot_length == pytest.approx(np.ptp(centres[:, 0]), abs=1e-9)


def test_polygon_margin():
    from biped_pin.robot.support import convex_hull, directional_margins, polygon_margin, rectangle

    square = convex_hull(rectangle(0.2, 0.1))
    assert polygon_margin(np.zeros(2), square) == pytest.approx(0.05)
    assert polygon_margin(np.array([0.15, 0.0]), square) == pytest.approx(-0.05)
    sag, lat = directional_margins(np.array([0.02, -0.03]), square)
    assert sag == pytest.approx(0.08) and lat == pytest.approx(0.02)
    # A triangle: the distance to its hypotenuse x + y = 1 from (0.25, 0.25) is 0.5 / sqrt(2).
    tri = convex_hull([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.2, 0.2]])
    assert len(tri) == 3
    assert polygon_margin(np.array([0.25, 0.25]), tri) == pytest.approx(0.25)
    assert polygon_margin(np.array([0.45, 0.45]), tri) == pytest.approx(0.1 / np.sqrt(2))


@pytest.mark.parametrize("name", FLOATING)
def test_closed_loop_simulation_tracks_the_walk_and_agrees_on_the_zmp(name):
    """Constrained floating-base dynamics with contact-consistent computed torque:
    tracking to 0.2 mrad, the contact force equals the weight, and the simulated
    ZMP margin matches the plan's inverse-dynamics one."""
    from biped_pin import walk

    b = load_biped(name)
    plan = walk(b, 1, plant="ideal")
    sim = walk(b, 1)
    assert sim.plant == "constrained"
    assert np.abs(sim.q - sim.q_ref).max() < 2e-4
    g = -b.robot.model.gravity.linear[2]
    np.testing.assert_allclose(sim.ground_force[:, 2], b.mass * g, rtol=2e-3)  # quasi-static vertical motion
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


def test_pink_provider_gives_the_dls_plan_on_talos():
    """Talos's legs with the stance sole, the swing sole, the CoM and the base
    orientation as tasks are exactly determined: both IK providers must find the
    same joints (each to its 1e-7 tolerance)."""
    pytest.importorskip("pink")
    from dataclasses import replace

    from biped_pin.gait.engine import plan

    b = load_biped("talos_legs")
    ours, _ = plan(b, 1)
    theirs, _ = plan(replace(b, ik="pink"), 1)
    for a, c in zip(ours, theirs):
        np.testing.assert_allclose(c.reference.q, a.reference.q, atol=1e-6)
