"""The change of support (2.39)-(2.40)."""

import numpy as np
import pinocchio as pin
import pytest

from biped_pin.kinematics.change_of_base import RIGHT_STANCE_AT_ORIGIN, Stance, com_shift_at_swap, landmarks, swap_support


@pytest.fixture
def poses():
    rng = np.random.default_rng(11)
    out = []
    for _ in range(50):
        q = rng.uniform(-1.0, 1.0, 7)
        placement = pin.SE3(pin.utils.rotate("z", rng.uniform(-3, 3)) @ pin.utils.rotate("y", rng.uniform(-0.3, 0.3)),
                            rng.uniform(-2, 2, 3))
        out.append((q, Stance(placement, "right" if rng.uniform() < 0.5 else "left")))
    return out


def test_every_landmark_keeps_its_world_position(robot, poses):
    for q, stance in poses:
        before = landmarks(robot, q, stance)
        q2, s2 = swap_support(robot, q, stance)
        after = landmarks(robot, q2, s2)
        assert s2.leg != stance.leg
        assert set(before) == set(after)
        for name in before:
            np.testing.assert_allclose(after[name], before[name], atol=1e-12, err_msg=name)


def test_every_segment_keeps_its_world_orientation(robot, poses):
    pairs = [("stance_shin", "swing_shin"), ("stance_thigh", "swing_thigh"), ("pelvis", "pelvis"),
             ("torso", "torso"), ("stance_sole", "swing_sole")]
    for q, stance in poses:
        q2, s2 = swap_support(robot, q, stance)
        pin.framesForwardKinematics(robot.model, robot.data, q)
        frames = [f for pair in pairs for f in pair]
        R1 = {f: stance.rotation_to_world(robot.data.oMf[robot.model.getFrameId(f)].rotation) for f in frames}
        pin.framesForwardKinematics(robot.model, robot.data, q2)
        R2 = {f: s2.rotation_to_world(robot.data.oMf[robot.model.getFrameId(f)].rotation) for f in frames}
        for a, b in pairs:
            np.testing.assert_allclose(R2[a], R1[b], atol=1e-12, err_msg=f"{a} vs {b}")
            np.testing.assert_allclose(R2[b], R1[a], atol=1e-12, err_msg=f"{b} vs {a}")


def test_two_swaps_give_the_start_back(robot, poses):
    for q, stance in poses:
        q2, s2 = swap_support(robot, *swap_support(robot, q, stance))
        np.testing.assert_allclose(q2, q, atol=1e-15)
        assert s2.leg == stance.leg
        # The placement after two swaps is the start's only when the pose is closed;
        # in general it is the old stance sole, reached through the swing sole.
        np.testing.assert_allclose(s2.placement.homogeneous, stance.placement.homogeneous, atol=1e-12)


def test_the_thesis_model_is_not_the_same_robot_after_a_swap(robot):
    shift, link = com_shift_at_swap(robot, robot.q0, RIGHT_STANCE_AT_ORIGIN)
    assert link == pytest.approx(0.3 - 2 * 0.143)  # 0.014 m along each leg link
    # Four 1.25 kg links each move their CoG 0.014 m along the link; at q0 the
    # moves nearly cancel and the whole-body CoM moves 0.31 mm along x.
    assert 1e-4 < np.linalg.norm(shift) < 4 * 1.25 * 0.014 / 16.5
    assert abs(shift[1]) < 1e-12  # the feet swap roles without any lateral change


def test_the_velocity_map_keeps_every_links_world_velocity(robot):
    """(2.40): a change of base with the swing foot at rest (touchdown: its 6-D
    velocity zero) leaves every landmark moving on with the same world velocity.
    Checked by differences of the world positions along the motion, before (q, qd,
    old stance) and after (q', qd', new stance); a wrong map (qd reversed without
    the sign, the sign alone, zeros) moves some link differently."""
    from biped_pin.kinematics.change_of_base import swapped_velocity
    from biped_pin.kinematics.forward import swing_foot_jacobian

    rng = np.random.default_rng(3)
    stance = RIGHT_STANCE_AT_ORIGIN
    h = 1e-6
    for _ in range(20):
        q = robot.q0 + rng.uniform(-0.2, 0.2, 7)
        # A motion that leaves the swing sole at rest: the null space of its Jacobian.
        null = np.linalg.svd(swing_foot_jacobian(robot, q))[2][-1]
        qd = rng.uniform(0.5, 2.0) * null
        q2, s2 = swap_support(robot, q, stance)

        def world(qq, st):
            lm = landmarks(robot, qq, st)
            return np.array([lm[k] for k in sorted(lm)])

        v_before = (world(q + h * qd, stance) - world(q - h * qd, stance)) / (2 * h)
        qd2 = swapped_velocity(qd)
        v_after = (world(q2 + h * qd2, s2) - world(q2 - h * qd2, s2)) / (2 * h)
        assert np.abs(v_before).max() > 0.05  # the links do move
        np.testing.assert_allclose(v_after, v_before, atol=1e-7)


def test_hull_margins_at_once_are_those_of_each_samples_hull():
    """The batched margins against the hull of two placed soles equal convex_hull (Qhull)
    with polygon_margin and directional_margins per sample, soles turned, shifted and
    aligned (collinear edges) alike; a set on one line has no margin (NaN)."""
    from biped_pin.robot.support import convex_hull, directional_margins, hull_margins, place, polygon_margin, rectangle

    rng = np.random.default_rng(4)
    sole = rectangle(0.2, 0.1)
    sets, zmp = [], []
    for k in range(300):
        a = rng.uniform(-0.5, 0.5)
        T1 = np.eye(4)
        T1[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
        T1[:2, 3] = 0.2 * rng.normal(size=2)
        T2 = T1.copy() if k % 3 == 0 else np.eye(4)  # every third pair side by side, edges on one line
        T2[:2, 3] = T1[:2, 3] + T1[:2, :2] @ [0.0 if k % 3 == 0 else 0.05 * rng.normal(), 0.2]
        sets.append(np.vstack([place(sole, T1), place(sole, T2)]))
        zmp.append(T1[:2, 3] + 0.2 * rng.normal(size=2))
    V, Z = np.array(sets), np.array(zmp)
    poly, sag, lat = hull_margins(V, Z)
    for k in range(len(V)):
        hull = convex_hull(V[k])
        assert poly[k] == pytest.approx(polygon_margin(Z[k], hull), abs=1e-12)
        s, la = directional_margins(Z[k], hull)
        assert (sag[k], lat[k]) == pytest.approx((s, la), abs=1e-12)
    line = np.array([[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]])
    assert np.isnan(hull_margins(line, np.zeros((1, 2)))).all()
