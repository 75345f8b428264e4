"""The torque-limited whole-body QP with the DCM stabiliser (controller "wbc"), on MuJoCo's floor.

Expected values come from physics, not from the law: the QP's answer is checked
against Pinocchio's inverse dynamics (RNEA) of its own accelerations, the walks from
the contact forces MuJoCo logged, and the stabiliser's error dynamics by integrating
the pendulum it assumes.
"""

import math

import numpy as np
import pinocchio as pin
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("example_robot_data")

from biped_pin import InvalidParameter, default_gait, load_robot, walk  # noqa: E402
from biped_pin.control.dcm import DcmStabiliser  # noqa: E402
from biped_pin.control.task_qp import COP_MARGIN, TORQUE_HEADROOM, WholeBodyQP  # noqa: E402


@pytest.fixture(scope="module")
def talos():
    return load_robot("talos_legs")


@pytest.fixture(scope="module")
def walks():
    """8 steps of each floating robot at its default wbc gait (about 10 s each)."""
    return {name: walk(load_robot(name), 8, controller="wbc") for name in ("talos_legs", "g1")}


def rectangle(b, side):
    P = b.support_polygon(side)
    return P[:, 0].min(), P[:, 0].max(), P[:, 1].min(), P[:, 1].max()


def in_sole_frame(log, sel, j, force, cop):
    """Sole j's logged force [N] and CoP [m] at the samples ``sel``, in the sole's own frame."""
    R, p = log.sole_placement[sel, j, :3, :3], log.sole_placement[sel, j, :3, 3]
    return np.einsum("nji,nj->ni", R, force[sel, j]), np.einsum("nji,nj->ni", R, cop[sel, j] - p)


def assert_inside_the_qp_s_rows(b, side, f, cop):
    """Each force f [N] (n, 3) inside the QP's inscribed pyramid (mu / sqrt 2, mu = 1) and its
    CoP [m] (n, 3) at least 0.9 of the QP's margin inside the sole's rectangle."""
    assert np.max(np.maximum(np.abs(f[:, 0]), np.abs(f[:, 1])) / f[:, 2]) <= 1.0 / math.sqrt(2.0)
    x0, x1, y0, y1 = rectangle(b, side)
    mx, my = min(COP_MARGIN, (x1 - x0) / 4), min(COP_MARGIN, (y1 - y0) / 4)
    assert np.all(cop[:, 0] >= x0 + 0.9 * mx) and np.all(cop[:, 0] <= x1 - 0.9 * mx)
    assert np.all(cop[:, 1] >= y0 + 0.9 * my) and np.all(cop[:, 1] <= y1 - 0.9 * my)


@pytest.mark.parametrize("name", ["talos_legs", "g1"])
def test_each_floating_robot_walks_8_steps_at_a_real_robot_s_pace_within_its_limits(walks, name):
    """The issue's target: >= 0.25 m/s over the whole walk (its start and stop included),
    every joint torque inside 95 % of its effort limit and every speed inside its limit."""
    log, b = walks[name], load_robot(name)
    assert log.verdict == "walks", log.verdict_line()
    done, travel, walked = log.covered()
    assert done == 8
    assert travel / walked >= 0.25
    assert np.max(np.abs(log.tau) / b.model.effortLimit[6:]) <= TORQUE_HEADROOM + 1e-9
    assert np.max(np.abs(log.qd[:, 6:]) / b.model.velocityLimit[6:]) < 1.0


@pytest.mark.parametrize("name", ["talos_legs", "g1"])
def test_the_floor_s_forces_meet_the_qp_s_cones_and_cops_in_single_support(walks, name):
    """Checked from MuJoCo's logged contact forces, not from the QP's report: in single
    support the stance sole's tangential force is inside the QP's inscribed pyramid
    (mu / sqrt 2, where MuJoCo's own floor allows mu) and its CoP at least 0.9 of the QP's
    margin inside the sole (30 mm, a quarter of G1's 60 mm width across)."""
    log, b = walks[name], load_robot(name)
    for j, side in enumerate(("right", "left")):
        f, cop = in_sole_frame(log, log.phase == f"ss-{side}", j, log.sole_force, log.sole_cop)
        assert np.all(f[:, 2] > 0.5 * b.mass * 9.81)
        assert_inside_the_qp_s_rows(b, side, f, cop)
    assert log.zmp_margin.min() > 0.005  # the whole walk's ZMP, double supports included [m]


@pytest.mark.parametrize("name", ["talos_legs", "g1"])
def test_in_double_support_the_floor_meets_the_qp_s_cones_and_cops_where_a_sole_carries_a_third_of_the_weight(
        walks, name):
    """The same check on each sole of a double support that carries 30 % of the weight or
    more, on the instantaneous samples (MuJoCo's contacts at its last step before the
    sample). Below that a leaving or landing sole at 10-30 % of the weight has its CoP past
    0.9 of the margin at some samples (measured 2026-12-24: Talos 42 of 727, G1 none of
    562), while it stays flat on the floor (the verdict's tilt and slip checks hold): single
    MuJoCo steps drop two corners' contacts of a sole pressing the floor by micrometres
    (docs/control.md). Over each control period, the next test."""
    log, b = walks[name], load_robot(name)
    for j, side in enumerate(("right", "left")):
        f, cop = in_sole_frame(log, log.phase == "ds", j, log.sole_force, log.sole_cop)
        on = f[:, 2] >= 0.3 * b.mass * 9.81
        assert on.sum() > 1000  # most of the double supports' samples [-]
        assert_inside_the_qp_s_rows(b, side, f[on], cop[on])


