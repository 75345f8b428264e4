"""The spring-foot pendulum (3.6)-(3.22): its coefficients, eigenvalues, ranks, linearisation."""



import numpy as np
import pytest

from biped_pin.planners import (
    controllability_matrix,
    observability_matrix,
)


def test_coefficients_and_table_3_1(pendulum):
    a1, a2, b1 = pendulum.coefficients
    M, l, J2, Kr, g = 16.5, 0.75, 0.002, 1500.0, 9.8
    assert pendulum.rod_inertia == pytest.approx(9.28, abs=0.005)  # Table 3.1 prints 9.28
    assert a1 == pytest.approx(M * g / (M * l**2 + J2), rel=1e-15)
    assert a2 == pytest.approx((M * g * l - Kr) / (M * l**2 + J2), rel=1e-15)
    assert b1 == pytest.approx(-M * l / (M * l**2 + J2), rel=1e-15)


def test_eigenvalues_of_a_are_not_in_the_right_half_plane(pendulum):
    """Section 3.4 claims an eigenvalue in the right half plane; there is none:
    +-j sqrt(-a2) and a double zero (unstable only through the Jordan block)."""
    A, _ = pendulum.state_space()
    eig = np.linalg.eigvals(A)
    assert np.all(eig.real <= 1e-12)
    a2 = pendulum.coefficients[1]
    np.testing.assert_allclose(sorted(np.abs(eig.imag)), [0, 0, np.sqrt(-a2), np.sqrt(-a2)], atol=1e-9)
    # Unstable all the same: the double zero has one eigenvector (nullity 1), a
    # Jordan block, so a constant xd_cg grows x_cg without bound.
    assert np.linalg.matrix_rank(A) == 3


def test_ranks_as_the_thesis_says(pendulum):
    A, b = pendulum.state_space()
    assert np.linalg.matrix_rank(controllability_matrix(A, b)) == 4
    O_cog = observability_matrix(A, pendulum.output_matrix("cog"))
    assert np.linalg.matrix_rank(O_cog) == 2  # (3.30): not observable from x_cg
    np.testing.assert_array_equal(O_cog, np.diag([1.0, 1.0, 0.0, 0.0]))  # the printed O
    assert np.linalg.matrix_rank(observability_matrix(A, pendulum.output_matrix())) == 4  # (3.33)


def test_linear_and_nonlinear_models_agree_to_first_order(pendulum):
    rng = np.random.default_rng(5)
    for scale in (1e-3, 1e-4):
        x = rng.normal(size=4) * scale
        u = rng.normal() * scale
        gap = np.linalg.norm(pendulum.nonlinear_derivative(x, u) - pendulum.linear_derivative(x, u))
        assert gap < 2.0 * scale**2 * 1e3  # quadratic remainder: sin(s) - s = O(s^3)
    x, u = np.array([0.02, 0, 0.002, 0]), 0.1
    g1 = np.linalg.norm(pendulum.nonlinear_derivative(x, u) - pendulum.linear_derivative(x, u))
    g2 = np.linalg.norm(pendulum.nonlinear_derivative(x / 10, u / 10) - pendulum.linear_derivative(x / 10, u / 10))
    assert g1 / g2 == pytest.approx(1000, rel=0.01)  # the gap is cubic in the state
