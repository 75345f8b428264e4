"""Forward kinematics against (2.2)-(2.7), and the disagreements of section 2.4.1."""

import numpy as np
import pinocchio as pin
import pytest

from biped_pin.kinematics.forward import (
    cog_jacobian,
    cog_position,
    com_jacobian,
    com_position,
    swing_foot_jacobian,
    swing_foot_pose,
)
from tests.helpers import jacobian_by_differences


def s(q, idx):
    return np.sin(sum(q[int(i) - 1] for i in idx))


def c(q, idx):
    return np.cos(sum(q[int(i) - 1] for i in idx))


def thesis_cog(q, l0=0.0545, l1=0.3, l2=0.3, l3=0.0835, l4=0.15):
    return np.array([
        l1 * s(q, "1") + l2 * s(q, "12") + l4 * s(q, "123") * c(q, "4"),  # (2.2)
        l3 - l4 * s(q, "4"),  # (2.3)
        l0 + l1 * c(q, "1") + l2 * c(q, "12") + l4 * c(q, "123") * c(q, "4"),  # (2.4)
    ])


def thesis_foot(q, l0=0.0545, l1=0.3, l2=0.3, l3=0.0835):
    return np.array([
        l1 * s(q, "1") + l2 * s(q, "12") - l2 * s(q, "1235") - l1 * s(q, "12356") - l0 * s(q, "123567"),  # (2.6)
        2 * l3,  # (2.5)
        l0 + l1 * c(q, "1") + l2 * c(q, "12") - l2 * c(q, "1235") - l1 * c(q, "12356") - l0 * c(q, "123567"),  # (2.7)
    ])


def test_fk_reproduces_2_2_to_2_7(robot, configs):
    for q in configs[0]:
        np.testing.assert_allclose(cog_position(robot, q), thesis_cog(q), atol=1e-14)
        pose = swing_foot_pose(robot, q)
        np.testing.assert_allclose(pose.translation, thesis_foot(q), atol=1e-14)
        np.testing.assert_allclose(pose.rotation, pin.utils.rotate("y", q[0] + q[1] + q[2] + q[4] + q[5] + q[6]),
                                   atol=1e-14)


def _hy(theta, x=0.0, y=0.0, z=0.0, flip=False):
    ct, st = np.cos(theta), np.sin(theta)
    R = np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
    if flip:
        R = R @ np.diag([-1.0, 1.0, -1.0])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [x, y, z]
    return T


def test_section_2_4_1_transforms_do_not_compose_to_2_5(configs):
    """The printed 4H5, 5H6 and 6HP2 do not give (2.5): y = 3 l3, the shin points up."""
    l0, l1, l2, l3 = 0.0545, 0.3, 0.3, 0.0835
    q = configs[0][0]
    T = _hy(0, z=l0)
    T = T @ _hy(q[0], l1 * np.sin(q[0]), 0, l1 * np.cos(q[0]))
    T = T @ _hy(q[1], l2 * np.sin(q[1]), 0, l2 * np.cos(q[1]))
    T = T @ _hy(q[2], 0, l3, 0)
    T = T @ _hy(0, 0, l3, 0)  # 3H4
    T = T @ _hy(q[4], -l2 * np.sin(q[4]), l3, -l2 * np.cos(q[4]), flip=True)  # 4H5 as printed
    T = T @ _hy(q[5], -l1 * np.sin(q[5]), 0, -l1 * np.cos(q[5]))  # 5H6 as printed
    T = T @ _hy(q[6], -l0 * np.sin(q[6]), 0, -l0 * np.cos(q[6]))  # 6HP2 as printed
    assert T[1, 3] == pytest.approx(3 * l3)  # (2.5) prints 2 l3
    assert np.linalg.norm(T[[0, 2], 3] - thesis_foot(q)[[0, 2]]) > 0.05


def _fd_jacobian(fun, q, h=1e-6):
    return jacobian_by_differences(fun, q, h)


def test_jacobians_by_finite_differences(robot, configs):
    for q in configs[0][:50]:
        np.testing.assert_allclose(cog_jacobian(robot, q), _fd_jacobian(lambda x: cog_position(robot, x), q),
                                   atol=1e-8)
        J = swing_foot_jacobian(robot, q)
        fd = _fd_jacobian(lambda x: swing_foot_pose(robot, x).translation.copy(), q)
        np.testing.assert_allclose(J[:3], fd, atol=1e-8)
        pitch = np.array([1, 1, 1, 0, 1, 1, 1.0])
        np.testing.assert_allclose(J[3:], np.vstack([np.zeros(7), pitch, np.zeros(7)]), atol=1e-15)
        np.testing.assert_allclose(com_jacobian(robot, q), _fd_jacobian(lambda x: com_position(robot, x), q),
                                   atol=1e-8)


def test_torso_point_is_only_near_the_centre_of_mass(robot):
    """Section 2.4.1 takes the torso point for the CoG; at q0 they differ by centimetres."""
    gap = np.linalg.norm(com_position(robot, robot.q0) - cog_position(robot, robot.q0))
    assert 0.05 < gap < 0.4


def test_batched_forward_kinematics_is_pinocchios(robot):
    """Every joint's and frame's world placement and the CoM over 50 random configurations,
    in one batch, against Pinocchio's forward kinematics sample by sample, to 1e-12 (the CoM
    with the fixed stance foot's mass, which Pinocchio's centerOfMass leaves out)."""
    import pinocchio as pin

    from biped_pin.kinematics.batch import centre_of_mass, frame_placements, joint_placements

    m = robot.model
    d = m.createData()
    Q = np.random.default_rng(9).uniform(-np.pi, np.pi, (50, 7))
    R, p = joint_placements(m, Q)
    frames = list(range(m.nframes))
    FR, Fp = frame_placements(m, R, p, frames)
    com = centre_of_mass(m, R, p)
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(m, d, q)
        for j in range(m.njoints):
            np.testing.assert_allclose(R[k, j], d.oMi[j].rotation, atol=1e-12)
            np.testing.assert_allclose(p[k, j], d.oMi[j].translation, atol=1e-12)
        for i, fid in enumerate(frames):
            np.testing.assert_allclose(FR[k, i], d.oMf[fid].rotation, atol=1e-12)
            np.testing.assert_allclose(Fp[k, i], d.oMf[fid].translation, atol=1e-12)
        base = m.inertias[0]
        moving = pin.centerOfMass(m, d, q) * d.mass[0]
        np.testing.assert_allclose(com[k], (moving + base.mass * base.lever) / (d.mass[0] + base.mass), atol=1e-12)


def test_batched_forward_kinematics_refuses_a_free_flyer():
    import pinocchio as pin

    from biped_pin import InvalidParameter
    from biped_pin.kinematics.batch import joint_placements

    m = pin.buildSampleModelHumanoidRandom()
    with pytest.raises(InvalidParameter, match="revolute joints about x, y or z"):
        joint_placements(m, np.zeros((2, m.nq)))