def test_the_plan_lands_every_sole_on_the_floor_though_the_standing_posture_holds_one_above_it(talos):
    """Talos's standing posture q0 holds the left sole 0.29 mm above the right (its joint
    angles); the plan's footholds are all at the lower sole's height, so at every sample of
    every double support both soles of the plan's reference are on the floor (forward
    kinematics of the plan's joints; 1e-6 m is the plan's IK tolerance)."""
    from biped_pin.gait.engine import plan

    m, d = talos.model, talos.model.createData()
    pin.framesForwardKinematics(m, d, talos.q0)
    up = [d.oMf[m.getFrameId(talos.sole_frame(s))].translation[2] for s in ("right", "left")]
    assert up[1] - up[0] > 2.5e-4  # the premise: q0's left sole is higher
    phases, _ = plan(talos, 4)
    heights = []
    for ph in phases:
        if ph.phase != "ds":
            continue
        for q in ph.reference.q:
            pin.framesForwardKinematics(m, d, q)
            heights.append([d.oMf[m.getFrameId(talos.sole_frame(s))].translation[2] for s in ("right", "left")])
    heights = np.array(heights)
    assert len(heights) > 100 and np.max(np.abs(heights - min(up))) < 1e-6


@pytest.mark.parametrize("name", ["talos_legs", "g1"])
def test_the_period_wrench_is_the_floor_s_impulse_over_each_control_period(walks, name):
    """Newton over the whole walk: the soles' forces over each control period, times the
    period, plus gravity's impulse, equal the change of the robot's linear momentum m v_CoM
    from the first sample to the last (Pinocchio's CoM velocity of the logged states)."""
    log, b = walks[name], load_robot(name)
    dt = float(np.median(np.diff(log.time)))
    g = b.model.gravity.linear
    d = b.model.createData()

    def com_velocity(k: int):
        pin.centerOfMass(b.model, d, log.q[k], log.qd[k])
        return d.vcom[0].copy()  # [m/s]

    v0, v1 = com_velocity(0), com_velocity(-1)
    impulse = log.period_sole_force[:-1].sum(axis=(0, 1)) * dt + b.mass * g * (log.time[-1] - log.time[0])
    change = b.mass * (v1 - v0)
    weight_s = b.mass * np.linalg.norm(g) * (log.time[-1] - log.time[0])  # [N s], the scale
    assert np.all(np.abs(impulse - change) < 2e-5 * weight_s)


@pytest.mark.parametrize("name", ["talos_legs", "g1"])
def test_in_double_support_the_floor_meets_the_qp_s_cones_and_cops_over_every_control_period(walks, name):
    """The issue's "at every tick", on each sole of every double support that carries 15 %
    of the weight or more over the control period: the floor's wrench over the period for
    which the QP's torques are held (the log's period force and CoP) is inside the QP's
    pyramid and its CoP 0.9 of the QP's margin inside the sole. docs/control.md: the
    instantaneous samples are not (single MuJoCo steps drop two corners of a leaving sole),
    and from 10 to 15 % of the weight Talos's leaving sole's CoP jitters, moving by up to
    91 mm between periods (7 such periods past 0.9 of the margin)."""
    log, b = walks[name], load_robot(name)
    for j, side in enumerate(("right", "left")):
        f, cop = in_sole_frame(log, log.phase == "ds", j, log.period_sole_force, log.period_sole_cop)
        on = f[:, 2] >= 0.15 * b.mass * 9.81  # False where NaN
        assert on.sum() > 1200
        assert_inside_the_qp_s_rows(b, side, f[on], cop[on])


def standing_state(b, rng):
    q = b.q0.copy()
    q[7:] += rng.uniform(-0.05, 0.05, b.model.nq - 7)
    return q, rng.uniform(-0.2, 0.2, b.model.nv)


