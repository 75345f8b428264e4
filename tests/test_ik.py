"""Closed-form IK (2.8)-(2.38): FK(IK(x)) = x, branches, reach, rates."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from biped_pin import SingularConfiguration, UnreachableTarget
from biped_pin.kinematics.closed_form import WALKING, Branches, joint_rates, solve_ik, task_jacobian, task_position
from biped_pin.kinematics.forward import cog_position, swing_foot_pose
from tests.helpers import jacobian_by_differences

ALL_BRANCHES = [Branches(t, s, w) for t in (1, -1) for s in (1, -1) for w in (1, -1)]


def _fk_targets(robot, Q):
    """Task coordinates by Pinocchio's FK (independent of the closed forms)."""
    out = np.empty((len(Q), 7))
    for i, q in enumerate(Q):
        c = cog_position(robot, q)
        f = swing_foot_pose(robot, q)
        pitch_p = np.arctan2(f.rotation[0, 2], f.rotation[0, 0])
        out[i] = [c[0], c[1], c[2], q[0] + q[1] + q[2], f.translation[0], f.translation[2], pitch_p]
    return out


def _random_configs(rng, n, b: Branches):
    """Configurations on branch b, away from the branch boundaries."""
    q = rng.uniform(-1.2, 1.2, (n, 7))
    q[:, 1] = b.stance_knee * rng.uniform(0.05, 2.8, n)
    q[:, 5] = b.swing_knee * rng.uniform(0.05, 2.8, n)
    q[:, 3] = rng.uniform(-1.3, 1.3, n) if b.torso > 0 else np.pi - rng.uniform(-1.3, 1.3, n)
    return (q + np.pi) % (2 * np.pi) - np.pi


@pytest.mark.parametrize("b", ALL_BRANCHES, ids=str)
def test_fk_of_ik_is_the_target_and_ik_of_fk_is_q(robot, b):
    rng = np.random.default_rng(abs(hash((b.torso, b.stance_knee, b.swing_knee))) % 2**32)
    Q = _random_configs(rng, 10_000 if b == WALKING else 1_500, b)
    X = _fk_targets(robot, Q)
    sol = solve_ik(X[:, :3], X[:, 4:6], X[:, 3], X[:, 6], branches=b)
    assert sol.success
    back = _fk_targets(robot, sol.q)
    np.testing.assert_allclose(back, X, atol=1e-12)
    wrap = (sol.q - Q + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(wrap, 0.0, atol=1e-9)


def test_thesis_initial_state_is_recovered(robot):
    x = task_position(robot.q0)
    sol = solve_ik(x[:3], x[4:6], x[3], x[6])
    np.testing.assert_allclose(sol.q, robot.q0, atol=1e-14)
    assert sol.branches == WALKING


def test_flat_ground_case_2_37_2_38(robot):
    x = task_position(robot.q0)
    sol = solve_ik(x[:3], x[4:6])  # pitches default to 0
    q = sol.q
    assert q[0] + q[1] + q[2] == pytest.approx(0.0, abs=1e-15)  # (2.37)
    assert q[4] + q[5] + q[6] == pytest.approx(0.0, abs=1e-15)  # (2.38)


@pytest.mark.parametrize("cog, foot, chain", [
    ((0.0, 0.5, 0.79), (0.0, 0.0), "torso lateral"),
    ((0.0, 0.0835, 2.0), (0.0, 0.0), "stance leg"),
    ((-0.09, 0.0835, 0.79), (0.9, 0.0), "swing leg"),
])
def test_unreachable_targets_name_the_chain(cog, foot, chain):
    with pytest.raises(UnreachableTarget, match=chain) as err:
        solve_ik(cog, foot)
    assert "reaches" in str(err.value) and isinstance(err.value, ValueError)


@settings(max_examples=300, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3))
def test_never_nan(x, y, z, fx, fz):
    try:
        sol = solve_ik((x, y, z), (fx, fz))
    except UnreachableTarget:
        return
    assert np.all(np.isfinite(sol.q))


