"""The MuJoCo contact plant against physics, against Pinocchio, and its verdicts."""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

mujoco = pytest.importorskip("mujoco")

from biped_pin import InvalidParameter, load_robot, walk  # noqa: E402
from biped_pin.control.gains import thesis_controllers  # noqa: E402
from biped_pin.gait.record import build_log  # noqa: E402
from biped_pin.gait.verdict import Criteria  # noqa: E402
from biped_pin.sim.contact import ContactPlant  # noqa: E402
from biped_pin.sim.motor import MotorBank  # noqa: E402
from biped_pin.sim.plant import PlannedPhase  # noqa: E402
from biped_pin.sim.welded import JointTrajectory  # noqa: E402


@pytest.fixture(scope="module")
def thesis():
    return load_robot()


def stand(robot, plant: ContactPlant, seconds: float, law: str = "pdg"):
    """Hold (4.15) for ``seconds`` [s] under the law, in ``plant``; the log with its verdict."""
    n = int(round(seconds / 1e-3)) + 1
    t = np.arange(n) * 1e-3
    Q = np.repeat(robot.q0[None], n, axis=0)
    ref = JointTrajectory(t, Q, np.zeros_like(Q), np.zeros_like(Q))
    phase = PlannedPhase(1, "ss-right", "first", 0.0, ref, np.zeros((n, 3)))
    run = plant.run(robot, [phase], thesis_controllers(robot)[law], None, 1e-3)
    return build_log(robot, [phase], run, law, plant.name, [], Criteria(), contact=True)


@pytest.mark.parametrize("mode", ["planar", "3d"])
def test_same_rigid_bodies_as_pinocchio(thesis, mode):
    """Mass matrix and bias forces of the joints agree with Pinocchio's (the root held still):
    1e-9 is the inertia MuJoCo needs added to the thesis's point-mass torso."""
    model, data, _ = ContactPlant(mode).build(thesis, MotorBank(), 1e-3)
    model.dof_armature[:] = 0.0
    nr = model.nq - 7
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, v = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
        data.qpos[:] = 0.0
        if mode == "3d":
            data.qpos[3] = 1.0
        data.qpos[nr:], data.qvel[:] = q, 0.0
        data.qvel[model.nv - 7:] = v
        mujoco.mj_forward(model, data)
        M = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, M)
        H = pin.crba(thesis.model, thesis.model.createData(), q)
        H = np.triu(H) + np.triu(H, 1).T
        np.testing.assert_allclose(M[-7:, -7:], H, atol=2e-9)
        b = pin.rnea(thesis.model, thesis.model.createData(), q, v, np.zeros(7))
        np.testing.assert_allclose(data.qfrc_bias[-7:], b, atol=1e-11)
    assert model.body_mass.sum() == pytest.approx(16.5, abs=1e-12)


@pytest.mark.parametrize("mode", ["planar", "3d"])
def test_standing_in_4_15_stands_for_5_s(thesis, mode):
    log = stand(thesis, ContactPlant(mode), 5.0)
    assert log.verdict == "walks", log.verdict_line()
    soles = log.sole_placement[:, :, :3, 3]
    assert np.abs(soles - soles[0]).max() < 5e-4  # [m] neither sole moves
    assert np.all(log.sole_force[:, :, 2].sum(axis=1) > 0)
    np.testing.assert_allclose(log.ground_force[-1, 2], 16.5 * 9.8, rtol=1e-3)  # at rest: the weight


def test_pushed_forward_it_tips_over_the_toes(thesis):
    log = stand(thesis, ContactPlant("planar", push=(0.5, 1.0, (120.0, 0.0, 0.0))), 2.0)
    assert log.verdict == "tips" and "toe" in log.verdict_detail, log.verdict_line()
    assert 0.5 < log.verdict_time < 1.5


def test_pushed_outwards_it_tips_over_the_outer_edge_in_3d(thesis):
    log = stand(thesis, ContactPlant("3d", push=(0.5, 1.0, (0.0, -150.0, 0.0))), 2.0)
    assert log.verdict == "tips" and "right sole, outer edge" in log.verdict_detail, log.verdict_line()