@pytest.mark.parametrize("sides", [("right", "left"), ("left",)])
def test_the_qp_s_answer_is_the_robot_s_inverse_dynamics_within_its_constraints(talos, sides):
    """RNEA of the QP's accelerations, less its contact wrenches, is zero on the base and
    the QP's torques on the joints; each wrench is in its pyramid with its CoP inside the
    margin; every torque inside 95 % of its limit; each stance sole does not accelerate;
    the soles' forces are Newton's m (c'' - g) of the CoM's acceleration."""
    b, rng = talos, np.random.default_rng(7)
    m, d = b.model, b.model.createData()
    qp = WholeBodyQP(b, m)
    for _ in range(5):
        q, v = standing_state(b, rng)
        com_acc, base_acc = rng.uniform(-0.5, 0.5, 3), rng.uniform(-1, 1, 3)
        swing = None
        if len(sides) == 1:
            pin.framesForwardKinematics(m, d, q)
            pose = d.oMf[m.getFrameId(b.sole_frame("right"))].copy()
            pose.translation[2] += 0.05
            swing = {"side": "right", "pose": pose, "velocity": np.zeros(6), "acceleration": np.zeros(6)}
        sol = qp.solve(q, v, com_acc, swing, base_acc, rng.uniform(-1, 1, m.nv - 6), sides)
        assert not sol.unbounded
        pin.computeJointJacobians(m, d, q)
        pin.framesForwardKinematics(m, d, q)
        J = [pin.getFrameJacobian(m, d, m.getFrameId(b.sole_frame(s)), pin.ReferenceFrame.LOCAL) for s in sides]
        lam = sol.wrench.reshape(len(sides), 6)
        residual = pin.rnea(m, d, q, v, sol.a) - sum(Ji.T @ li for Ji, li in zip(J, lam))
        assert np.allclose(residual[:6], 0.0, atol=1e-6 * b.mass * 9.81)
        assert np.allclose(residual[6:], sol.tau, atol=1e-6 * b.mass * 9.81)
        assert np.all(np.abs(sol.tau) <= TORQUE_HEADROOM * m.effortLimit[6:] + 1e-6)
        pin.forwardKinematics(m, d, q, v, sol.a)
        for s, li in zip(sides, lam):
            fid = m.getFrameId(b.sole_frame(s))
            acc = pin.getFrameAcceleration(m, d, fid, pin.ReferenceFrame.LOCAL).vector
            vel = pin.getFrameVelocity(m, d, fid, pin.ReferenceFrame.LOCAL).vector
            assert np.allclose(acc, -qp.w.kv_contact * vel, atol=1e-6)
            fx, fy, fz, mx, my = li[:5]
            assert fz >= -1e-6 and max(abs(fx), abs(fy)) <= fz / math.sqrt(2.0) + 1e-6
            x0, x1, y0, y1 = qp.extent[s]
            assert x0 - 1e-6 <= -my / fz <= x1 + 1e-6 and y0 - 1e-6 <= mx / fz <= y1 + 1e-6
        # Newton on the whole robot: the soles' world forces are m (c'' - g)
        pin.centerOfMass(m, d, q, v, sol.a)
        pin.framesForwardKinematics(m, d, q)
        world = sum(d.oMf[m.getFrameId(b.sole_frame(s))].rotation @ li[:3] for s, li in zip(sides, lam))
        assert np.allclose(world, b.mass * (d.acom[0] - m.gravity.linear), atol=1e-6 * b.mass * 9.81)


@pytest.mark.parametrize("sides", [("right", "left"), ("left",)])
def test_the_momentum_task_damps_the_centroidal_angular_momentum(talos, sides):
    """With the momentum task alone weighted (1e4: the others at 1e-6 or off, its residual is a rate per kg), the rate of the
    centroidal angular momentum that Pinocchio computes from the QP's accelerations,
    (A_g a + dA_g v) angular, is -kv_momentum times the momentum A_g v (the task asks it)."""
    from biped_pin.control.task_qp import TaskWeights

    b, rng = talos, np.random.default_rng(3)
    m, d = b.model, b.model.createData()
    w = TaskWeights(com=0.0, swing=0.0, base=0.0, posture=1e-6, momentum=1e4)
    qp = WholeBodyQP(b, m, weights=w)
    for _ in range(3):
        q, v = standing_state(b, rng)
        sol = qp.solve(q, v, np.zeros(3), None, np.zeros(3), np.zeros(m.nv - 6), sides)
        assert not sol.unbounded
        L = pin.computeCentroidalMomentum(m, d, q, v).angular.copy()  # [kg m^2/s]
        rate = pin.computeCentroidalMomentumTimeVariation(m, d, q, v, sol.a).angular  # d.dhg [N m]
        assert np.allclose(rate, -w.kv_momentum * L, atol=1e-3 * w.kv_momentum * np.abs(L).max()), (rate, L)


def knees_limited(b, limit):
    effort = b.model.effortLimit[6:].copy()
    knees = [i for i in range(b.model.nv - 6) if "_4_" in b.model.names[2 + i]]
    assert len(knees) == 2  # leg_*_4_joint: the knees
    effort[knees] = limit
    return effort, knees


def test_a_torque_bound_binds_and_the_robot_sags(talos):
    """Knees limited to 1 N m: the QP keeps them at 0.95 N m and, by Newton, the soles
    then carry less than the weight (the CoM accelerates down): the bound is obeyed, not
    the CoM task."""
    b, m = talos, talos.model
    effort, knees = knees_limited(b, 1.0)
    qp = WholeBodyQP(b, m, effort=effort)
    sol = qp.solve(b.q0, np.zeros(m.nv), np.zeros(3), None, np.zeros(3), np.zeros(m.nv - 6), ("right", "left"))
    assert not sol.unbounded
    assert np.abs(sol.tau[knees]).max() <= TORQUE_HEADROOM * 1.0 + 1e-9
    assert sol.wrench.reshape(2, 6)[:, 2].sum() < 0.9 * b.mass * 9.81