def test_batch_mask_mode():
    cog = np.array([[-0.09, 0.0835, 0.79], [0.0, 0.0835, 5.0], [-0.09, 0.0835, 0.79]])
    foot = np.array([[-0.08, 0.0], [0.0, 0.0], [2.0, 0.0]])
    sol = solve_ik(cog, foot, unreachable="mask")
    np.testing.assert_array_equal(sol.reachable, [True, False, False])
    assert np.all(np.isfinite(sol.q)) and not sol.success


def test_boundary_is_clamped_not_refused():
    l1 = l2 = 0.3
    # The stance leg exactly straight, then 1e-10 beyond: both clamp to the straight knee.
    for extra in (0.0, 5e-10):
        z = 0.0545 + l1 + l2 + 0.15 + extra
        sol = solve_ik((0.0, 0.0835, z), (0.0, 0.0), unreachable="mask")
        assert sol.reachable and sol.q[1] == 0.0
    with pytest.raises(UnreachableTarget):
        solve_ik((0.0, 0.0835, 0.0545 + 0.6 + 0.15 + 2e-9), (0.0, 0.0))


def test_smooth_path_stays_on_one_branch():
    t = np.linspace(0, 2, 2001)
    cog = np.column_stack([-0.09 + 0.17 * t / 2, 0.0835 * (1 - t / 2), np.full_like(t, 0.76)])
    foot = np.column_stack([-0.15 + 0.3 * t / 2, 0.04 * np.sin(np.pi * t / 2)])
    q = solve_ik(cog, foot).q
    assert np.all(q[:, 1] < 0) and np.all(q[:, 5] > 0)
    assert np.abs(np.diff(q, axis=0)).max() < 0.01  # no jump between neighbouring samples


def test_task_jacobian_and_second_derivatives_by_finite_differences(robot):
    rng = np.random.default_rng(9)
    h = 1e-6
    for q in _random_configs(rng, 30, WALKING):
        J, H = task_jacobian(q)
        fd = jacobian_by_differences(task_position, q, h)
        np.testing.assert_allclose(J, fd, atol=1e-9)
        fdH = jacobian_by_differences(lambda x: task_jacobian(x)[0], q, h)
        np.testing.assert_allclose(H, fdH, atol=1e-8)


def test_task_jacobian_matches_pinocchio(robot):
    from biped_pin.kinematics.forward import cog_jacobian, swing_foot_jacobian

    q = robot.q0
    J, _ = task_jacobian(q)
    np.testing.assert_allclose(J[:3], cog_jacobian(robot, q), atol=1e-14)
    Jf = swing_foot_jacobian(robot, q)
    np.testing.assert_allclose(J[[4, 5, 6]], Jf[[0, 2, 4]], atol=1e-14)