def test_on_ice_the_stance_foot_slips(thesis):
    log = stand(thesis, ContactPlant("planar", friction=0.05, push=(0.5, 1.0, (25.0, 0.0, 0.0))), 1.5)
    assert log.verdict == "slips", log.verdict_line()


def test_a_dropped_robot_only_loses_energy(thesis):
    model, data, _ = ContactPlant("3d").build(thesis, MotorBank(), 1e-3)
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data.qpos[:3], data.qpos[3], data.qpos[7:] = (0.0, 0.0, 0.05), 1.0, thesis.q0
    mujoco.mj_forward(model, data)
    energy = []
    for _ in range(4000):  # 1 s, motors unpowered: only the joints' damping and the floor act
        mujoco.mj_step(model, data)
        energy.append(data.energy.sum())
    e = np.array(energy)
    assert e[-1] < e[0] - 1.0  # the impact and the damping took energy out
    assert np.diff(e).max() < 1e-3 * abs(e[0])  # and none came in (the soft contact's own spring: below 0.1 %)


def test_planar_contact_agrees_with_the_welded_plant_while_the_stance_sole_is_flat(thesis):
    """The first single support under PD + gravity, only the stance sole touching (the
    welded plant lets the swing foot pass the floor). The contact plant starts with the
    swing sole flat (q5..q7 up to 2.4 mrad from (4.15) as printed), which the law has
    corrected after 0.1 s; from then on, measured: joints within 1.6e-4 rad, the contact's
    centre of pressure within 3 mm of Pinocchio's ZMP: the rest is the floor's compliance
    (MuJoCo's soft contact, a 4 ms time constant) and the 0.5 s of standing it starts from."""
    welded = walk(thesis, 1, controller="pdg", criteria=Criteria(plane="sagittal"))
    contact = walk(thesis, 1, controller="pdg", plant=ContactPlant("planar", touching=("right",)),
                   criteria=Criteria(plane="sagittal"))
    first = (welded.phase == "ss-right") & (welded.time >= 0.1)
    first[2000:] = False
    first = first[:contact.time.size]
    assert contact.time.size > 2000, contact.verdict_line()
    assert np.abs(contact.q[first] - welded.q[:first.size][first]).max() < 5e-4
    assert np.abs(contact.zmp[first, 0] - welded.zmp[:first.size][first, 0]).max() < 5e-3
    assert np.abs(contact.sole_placement[first, 0, 2, 3]).max() < 1e-3  # the stance sole stays on the floor


def test_the_thesis_walk_in_each_contact_plant(thesis):
    """docs/contact.md's table: in the sagittal plane PD + gravity walks two steps; in
    3-D the robot tips over the stance sole's inner edge early in the first step."""
    planar = walk(thesis, 2, controller="pdg", plant="contact-planar")
    assert planar.walks, planar.verdict_line()
    spatial = walk(thesis, 1, controller="pdg", plant="contact-3d")
    assert spatial.verdict == "tips" and "right sole, inner edge" in spatial.verdict_detail
    assert spatial.verdict_time < 1.0


def test_computed_torque_walks_on_the_floor_from_a_loaded_start(thesis, tmp_path, monkeypatch):
    """The thesis's computed torque (100 rad/s) walks its 4 steps on MuJoCo's floor when the
    robot starts loaded: both soles flat, pressed to the depth at which the floor carries
    it. The walk's first sample has both soles pressing and the floor carrying the robot's
    weight; MuJoCo writes no MUJOCO_LOG.TXT where the user runs."""
    monkeypatch.chdir(tmp_path)
    log = walk(thesis, 4, controller="ct", plant="contact-planar", criteria=Criteria(plane="sagittal"))
    assert log.walks, log.verdict_line()
    assert np.abs(log.tracking_error()).max() < 5e-3
    weight = thesis.mass * 9.81
    assert (log.sole_force[0, :, 2] > 0.02 * weight).all()
    assert log.ground_force[0, 2] == pytest.approx(weight, rel=0.02)
    assert list(tmp_path.iterdir()) == []