def test_bounds_no_torque_can_meet_are_reported_and_the_torque_clipped(talos):
    """Knees at twice their speed limit must decelerate within 0.05 s, which 1 N m cannot:
    no answer meets the bounds, the QP says so and clips the torque at the full limit."""
    b, m = talos, talos.model
    effort, knees = knees_limited(b, 1.0)
    qp = WholeBodyQP(b, m, effort=effort)
    v = np.zeros(m.nv)
    v[6 + np.array(knees)] = 2.0 * m.velocityLimit[6 + np.array(knees)]
    sol = qp.solve(b.q0, v, np.zeros(3), None, np.zeros(3), np.zeros(m.nv - 6), ("right", "left"))
    assert sol.unbounded and qp.failures == 1
    assert np.all(np.abs(sol.tau) <= effort + 1e-12) and np.isclose(np.abs(sol.tau[knees]), 1.0).all()


@pytest.mark.parametrize("k", [0.0, 1.0, 3.0])
def test_the_dcm_error_decays_at_the_stabiliser_s_rate(k):
    """On the pendulum the stabiliser assumes (c'' = omega^2 (c - p), p its command), the
    DCM error of a pushed CoM obeys e' = -k e: integrated, e(1 s) = e(0) exp(-k)."""
    st = DcmStabiliser(0.9, 9.81, k_dcm=k)
    c, cd = np.array([0.0, 0.0, 0.9]), np.array([0.0, 0.2, 0.0])  # pushed: 0.2 m/s sideways
    zero, ref = np.zeros(3), np.array([0.0, 0.0, 0.9])
    e0 = st.dcm(c, cd)[1]
    h = 1e-5
    for _ in range(100_000):  # 1 s, semi-implicit Euler
        cd = cd + h * st.com_acceleration(c, cd, ref, zero, zero)
        c = c + h * cd
    assert st.dcm(c, cd)[1] == pytest.approx(e0 * math.exp(-k), rel=1e-3)


def test_the_stabiliser_asks_the_plan_s_acceleration_when_on_the_plan():
    st = DcmStabiliser(0.8, 9.81, k_dcm=2.0)
    c, cd, cdd = np.array([0.1, -0.02, 0.8]), np.array([0.3, 0.1, 0.0]), np.array([-0.4, 0.7, 0.1])
    assert np.allclose(st.com_acceleration(c, cd, c, cd, cdd), cdd)
    with pytest.raises(InvalidParameter, match="k_dcm"):
        DcmStabiliser(0.8, k_dcm=-1.0)


def test_wbc_is_refused_where_it_cannot_run(talos):
    with pytest.raises(InvalidParameter, match="contact-3d"):
        walk(talos, 1, controller="wbc", plant="constrained")
    with pytest.raises(InvalidParameter, match="wbc"):
        walk(talos, 1, controller="lqr")
    with pytest.raises(InvalidParameter, match="expected one of"):
        walk(load_robot("thesis"), 1, controller="wbc")


def test_the_default_gaits_under_wbc_are_the_robots_pace(talos):
    g = default_gait(talos, "wbc")
    assert (g.duration, g.ds_duration, g.advance) == (0.6, 0.2, 0.25)
    assert g.advance / (g.duration + g.ds_duration) == pytest.approx(0.3125)
    assert default_gait(talos) == g  # the default law of a floating robot on the default floor
    assert default_gait(talos, "ct") != g  # computed torque keeps its slow walk


# A push of 0.1 s that changes the CoM's velocity by 0.2 m/s (Talos's legs 48.7 kg: 97.4 N; G1 33.3 kg:
# 66.7 N), 0.25 s into a single support, either way: Talos on its right sole from 2.1 s and its left
# from 2.9 s (0.5 s first double support, then 0.6 s single and 0.2 s double supports), G1 from 1.7 s
# and 2.3 s (0.5 s and 0.1 s). +y is the right sole's swing side and the left sole's stance side.
PUSHES = {("talos_legs", "to the left, on the right sole"): (2.35, 1.0),
          ("talos_legs", "to the right, on the left sole"): (3.15, -1.0),
          ("talos_legs", "to the right, on the right sole"): (2.35, -1.0),
          ("talos_legs", "to the left, on the left sole"): (3.15, 1.0),
          ("g1", "to the left, on the right sole"): (1.95, 1.0),
          ("g1", "to the right, on the left sole"): (2.55, -1.0),
          ("g1", "to the right, on the right sole"): (1.95, -1.0),
          ("g1", "to the left, on the left sole"): (2.55, 1.0)}
STANCE_SIDE = {(name, f"to the {side}, on the {side} sole") for name in ("talos_legs", "g1") for side in ("right", "left")}


def lateral_push(b, case):
    start, sign = PUSHES[case]
    return (start, start + 0.1, (0.0, sign * 0.2 * b.mass / 0.1, 0.0))  # [s], [s], [N]


