"""Appendix A properties and cross-checks of the Pinocchio dynamics."""

import numpy as np
import pytest

from biped_pin import InvalidInput
from biped_pin.robot.dynamics import (
    coriolis_matrix,
    forward_dynamics,
    friction_matrix,
    gravity,
    inverse_dynamics,
    mass_matrix,
    potential_energy,
)
from tests.helpers import directional_difference


@pytest.fixture(params=["table", "generic"])
def rb(request, robot, generic_robot):
    return robot if request.param == "table" else generic_robot


def test_mass_matrix_is_symmetric_positive_definite(rb, configs):
    for q in configs[0]:
        H = mass_matrix(rb, q)
        assert np.array_equal(H, H.T)
        assert np.linalg.eigvalsh(H).min() > 0  # Property A.1.1


def test_hdot_minus_2c_is_skew(rb, configs):
    h = 1e-6
    for q, qd in zip(*configs):
        Hdot = directional_difference(lambda x: mass_matrix(rb, x), q, qd, h)
        N = Hdot - 2 * coriolis_matrix(rb, q, qd)  # Property A.1.2
        np.testing.assert_allclose(N + N.T, 0.0, atol=1e-7 * np.abs(Hdot).max() + 1e-9)


def test_rnea_is_h_qdd_plus_c_qd_plus_g(rb, configs):
    rng = np.random.default_rng(3)
    D = friction_matrix(rng.uniform(0, 1, 7))
    for q, qd in zip(*configs):
        qdd = rng.uniform(-5, 5, 7)
        lhs = inverse_dynamics(rb, q, qd, qdd, D)
        rhs = mass_matrix(rb, q) @ qdd + coriolis_matrix(rb, q, qd) @ qd + D @ qd + gravity(rb, q)  # (2.60)
        np.testing.assert_allclose(lhs, rhs, atol=1e-10 * np.abs(rhs).max())


def test_aba_inverts_rnea(rb, configs):
    rng = np.random.default_rng(4)
    D = friction_matrix(0.3)
    for q, qd in zip(*configs):
        qdd = rng.uniform(-5, 5, 7)
        tau = inverse_dynamics(rb, q, qd, qdd, D)
        np.testing.assert_allclose(forward_dynamics(rb, q, qd, tau, D), qdd, atol=1e-9)


def test_gravity_is_gradient_of_potential(rb, configs):
    h = 1e-6
    for q in configs[0][:50]:
        fd = np.array([directional_difference(lambda x: potential_energy(rb, x), q, e, h)
                       for e in np.eye(7)])
        np.testing.assert_allclose(gravity(rb, q), fd, atol=1e-7)  # (2.53)


def test_crba_columns_are_rnea_with_unit_accelerations(rb, configs):
    for q, qd in zip(*configs):
        bias = inverse_dynamics(rb, q, qd, np.zeros(7))
        cols = np.column_stack([inverse_dynamics(rb, q, qd, e) - bias for e in np.eye(7)])
        np.testing.assert_allclose(cols, mass_matrix(rb, q), atol=1e-11)


@pytest.mark.parametrize("bad", [np.zeros(6), np.full(7, np.nan), [[0.0] * 7], "abc"])
def test_bad_configuration_is_a_typed_error(robot, bad):
    with pytest.raises(InvalidInput, match="q"):
        mass_matrix(robot, bad)


def test_bad_friction_is_a_typed_error():
    with pytest.raises(InvalidInput, match="friction"):
        friction_matrix(-1.0)


def test_free_fall_conserves_energy(robot):
    """Unactuated, undamped: K + P constant (Property A.3.2 with psi = 0)."""
    q, qd = robot.q0.copy(), np.zeros(7)
    dt = 1e-4

    def f(x):
        return np.concatenate([x[7:], forward_dynamics(robot, x[:7], x[7:], np.zeros(7))])

    def energy(x):
        return 0.5 * x[7:] @ mass_matrix(robot, x[:7]) @ x[7:] + potential_energy(robot, x[:7])

    x = np.concatenate([q, qd])
    e0 = energy(x)
    for _ in range(2000):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert abs(energy(x) - e0) < 1e-8 * abs(e0)
    assert np.abs(x[7:]).max() > 0.1  # it did move