def test_from_soles_that_just_touch_computed_torque_fails_at_once(thesis):
    """The same law from (4.15) as printed with the soles just touching: they carry nothing
    while the law holds the robot's weight, the foot rocks and the walk is lost within
    milliseconds (diverged, or the first sign of it)."""
    log = walk(thesis, 1, controller="ct", plant=ContactPlant("planar", loaded=False), criteria=Criteria(plane="sagittal"))
    assert not log.walks and log.verdict_time < 0.05, log.verdict_line()


def test_at_an_instantaneous_change_of_base_the_new_stance_foot_is_not_loaded_yet(thesis):
    """PD in the sagittal contact plant: the thesis changes the base at once, but the
    weight has not moved onto the foot that just landed: its normal force reaches zero."""
    log = walk(thesis, 2, controller="pd", plant="contact-planar")
    assert log.verdict == "lifts" and "left sole" in log.verdict_detail, log.verdict_line()
    assert 2.0 < log.verdict_time < 2.2


def test_with_a_double_support_at_each_change_of_base_every_law_walks_in_contact_planar(thesis):
    """The thesis robot with its changes of base followed by a 0.2 s double support (the
    next step's first posture, both soles on the floor, reached from the landing posture):
    computed torque, PD, PD + gravity and PID walk 2 steps on MuJoCo's sagittal floor. PD
    and PID lift without one (above, and docs/contact.md); without the landing blend PD
    lifts its new stance sole early in the next step (measured at 2.276 s)."""
    from biped_pin import WalkGait

    crit = Criteria(plane="sagittal")
    for law in ("ct", "pd", "pdg", "pid"):
        log = walk(thesis, 2, WalkGait(ds_duration=0.2), controller=law, plant="contact-planar", criteria=crit)
        assert log.verdict == "walks", (law, log.verdict_line())
        assert log.covered()[0] == 2 and log.time[-1] == pytest.approx(3 * 2.0 + 2 * 0.2, abs=2e-3)
    pid = walk(thesis, 2, controller="pid", plant="contact-planar", criteria=crit)
    assert pid.verdict == "lifts" and 2.0 < pid.verdict_time < 2.2, pid.verdict_line()