@pytest.mark.parametrize("case", list(PUSHES), ids=lambda c: f"{c[0]}, {c[1]}")
def test_each_survives_a_0_2_m_s_lateral_push_in_single_support_either_way_and_not_without_feedback(case):
    """With the DCM feedback (the ZMP, the landing of the swing sole and, towards the
    stance sole's outside, the recovery) the walk goes on; with k_dcm = 0 (no balance
    feedback) the same push ends it, well before that walk ends unpushed."""
    b = load_robot(case[0])
    push = lateral_push(b, case)
    kept = walk(b, 8, controller="wbc", push=push)
    assert kept.verdict == "walks", kept.verdict_line()
    assert kept.covered()[0] == 8
    # Without the feedback an 8-step walk fails unpushed too (docs/control.md): the push must
    # end it earlier than that, and within 1.2 s of the push.
    lost = walk(b, 8, controller="wbc", push=push, k_dcm=0.0)
    assert lost.verdict != "walks"
    alone = unpushed_without_feedback(case[0])
    alone_end = math.inf if alone.verdict == "walks" else alone.verdict_time
    assert push[0] < lost.verdict_time < min(push[0] + 1.2, alone_end - 0.5)


@pytest.mark.parametrize("name", ["talos_legs", "g1"])
def test_the_recovery_is_what_survives_a_push_towards_the_stance_side_and_an_unpushed_walk_never_starts_it(
        walks, name, monkeypatch):
    """Without the recovery (its threshold out of reach) each push towards the stance
    sole's outside ends the walk; the unpushed walk is the same to the last bit, so it
    never recovered."""
    from biped_pin.control import balance

    b = load_robot(name)
    monkeypatch.setattr(balance, "RECOVERY_ERROR", math.inf)
    for case in [c for c in PUSHES if c[0] == name and c in STANCE_SIDE]:
        assert walk(b, 8, controller="wbc", push=lateral_push(b, case)).verdict != "walks", case
    alone = walk(b, 8, controller="wbc")
    assert np.array_equal(alone.q, walks[name].q) and np.array_equal(alone.tau, walks[name].tau)


def test_a_push_in_the_last_double_support_that_slides_a_sole_ends_the_walk_there(talos):
    """-97.4 N (0.2 m/s) for 0.1 s at 7.6 s, in Talos's last double support, unloads the
    left sole, which leaves the floor, turns and comes down 7.5 mm from where it stood (15.5 mm
    by the walk's end when the double support was not judged). The walk slips at the first
    sample the sole presses the floor with a corner more than 5 mm from where it stood at its
    touchdown, measured here from the logged forces, placements and the sole's rectangle,
    and ends there."""
    log = walk(talos, 8, controller="wbc", push=(7.6, 7.7, (0.0, -0.2 * talos.mass / 0.1, 0.0)))
    assert log.verdict == "slips" and log.verdict_detail.startswith("left sole in double support"), log.verdict_line()
    entered = np.flatnonzero((log.phase == "ss-right")[:-1] & (log.phase == "ds")[1:])[-1] + 1
    landed = entered + int(np.argmax(log.sole_force[entered:, 1, 2] > 0))  # its touchdown
    T = log.sole_placement[landed:, 1]
    x0, x1, y0, y1 = rectangle(talos, "left")
    corners = np.array([[x, y] for x in (x0, x1) for y in (y0, y1)])  # [m] in the sole's frame
    at = T[:, None, :2, 3] + np.einsum("nab,kb->nka", T[:, :2, :2], corners)
    slid = np.linalg.norm(at - at[:1], axis=2).max(axis=1)
    pressing = log.sole_force[landed:, 1, 2] > 0
    first = landed + int(np.argmax(pressing & (slid > 0.005)))
    assert not np.all(pressing)  # it was in the air in between
    assert slid.max() > 0.005 and log.time[first] == log.verdict_time == log.time[-1]
    assert 7.6 < log.verdict_time and np.all(log.phase[landed:] == "ds")


_UNPUSHED: dict = {}


def unpushed_without_feedback(name):
    if name not in _UNPUSHED:
        _UNPUSHED[name] = walk(load_robot(name), 8, controller="wbc", k_dcm=0.0)
    return _UNPUSHED[name]


def test_the_landing_is_where_the_pendulum_s_dcm_will_be_with_the_cop_at_its_limit():
    """Integrating xi' = omega (xi - p) with the CoP p held at the ankle's limit gives the
    error at touchdown the adjuster lands on; within the limit the landing moves by the error
    itself; the reach and the inward limit bound it."""
    from biped_pin.control.step_adjust import StepAdjuster

    omega, room, T = 3.3, np.array([0.07, 0.035]), 0.3
    adj = StepAdjuster(omega, room, reach=(0.5, 0.5), inward=0.03)
    e0 = np.array([0.01, 0.06])
    xi, h = e0.copy(), 1e-5
    for _ in range(int(T / h)):
        xi = xi + h * omega * (xi - np.clip(xi, -room, room))  # the CoP as far as it goes
    assert np.allclose(adj.landing(e0, T, "left"), xi, rtol=1e-3)
    assert np.allclose(adj.landing(np.array([0.02, 0.01]), T, "left"), [0.02, 0.01])
    assert adj.landing(np.array([0.0, -0.06]), T, "left")[1] == pytest.approx(-0.03)  # the left sole, inwards
    assert adj.landing(np.array([0.0, -0.06]), T, "right")[1] < -0.03  # the right sole: outwards, not limited
    tight = StepAdjuster(omega, room, reach=(0.1, 0.2))
    assert np.all(np.abs(tight.landing(np.array([1.0, 1.0]), T, "left")) <= [0.1, 0.2])