def test_rates_match_finite_differences_of_ik_along_a_path():
    T = 2.0
    t = np.linspace(0.2, 1.8, 9)
    h = 1e-5

    def x(t):
        t = np.asarray(t)
        return (np.column_stack([-0.09 + 0.08 * np.sin(t), 0.0835 - 0.03 * t, 0.78 + 0.01 * np.cos(t)]),
                np.column_stack([-0.15 + 0.15 * t, 0.04 * np.sin(np.pi * t / T)]),
                0.02 * np.sin(t), 0.03 * np.cos(t))

    def xd(t):
        return np.column_stack([0.08 * np.cos(t), -0.03 + 0 * t, -0.01 * np.sin(t), 0.02 * np.cos(t),
                                0.15 + 0 * t, 0.04 * np.pi / T * np.cos(np.pi * t / T), -0.03 * np.sin(t)])

    def xdd(t):
        return np.column_stack([-0.08 * np.sin(t), 0 * t, -0.01 * np.cos(t), -0.02 * np.sin(t), 0 * t,
                                -0.04 * (np.pi / T) ** 2 * np.sin(np.pi * t / T), -0.03 * np.cos(t)])

    q = lambda tt: solve_ik(*x(tt)).q  # noqa: E731
    qd, qdd = joint_rates(q(t), xd(t), xdd(t))
    np.testing.assert_allclose(qd, (q(t + h) - q(t - h)) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(qdd, (q(t + h) - 2 * q(t) + q(t - h)) / h**2, atol=2e-4)


def test_straight_knee_is_reported_not_divided_through(robot):
    q = robot.q0.copy()
    q[1] = 0.0
    with pytest.raises(SingularConfiguration, match="stance knee"):
        joint_rates(q, np.ones(7))
    q = robot.q0.copy()
    q[5] = 1e-9
    with pytest.raises(SingularConfiguration, match="swing knee"):
        joint_rates(q, np.ones(7))


def test_bad_shapes_are_typed_errors():
    from biped_pin import InvalidInput

    with pytest.raises(InvalidInput, match="cog"):
        solve_ik((0.0, 0.1), (0.0, 0.0))
    with pytest.raises(InvalidInput, match="same number"):
        solve_ik(np.zeros((3, 3)), np.zeros((2, 2)))
    with pytest.raises(InvalidInput, match="non-finite"):
        solve_ik((np.nan, 0.0, 0.7), (0.0, 0.0))


def test_scalar_and_batch_closed_forms_agree_on_1e4_targets():
    """The scalar path (plain floats, one target) and the vectorised one are two
    codings of (2.8)-(2.36): they must give the same joints on every target."""
    rng = np.random.default_rng(4)
    q = np.column_stack([rng.uniform(-0.3, 0.3, 10_000), rng.uniform(-1.2, -0.2, 10_000), rng.uniform(-0.3, 0.8, 10_000),
                         rng.uniform(-0.3, 0.3, 10_000), rng.uniform(-0.8, 0.3, 10_000), rng.uniform(0.2, 1.2, 10_000),
                         rng.uniform(-0.3, 0.3, 10_000)])
    x = task_position(q)
    batch = solve_ik(x[:, :3], x[:, 4:6], x[:, 3], x[:, 6]).q
    scalar = np.array([solve_ik(list(x[k, :3]), list(x[k, 4:6]), float(x[k, 3]), float(x[k, 6])).q for k in range(len(x))])
    np.testing.assert_allclose(scalar, batch, atol=1e-12, rtol=0)
    np.testing.assert_allclose(batch, q, atol=1e-9)  # and both are the IK of the targets


def test_joint_rates_of_non_finite_input_is_a_typed_error():
    from biped_pin import InvalidInput

    q = np.array([0.007, -0.32, 0.31, 0.0, -0.22, 0.44, -0.22])
    with pytest.raises(InvalidInput, match="q holds non-finite"):
        joint_rates(np.full(7, np.nan), np.zeros(7))
    with pytest.raises(InvalidInput, match="task_velocity holds non-finite"):
        joint_rates(q, np.full(7, np.inf))


def test_jacobian_rate_product_is_the_second_derivatives_contracted():
    """Jdot qd term by term equals dJ : qd qd of task_jacobian's second derivatives (which the
    finite-difference test above checks), at random states."""
    from biped_pin.kinematics.task_space import jacobian_rate_product

    rng = np.random.default_rng(3)
    Q, V = rng.normal(size=(500, 7)), 3 * rng.normal(size=(500, 7))
    _, H = task_jacobian(Q)
    expected = np.einsum("...rjk,...j,...k->...r", H, V, V)
    assert np.abs(jacobian_rate_product(Q, V) - expected).max() <= 1e-12 * np.abs(expected).max()


def test_joint_rates_are_the_jacobians_general_solve():
    """qd = J^-1 xd by the Jacobian's block-triangular structure (q4, then the stance leg,
    then the swing leg) is LAPACK's general 7x7 solve to rounding, over postures far
    from the walking one, single and batched."""
    rng = np.random.default_rng(7)
    Q = np.array([0.1, 0.5, -0.4, 0.05, -0.3, 0.6, -0.2]) + rng.uniform(-0.4, 0.4, (3000, 7))
    Xd = rng.normal(size=(3000, 7))
    J, _ = task_jacobian(Q, second=False)
    assert not np.any(J[:, 1, [0, 1, 2, 4, 5, 6]]) and not np.any(J[:, [0, 2, 3]][:, :, 4:])  # the structure used
    ref = np.linalg.solve(J, Xd[..., None])[..., 0]
    qd, _ = joint_rates(Q, Xd)
    assert np.abs(qd - ref).max() <= 1e-12 * np.abs(ref).max()
    one, _ = joint_rates(Q[5], Xd[5])
    assert np.abs(one - ref[5]).max() <= 1e-12 * np.abs(ref[5]).max()