def test_the_landing_blend_goes_from_the_landing_to_the_plan_with_its_rates():
    """At the double support's start the reference is the landing posture, at its end the
    plan's, at rest relative to it at both ends; its rates are its differences."""
    from biped_pin.control.base import JointReference
    from biped_pin.sim.contact import landing_blend

    rng = np.random.default_rng(3)
    plan = JointReference(rng.normal(size=7), rng.normal(size=7), rng.normal(size=7))
    landed, T, h = rng.normal(size=7) * 0.01, 0.2, 1e-6
    start, end = landing_blend(plan, landed, 0.0, T), landing_blend(plan, landed, T, T)
    np.testing.assert_allclose(start.q, plan.q + landed, rtol=0, atol=1e-15)
    np.testing.assert_allclose(end.q, plan.q, rtol=0, atol=1e-15)
    for r in (start, end):
        np.testing.assert_allclose((r.qd, r.qdd), (plan.qd, plan.qdd), rtol=0, atol=1e-15)
    for t in (0.03, 0.1, 0.17):
        a, b = landing_blend(plan, landed, t - h, T), landing_blend(plan, landed, t + h, T)
        mid = landing_blend(plan, landed, t, T)
        np.testing.assert_allclose(mid.qd - plan.qd, (b.q - a.q) / (2 * h), rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(mid.qdd - plan.qdd, (b.qd - a.qd) / (2 * h), rtol=1e-6, atol=1e-7)


def test_tipping_allowed_to_go_on_it_ends_when_the_sole_lifts(thesis):
    """With the tilt limit lifted, the 3-D robot tipping sideways rolls its stance sole
    past the default tilt limit, then lifts it off the floor: the verdict, and the log
    ends there (nothing after a failure is the walk)."""
    log = walk(thesis, 1, controller="pdg", plant="contact-3d", criteria=Criteria(tilt=3.0))
    assert log.verdict == "lifts", log.verdict_line()
    assert log.time[-1] == log.verdict_time
    assert log.sole_tilt().max() > Criteria().tilt


def test_a_torso_out_of_its_band_is_a_fall(thesis):
    """The falls check on a constructed log: the torso point dropped by 60 % from t = 1 s."""
    from biped_pin.gait.verdict import judge

    log = walk(thesis, 1, criteria=Criteria(plane="sagittal"))
    assert log.walks
    lms = log.landmarks.copy()
    i = list(log.landmark_names).index("torso_point")
    lms[log.time >= 1.0, i, 2] *= 0.4
    v = judge(replace(log, landmarks=lms), Criteria(plane="sagittal"), contact=False)
    assert v.kind == "falls" and v.time == pytest.approx(1.0)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_left_distribution_is_the_left_stance_models_body(thesis, seed):
    """MuJoCo's whole-body CoM at a posture, with ``distribution="left"``, is where the
    thesis's model with the left leg in support puts it (the swapped configuration,
    (2.39)-(2.40), mirrored), and with ``"right"`` where the right-stance model does;
    the two differ by the swap's CoM shift (section 2.5's two CoG placements)."""
    from biped_pin.kinematics.change_of_base import RIGHT_STANCE_AT_ORIGIN, com_shift_at_swap, swap_support
    from biped_pin.kinematics.forward import com_position

    rng = np.random.default_rng(seed)
    q = thesis.q0 + rng.uniform(-0.3, 0.3, 7)
    q2, s2 = swap_support(thesis, q, RIGHT_STANCE_AT_ORIGIN)
    expected = {"right": com_position(thesis, q), "left": s2.to_world(com_position(thesis, q2))}
    for dist, com in expected.items():
        model, data, _ = ContactPlant("3d", distribution=dist).build(thesis, MotorBank(), 1e-3)
        data.qpos[:] = 0.0
        data.qpos[3] = 1.0
        data.qpos[7:] = q
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.subtree_com[model.body("base").id], com, atol=1e-12)
    shift, _ = com_shift_at_swap(thesis, q, RIGHT_STANCE_AT_ORIGIN)
    assert np.linalg.norm(shift) > 1e-4  # the two bodies are different robots
    np.testing.assert_allclose(expected["left"] - expected["right"], shift, atol=1e-12)


def test_the_thesis_double_support_holds_the_next_step_s_posture_in_its_frame(thesis):
    """plan(): after each change of base a 'ds' phase of ds_duration, in the next stance's
    frame, holding that step's first posture at rest; the steps themselves unchanged, later
    by the double supports before them; the welded plant re-bases once per change (the
    double support and the step after it share the stance, so the state runs on)."""
    from biped_pin import WalkGait, plan

    base, _ = plan(thesis, 2)
    phases, transitions = plan(thesis, 2, WalkGait(ds_duration=0.2))
    assert [p.phase for p in phases] == ["ss-right", "ds", "ss-left", "ds", "ss-right"]
    assert [p.frame_leg for p in phases] == ["right", "left", "left", "right", "right"]
    assert [p.start for p in phases] == pytest.approx([0.0, 2.0, 2.2, 4.2, 4.4])
    for i in (1, 3):
        ds, nxt = phases[i].reference, phases[i + 1].reference
        assert np.all(ds.q == nxt.q[0]) and not ds.qd.any() and not ds.qdd.any()
    for a, b in zip([p for p in phases if p.phase != "ds"], base):
        np.testing.assert_array_equal(a.reference.q, b.reference.q)
    starts = [t for t, _, new in transitions if new in (3, 4, 6, 7)]  # each later step's state begins
    assert starts == pytest.approx([2.2, 4.4])
    log = walk(thesis, 2, WalkGait(ds_duration=0.2), controller="ct", criteria=Criteria(plane="sagittal"))
    assert log.verdict == "walks", log.verdict_line()
    assert list(np.unique(log.mirrored[log.phase == "ds"])) == [False, True]
    with pytest.raises(InvalidParameter, match="standing on both feet"):
        plan(thesis, 2, WalkGait(ds_duration=0.2, first_ds=0.5))