def test_the_swing_target_moves_smoothly_from_liftoff_to_the_new_landing():
    """The shift starts where the sole stood and ends at the landing; its rate and
    acceleration are its derivatives in time (central differences)."""
    from biped_pin.control.step_adjust import StepAdjuster

    adj = StepAdjuster(3.3, np.array([0.07, 0.035]))
    adj.placed["left"] = np.array([0.0, -0.02])
    d, T = np.array([0.03, 0.08]), 0.6
    assert np.allclose(adj.swing_shift("left", d, 0.0, T)[0], [0.0, -0.02])
    assert np.allclose(adj.swing_shift("left", d, 1.0, T)[0], d)
    h = 1e-6
    for s in (0.2, 0.5, 0.9):
        p0, p1 = adj.swing_shift("left", d, s - h / T, T)[0], adj.swing_shift("left", d, s + h / T, T)[0]
        rate, acc = adj.swing_shift("left", d, s, T)[1:]
        assert np.allclose((p1 - p0) / (2 * h), rate, atol=1e-6)
        r0, r1 = adj.swing_shift("left", d, s - h / T, T)[1], adj.swing_shift("left", d, s + h / T, T)[1]
        assert np.allclose((r1 - r0) / (2 * h), acc, atol=1e-4)
    adj.touchdown("left", d)
    assert np.allclose(adj.offset, d) and np.allclose(adj.placed["left"], d)


@pytest.mark.parametrize("args, flag", [
    (["--robot", "talos_legs", "--controller", "ct", "--k-dcm", "1"], "--k-dcm"),  # without wbc
    (["--robot", "talos_legs", "--controller", "wbc", "--k-dcm", "-1"], "--k-dcm"),
    (["--robot", "talos_legs", "--controller", "wbc", "--plant", "constrained"], "--plant"),
    (["--controller", "wbc"], "--controller"),  # the thesis robot
])
def test_the_cli_refuses_wbc_where_it_cannot_run_in_one_line(tmp_path, args, flag):
    from tests.helpers import run_cli

    out = run_cli("walk", *args, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0], out.stderr
    assert not (tmp_path / "o").exists()


def test_the_cli_walks_wbc_at_the_robot_s_pace(tmp_path):
    from tests.helpers import run_cli

    out = run_cli("walk", "--robot", "talos_legs", "--controller", "wbc", "--steps", "2", "--out", str(tmp_path / "o"),
                  cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "whole-body QP + DCM (contact-3d plant)" in out.stdout and "verdict: walks" in out.stdout
    assert (tmp_path / "o" / "walk.npz").exists()


def test_the_sweep_and_the_api_take_wbc_and_refuse_it_where_it_cannot_run(talos):
    from biped_pin import expand

    samples = expand({"k_dcm": [0.0, 3.0]}, fixed={"robot": "talos_legs", "controller": "wbc"})
    assert [s["k_dcm"] for s in samples] == [0.0, 3.0]
    from biped_pin.study.sweep import run_sample

    row = run_sample(samples[1])  # 2 steps at the wbc gait (0.25 m steps), not computed torque's 0.1 m
    assert row["verdict"] == "walks" and row["distance_m"] > 0.4
    assert expand({"k_dcm": [1.0]}, fixed={"robot": "talos_legs"})[0]["controller"] == "wbc"  # the default law
    assert expand({}, fixed={"robot": "talos_legs", "plant": "constrained"})[0]["controller"] == "ct"
    with pytest.raises(InvalidParameter, match="wbc"):
        expand({"k_dcm": [1.0]}, fixed={"robot": "talos_legs", "controller": "ct"})
    with pytest.raises(InvalidParameter, match="thesis"):
        expand({"controller": ["wbc"]})
    with pytest.raises(InvalidParameter, match="contact-3d"):
        expand({"controller": ["wbc"]}, fixed={"robot": "g1", "plant": "constrained"})
    with pytest.raises(InvalidParameter, match="k_dcm"):
        walk(talos, 1, k_dcm=1.0, controller="ct")


@pytest.mark.parametrize("width", [0.08, -0.08])
def test_g1_side_steps_walk_under_wbc_and_ct_s_slow_plan_names_the_joint_it_needs(width):
    """4 side steps of 8 cm either way on MuJoCo's floor, at G1's wbc gait. Computed
    torque's slow gait sways the CoM over each stance foot, and the swing sole then needs
    an ankle roll past its 0.2618 rad limit: refused while planning, naming the joint."""
    import pinocchio as pin

    from biped_pin import UnreachableTarget
    from biped_pin.planners.footsteps import Footstep, side_steps

    b = load_robot("g1")
    m, d = b.model, b.model.createData()
    pin.framesForwardKinematics(m, d, b.q0)
    feet = {s: Footstep(s, *d.oMf[m.getFrameId(b.sole_frame(s))].translation[:2]) for s in ("right", "left")}
    steps = side_steps(feet["right"], feet["left"], 4, width)
    log = walk(b, len(steps) - 1, controller="wbc", footsteps=steps)
    assert log.verdict == "walks", log.verdict_line()
    moved = log.com[-1, 1] - log.com[0, 1]
    assert moved == pytest.approx(4 * width, abs=0.02)  # the CoM ends between the feet, 4 widths across [m]
    with pytest.raises(UnreachableTarget, match="ankle_roll_joint at its limit"):
        walk(b, len(steps) - 1, footsteps=steps, planner="mpc", controller="ct")


def test_wbc_refuses_the_stop_and_go_planner_and_double_supports_of_zero_where_they_cannot_be(tmp_path):
    """Found by a probe: wbc with the thesis planner bounced G1 off the floor (0.2 s) and
    failed Talos's IK; a floating robot's --ds-duration 0 failed after loading (exit 1);
    the thesis robot's documented default, 0, was refused by the CLI and the sweep."""
    from biped_pin import WalkGait, expand
    from tests.helpers import run_cli

    with pytest.raises(InvalidParameter, match="planner 'thesis'"):
        walk(load_robot("g1"), 1, controller="wbc", planner="thesis")
    with pytest.raises(InvalidParameter, match="LIPM planner"):
        expand({"planner": ["thesis"]}, fixed={"robot": "g1", "controller": "wbc"})
    with pytest.raises(InvalidParameter, match="needs double supports"):
        expand({"ds_duration": [0.0]}, fixed={"robot": "g1"})
    assert [s["ds_duration"] for s in expand({"ds_duration": [0.0, 0.2]})] == [0.0, 0.2]
    for args, flag in ((["--robot", "g1", "--controller", "wbc", "--planner", "thesis"], "--planner"),
                       (["--robot", "talos_legs", "--ds-duration", "0"], "--ds-duration")):
        out = run_cli("walk", *args, "--out", str(tmp_path / "o"), cwd=tmp_path)
        assert out.returncode == 2 and flag in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
    out = run_cli("walk", "--ds-duration", "0", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path / "t"),
                  cwd=tmp_path)
    assert out.returncode == 0 and "minimum sagittal ZMP margin" in out.stdout, out.stderr
    from biped_pin import Criteria

    zero = walk(load_robot(), 1, WalkGait(ds_duration=0.0), criteria=Criteria(plane="sagittal"))
    assert zero.walks and zero.time[-1] == pytest.approx(4.0) and "ds" not in set(zero.phase)