@pytest.fixture(scope="module")
def with_double_support(thesis):
    """One step of the thesis robot with a 0.2 s double support at its change of base, in
    the planar contact plant (it walks: tests/test_gait_interface.py)."""
    from biped_pin import default_gait

    log = walk(thesis, 1, replace(default_gait(thesis), ds_duration=0.2), plant="contact-planar")
    assert log.verdict == "walks" and "ds" in log.phase, log.verdict_line()
    return log


def moved(log, leg: str, at, shift=(0.0, 0.0, 0.0), roll: float = 0.0):
    """The log with ``leg``'s sole moved by ``shift`` [m] and rolled by ``roll`` [rad] at the
    samples ``at`` (a mask)."""
    T = log.sole_placement.copy()
    j = ("right", "left").index(leg)
    T[at, j, :3, 3] += shift
    T[at, j, :3, :3] = T[at, j, :3, :3] @ pin.rpy.rpyToMatrix(roll, 0.0, 0.0)
    return replace(log, sole_placement=T)


def test_a_sole_that_slides_in_double_support_slips_there(with_double_support):
    """A standing sole is judged from touchdown to lift-off: moved 6 mm from the double
    support's 50th sample on, the landed left sole slips at that sample, named as in double
    support; 3 mm in the double support and 3 more in its own single support add up to a
    slip too (measured from where it landed, not from where its single support began)."""
    from biped_pin.gait.verdict import judge

    log = with_double_support
    ds = np.flatnonzero(log.phase == "ds")
    k = ds[50]
    v = judge(moved(log, "left", np.arange(log.time.size) >= k, (0.006, 0.0, 0.0)), Criteria(), contact=True)
    assert (v.kind, v.time) == ("slips", log.time[k]), v
    assert "left sole in double support slid 6.0 mm" in v.detail
    after = ds[-1] + 10  # 10 samples into the left sole's single support
    assert log.phase[after] == "ss-left"
    i = np.arange(log.time.size)
    steps = np.where(i >= k, 0.003, 0.0) + np.where(i >= after, 0.003, 0.0)  # [m]
    T = log.sole_placement.copy()
    T[:, 1, 0, 3] += steps
    v = judge(replace(log, sole_placement=T), Criteria(), contact=True)
    assert (v.kind, v.time) == ("slips", log.time[after]), v
    assert "left sole slid 6.0 mm" in v.detail


def test_a_sole_that_turns_in_place_slips_at_its_corners(thesis, with_double_support):
    """Turned 0.1 rad about its own vertical axis from the double support's 50th sample, the
    left sole's frame stays put and its corners move by 0.1 rad times their distance from it
    (about 10 mm at the thesis sole's toe): it slips there, with the polygons; without
    them only the frame is watched."""
    from biped_pin.gait.verdict import judge

    log = with_double_support
    soles = (thesis.support_polygon("right"), thesis.support_polygon("left"))
    ds = np.flatnonzero(log.phase == "ds")
    T = log.sole_placement.copy()
    on = (np.arange(log.time.size) >= ds[50]) & (log.phase != "ss-right")
    T[on, 1, :3, :3] = T[on, 1, :3, :3] @ pin.rpy.rpyToMatrix(0.0, 0.0, 0.1)
    turned = replace(log, sole_placement=T)
    reach = np.linalg.norm(soles[1], axis=1).max()  # [m] the farthest corner from the frame
    assert 2 * reach * np.sin(0.05) > 0.005  # its chord: more than the slip distance
    v = judge(turned, Criteria(), contact=True, soles=soles)
    assert (v.kind, v.time) == ("slips", log.time[ds[50]]), v
    assert v.detail == f"left sole in double support slid {2 * reach * np.sin(0.05) * 1e3:.1f} mm"
    assert judge(turned, Criteria(), contact=True).kind == "walks"


def test_a_sole_that_tilts_in_double_support_tips_there_and_one_that_lands_tilted_scuffs(with_double_support):
    """Rolled 0.06 rad (past the 0.05 rad tilt) from the double support's 50th sample, the
    right sole, about to leave, tips there; the left sole rolled 0.03 rad (past the 0.02 rad
    landing tilt) at its touchdown only, the double support's first sample, scuffs there."""
    from biped_pin.gait.verdict import judge

    log = with_double_support
    ds = np.flatnonzero(log.phase == "ds")
    v = judge(moved(log, "right", np.arange(log.time.size) >= ds[50], roll=0.06), Criteria(), contact=True)
    assert (v.kind, v.time) == ("tips", log.time[ds[50]]), v
    assert v.detail.startswith("right sole in double support, ") and "tilted 0.060 rad" in v.detail
    v = judge(moved(log, "left", np.arange(log.time.size) == ds[0], roll=0.03), Criteria(), contact=True)
    assert (v.kind, v.time) == ("scuffs", log.time[ds[0]]), v
    assert "left foot landed tilted 0.030 rad" in v.detail


def test_a_sole_that_rises_off_the_floor_in_double_support_lifts_there(thesis, with_double_support):
    """Raised 6 mm, flat, from the double support's 50th sample, the right sole lifts there
    (its force is not looked at: the other sole may carry the weight). Tilted instead by
    0.04 rad about its toe edge (within the tilt limit; its centre rises, its toe stays
    down) it has not left the floor; nor has a landing sole that touches down 3 mm high and
    settles onto the floor over 10 ms: the rise is the lowest corner's, from the lowest it
    stood since its touchdown."""
    from biped_pin.gait.verdict import judge

    log = with_double_support
    soles = (thesis.support_polygon("right"), thesis.support_polygon("left"))
    ds = np.flatnonzero(log.phase == "ds")
    after = np.arange(log.time.size) >= ds[50]
    v = judge(moved(log, "right", after, (0.0, 0.0, 0.006)), Criteria(), contact=True, soles=soles)
    assert (v.kind, v.time) == ("lifts", log.time[ds[50]]), v
    assert v.detail == "right sole in double support rose 6.0 mm off the floor"
    assert judge(moved(log, "right", after, (0.0, 0.0, 0.006)), Criteria(), contact=True).kind == "walks"  # no soles
    toe = soles[0][:, 0].max()  # [m] the toe edge's x in the sole frame
    pitch = 0.04  # [rad] heel up about the toe edge: the centre rises toe * sin(pitch)
    T = log.sole_placement.copy()
    on = after & (log.phase == "ds")
    R = T[on, 0, :3, :3] @ pin.rpy.rpyToMatrix(0.0, pitch, 0.0)
    T[on, 0, :3, 3] += T[on, 0, :3, 0] * toe - R @ [toe, 0.0, 0.0]  # the toe edge's centre kept where it was
    T[on, 0, :3, :3] = R
    assert T[on, 0, 2, 3].min() > 0.002  # the centre is up [m]
    assert judge(replace(log, sole_placement=T), Criteria(), contact=True, soles=soles).kind == "walks"
    T = log.sole_placement.copy()
    T[ds[:11], 1, 2, 3] += np.linspace(0.003, 0.0, 11)  # [m] the left sole settling after its touchdown
    assert judge(replace(log, sole_placement=T), Criteria(), contact=True, soles=soles).kind == "walks"
    T[ds[50]:ds[-1] + 1, 1, 2, 3] += 0.0055  # then 5.5 mm up off the floor: 2.5 mm above its touchdown [m]
    v = judge(replace(log, sole_placement=T), Criteria(), contact=True, soles=soles)
    assert (v.kind, v.time) == ("lifts", log.time[ds[50]]), v


def test_a_sole_is_judged_from_its_real_touchdown_not_the_planned_one(thesis, with_double_support):
    """A landing that comes 20 ms late (the left sole without a normal force for the double
    support's first 20 samples, still moving 6 mm sideways in the air) is no slip; the same
    sole moved 6 mm after its touchdown is. Tilted 30 mrad at that touchdown (flat at the
    planned one) it landed tilted, there."""
    from biped_pin.gait.verdict import judge

    log = with_double_support
    soles = (thesis.support_polygon("right"), thesis.support_polygon("left"))
    ds = np.flatnonzero(log.phase == "ds")
    F = log.sole_force.copy()
    F[ds[:20], 1] = 0.0  # [N] not yet on the floor
    T = log.sole_placement.copy()
    T[ds[:20], 1, 1, 3] += np.linspace(0.006, 0.0003, 20)  # [m] coming in sideways
    late = replace(log, sole_force=F, sole_placement=T)
    assert judge(late, Criteria(), contact=True, soles=soles).kind == "walks"
    v = judge(moved(late, "left", np.arange(log.time.size) >= ds[40], (0.0, 0.006, 0.0)), Criteria(), contact=True,
              soles=soles)
    assert (v.kind, v.time) == ("slips", log.time[ds[40]]), v
    v = judge(moved(late, "left", np.arange(log.time.size) == ds[20], roll=0.03), Criteria(), contact=True, soles=soles)
    assert (v.kind, v.time) == ("scuffs", log.time[ds[20]]) and "left foot landed tilted 0.030 rad" in v.detail, v