def test_each_footstep_can_set_its_own_single_and_double_support():
    """Per-step timing: the second footstep swings in 0.8 s and its double support lasts
    0.3 s, the others keep G1's wbc gait (0.5 s, 0.1 s; its last double support 0.6 s); the plan's phases have those
    durations and the walk on MuJoCo's floor goes on; a timing that is not a whole number
    of 0.01 s plan steps, or not > 0, is refused before any work."""
    import pinocchio as pin

    from biped_pin import plan
    from biped_pin.planners.footsteps import Footstep, straight

    b = load_robot("g1")
    m, d = b.model, b.model.createData()
    pin.framesForwardKinematics(m, d, b.q0)
    feet = {s: Footstep(s, *d.oMf[m.getFrameId(b.sole_frame(s))].translation[:2]) for s in ("right", "left")}
    steps = straight(feet["right"], feet["left"], 3, 0.2)
    steps[1] = Footstep(steps[1].side, steps[1].x, steps[1].y, steps[1].yaw, duration=0.8, ds_duration=0.3)
    g = default_gait(b, "wbc")
    phases, _ = plan(b, 3, g, planner="mpc", footsteps=steps)
    spans = [round(float(p.reference.time[-1] - p.reference.time[0]) + 0.01, 6) for p in phases]
    assert [p.phase[:2] for p in phases] == ["ds", "ss", "ds", "ss", "ds", "ss", "ds", "ss", "ds"]
    assert spans == pytest.approx([0.5, 0.5, 0.1, 0.8, 0.3, 0.5, 0.1, 0.5, g.last_ds])
    log = walk(b, 3, g, controller="wbc", footsteps=steps)
    assert log.verdict == "walks", log.verdict_line()
    assert log.time[-1] == pytest.approx(sum(spans), abs=0.02)
    with pytest.raises(InvalidParameter, match="footstep 1 duration = 0.805 s"):
        bad = list(steps)
        bad[1] = Footstep(steps[1].side, steps[1].x, steps[1].y, duration=0.805)
        walk(b, 3, g, controller="wbc", footsteps=bad)
    with pytest.raises(InvalidParameter, match="ds_duration"):
        Footstep("left", 0.0, 0.0, ds_duration=0.0)


def test_a_floating_robot_s_default_law_is_the_balanced_one_on_the_floor_and_ct_where_the_soles_are_held(talos):
    """Nothing said, a floating robot walks under the whole-body QP on MuJoCo's floor at its
    pace; in the plants that hold the soles its law is computed torque, as before."""
    from biped_pin import default_controller
    from biped_pin.sim.held import ConstrainedPlant

    assert default_controller("welded") == default_controller("welded", "contact-planar") == "ct"
    assert default_controller("floating") == default_controller("floating", "contact-3d") == "wbc"
    for plant in ("constrained", "ideal", ConstrainedPlant()):
        assert default_controller("floating", plant) == "ct"
    from biped_pin import plan

    phases, _ = plan(talos, 1)  # what walk(talos, 1) walks: 0.5 + 0.6 + 0.2 + 0.6 + 0.5 s, 10 ms samples
    assert phases[-1].start + phases[-1].reference.time[-1] == pytest.approx(2.4 - 0.01, abs=1e-9)
    log = walk(talos, 1)
    assert (log.plant, log.controller, log.verdict) == ("contact-3d", "whole-body QP + DCM", "walks")
    assert log.covered()[1] > 0.2  # one step of 0.25 m carries the CoM more than 0.2 m [m]
    assert walk(talos, 1, plant="ideal").controller == "computed torque"