def test_a_sole_in_the_air_is_not_judged_until_it_presses_again(thesis, with_double_support):
    """The landed left sole leaves the floor at the double support's 50th sample for 30 ms
    (no force, 0.5 mm up) and turns 0.1 rad there: no slip while it is in the air; pressing
    again, turned, it slips at that sample. A bounce that lands 30 mrad tilted scuffs at
    its second landing."""
    from biped_pin.gait.verdict import judge

    log = with_double_support
    soles = (thesis.support_polygon("right"), thesis.support_polygon("left"))
    ds = np.flatnonzero(log.phase == "ds")
    air = np.arange(ds[50], ds[80])
    F, T = log.sole_force.copy(), log.sole_placement.copy()
    F[air, 1] = 0.0
    T[air, 1, 2, 3] += 0.0005  # [m]
    after = (np.arange(log.time.size) >= ds[50]) & (log.phase != "ss-right")
    T[after, 1, :3, :3] = T[after, 1, :3, :3] @ pin.rpy.rpyToMatrix(0.0, 0.0, 0.1)
    v = judge(replace(log, sole_force=F, sole_placement=T), Criteria(), contact=True, soles=soles)
    assert (v.kind, v.time) == ("slips", log.time[ds[80]]), v
    F, T = log.sole_force.copy(), log.sole_placement.copy()
    F[air, 1] = 0.0
    T[ds[80], 1, :3, :3] = T[ds[80], 1, :3, :3] @ pin.rpy.rpyToMatrix(0.03, 0.0, 0.0)
    v = judge(replace(log, sole_force=F, sole_placement=T), Criteria(), contact=True, soles=soles)
    assert (v.kind, v.time) == ("scuffs", log.time[ds[80]]) and "left foot landed tilted 0.030 rad" in v.detail, v


def test_a_standing_sole_that_rolls_has_not_landed_and_a_late_landing_is_allowed_its_time(thesis):
    """The thesis walk (no double support): its right sole, standing from the start, rolled
    25 mrad from 0.2 s (within the tilt limit) has not landed tilted. The left sole landing
    20 ms after its single support began (no force yet; the total carried) walks; 60 ms
    late, past Criteria.late_landing (50 ms), it lifts at that allowance's end."""
    from biped_pin.gait.verdict import judge

    log = walk(thesis, 1, plant="contact-planar")
    assert log.verdict == "walks", log.verdict_line()
    soles = (thesis.support_polygon("right"), thesis.support_polygon("left"))
    T = log.sole_placement.copy()
    on = (log.time >= 0.2) & (log.phase == "ss-right")
    T[on, 0, :3, :3] = T[on, 0, :3, :3] @ pin.rpy.rpyToMatrix(0.025, 0.0, 0.0)
    assert judge(replace(log, sole_placement=T), Criteria(), contact=True, soles=soles).kind == "walks"
    k = int(np.argmax(log.phase == "ss-left"))  # the left sole's single support begins
    for late, kind in ((20, "walks"), (60, "lifts")):
        F = log.sole_force.copy()
        F[k:k + late, 1] = 0.0  # [N]
        v = judge(replace(log, sole_force=F), Criteria(), contact=True, soles=soles)
        assert v.kind == kind, (late, v)
    assert v.time == pytest.approx(log.time[k] + 0.051) and v.detail == "left sole, normal force 0.0 N"