def test_a_landed_sole_above_the_floor_is_sent_down_and_its_force_ramps_up_and_down(talos):
    """The plan lands the left sole while it is still 1 mm up (or 0.02 mm: no corner of it
    touches): the QP keeps it a swing sole sent down, until LATE_LIMIT into the double
    support. Then on the floor its normal force is bounded by the ramp from zero; at the end
    of a double support the leaving sole's is bounded by the ramp to zero (the QP's
    wrenches)."""
    import pinocchio as pin

    from biped_pin.control.balance import FORCE_RAMP, LANDING_SPEED, LATE_LIMIT, TOUCH_HEIGHT, BalancedWholeBody

    m, d = talos.model, talos.model.createData()
    q0, zero = talos.q0.copy(), np.zeros(m.nv)
    pin.framesForwardKinematics(m, d, q0)
    q0[2] -= d.oMf[m.getFrameId(talos.sole_frame("left"))].translation[2]  # the higher sole on the floor, z = 0
    pin.framesForwardKinematics(m, d, q0)
    assert all(-4e-4 < d.oMf[m.getFrameId(talos.sole_frame(s))].translation[2] < 1e-9 for s in ("right", "left"))
    law = BalancedWholeBody(talos, m, 0.57)
    weight = law.weight
    hold = (q0, zero, zero)

    def fz(side):
        k = law.last.sides.index(side)
        return law.last.wrench[6 * k + 2]

    law.clock = (1.0, 0.5, 1.1)
    law.torque(q0, zero, *hold, ("right",))  # the left sole swings
    up = q0.copy()
    up[2] += 1e-3  # the whole robot 1 mm up: the left sole above the floor, the right still held
    law.clock = (1.1, 1.1, 1.3)
    law.torque(up, zero, *hold, ("right", "left"))
    assert law.last.sides == ("right",) and 1e-3 > TOUCH_HEIGHT and LANDING_SPEED > 0
    near = q0.copy()
    near[2] += 2e-5  # 0.02 mm up, flat: no corner touches yet (its frame within 0.05 mm was taken as touching)
    law.clock = (1.1 + LATE_LIMIT / 2, 1.1, 1.3)
    law.torque(near, zero, *hold, ("right", "left"))
    assert law.last.sides == ("right",) and TOUCH_HEIGHT < 2e-5
    law.clock = (1.1 + LATE_LIMIT, 1.1, 1.3)
    law.torque(up, zero, *hold, ("right", "left"))  # still up, but it has waited long enough: taken as touching
    assert law.last.sides == ("right", "left") and abs(fz("left")) <= 1e-6 * weight
    law.clock = (1.1 + LATE_LIMIT + FORCE_RAMP / 4, 1.1, 1.3)
    law.torque(q0, zero, *hold, ("right", "left"))
    assert fz("left") <= weight / 4 + 1e-6 * weight and fz("right") >= 0.7 * weight
    law.lifting = "right"
    law.clock = (1.3 - FORCE_RAMP / 10, 1.1, 1.3)
    law.torque(q0, zero, *hold, ("right", "left"))
    assert fz("right") <= weight / 10 + 1e-6 * weight and fz("left") >= 0.85 * weight


def test_a_swing_sole_lands_inward_at_most_to_a_clearance_from_its_stance_sole():
    """Soles 0.17 m apart, 0.13 m wide (Talos's): 0.03 m inward leaves 0.01 m between
    them; far apart the limit is INWARD; soles closer than their width plus the clearance
    do not move inward at all. Talos's and G1's laws take it from their standing postures."""
    from biped_pin.control.balance import BalancedWholeBody
    from biped_pin.control.step_adjust import CLEARANCE, INWARD, inward_limit

    assert inward_limit(0.17, 0.13) == pytest.approx(0.17 - 0.13 - CLEARANCE)
    assert inward_limit(0.5, 0.1) == INWARD
    assert inward_limit(0.12, 0.13) == 0.0
    for name in ("talos_legs", "g1"):
        b = load_robot(name)
        law = BalancedWholeBody(b, b.model, height=0.8)
        right, left = (b.support_polygon(s) for s in ("right", "left"))
        d = b.model.createData()
        pin.framesForwardKinematics(b.model, d, b.q0)
        gap = abs(d.oMf[law.qp.fid["left"]].translation[1] - d.oMf[law.qp.fid["right"]].translation[1])
        width = max(np.ptp(right[:, 1]), np.ptp(left[:, 1]))
        assert law.adjuster.inward == pytest.approx(min(INWARD, gap - width - CLEARANCE), abs=1e-6)  # base yaw [m]
