"""The double-support wrench split of contact-consistent computed torque."""

import numpy as np
import pytest

pytest.importorskip("qpsolvers")

from biped_pin.sim.wrench_qp import sole_constraints, split  # noqa: E402


def skew(p):
    return np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])


def two_feet(p1, p2):
    """The total wrench (force; moment about the origin) of two sole wrenches (f, m) at p1, p2."""
    return np.block([[np.eye(3), np.zeros((3, 3)), np.eye(3), np.zeros((3, 3))],
                     [skew(p1), np.eye(3), skew(p2), np.eye(3)]])


SOLE = (-0.1, 0.1, -0.05, 0.05)  # the sole's extent about its frame [m]


def test_a_feasible_demand_is_met_exactly_and_split_inside_the_soles():
    A = two_feet(np.array([0.0, 0.1, 0.0]), np.array([0.0, -0.1, 0.0]))
    W = 500.0
    b = np.array([10.0, 0.0, W, 0.0, -0.02 * W, 0.0])  # CoP 2 cm ahead of the midpoint, a small push
    G, h = sole_constraints([SOLE, SOLE], mu=0.8, n_act=0)
    x = split(A, b, G, h)
    np.testing.assert_allclose(A @ x, b, atol=1e-6)
    assert np.all(G @ x <= 1e-9)


def test_a_demand_beyond_the_support_is_not_split_into_a_pulling_foot():
    """The CoP asked 0.3 m to the side of two feet 0.2 m apart: least squares makes
    one foot pull; the QP keeps every force pushing and every CoP inside its sole."""
    A = two_feet(np.array([0.0, 0.1, 0.0]), np.array([0.0, -0.1, 0.0]))
    W = 500.0
    b = np.array([0.0, 0.0, W, 0.3 * W, 0.0, 0.0])  # M_x = y_cop F_z
    ls = np.linalg.lstsq(A, b, rcond=None)[0]
    G, h = sole_constraints([SOLE, SOLE], mu=0.8, n_act=0)
    assert (G @ ls).max() > 1.0  # least squares breaks the constraints
    x = split(A, b, G, h)
    assert np.all(G @ x <= 1e-9)
    assert x[2] >= 0 and x[8] >= 0
    # And it is the best feasible split: no worse than all the weight on the left foot
    # (the side asked for) with its CoP on that sole's outer edge.
    edge = np.zeros(12)
    edge[2], edge[3] = W, 0.05 * W
    assert np.all(G @ edge <= 1e-9)
    assert np.linalg.norm(A @ x - b) <= np.linalg.norm(A @ edge - b) + 1e-9


def test_a_lateral_shift_moves_load_between_the_feet_before_it_moves_a_cop():
    """The ZMP 5 cm toward the left foot of two feet 0.24 m apart. Statics allows any
    mix of load transfer and ankle moments; with equal weights the tie-break takes
    mostly moments (both CoPs near an edge, feet about to roll on a real floor). With
    the moments weighed on MOMENT_LEVER the split is, to within 1 %, load transfer with
    centred CoPs: f_left = W (0.12 + 0.05) / 0.24."""
    from biped_pin.sim.wrench_qp import regularisation_weights

    A = two_feet(np.array([0.0, 0.12, 0.0]), np.array([0.0, -0.12, 0.0]))
    W = 300.0
    b = np.array([0.0, 0.0, W, 0.05 * W, 0.0, 0.0])
    G, h = sole_constraints([SOLE, SOLE], mu=0.8, n_act=0)
    plain = split(A, b, G, h)
    weighed = split(A, b, G, h, regularisation_weights(0, 2))
    for x in (plain, weighed):
        np.testing.assert_allclose(A @ x, b, atol=1e-6)

    def cop_y(x):
        return np.array([x[3] / x[2], x[9] / x[8]])  # p_y = m_x / f_z, about each sole

    assert np.abs(cop_y(plain)).max() > 0.02  # moments do most of the shift
    assert weighed[2] == pytest.approx(W * 0.17 / 0.24, abs=0.01 * W)
    assert np.abs(cop_y(weighed)).max() < 0.001


def test_the_split_is_determined_to_rounding():
    """A relative change of 1e-15 in the contact Jacobian (a different summation order,
    another BLAS) moves the split by rounding only. A least-squares objective with
    eps-regularised internal forces has a Hessian of condition ~1/eps and moves
    the split's internal forces some 1e6 times more."""
    from biped_pin.sim.wrench_qp import regularisation_weights

    A = two_feet(np.array([0.02, 0.12, 0.0]), np.array([-0.03, -0.12, 0.0]))
    W = 400.0
    b = np.array([5.0, -3.0, W, 0.02 * W, -0.01 * W, 0.4])
    G, h = sole_constraints([SOLE, SOLE], mu=0.8, n_act=0)
    w = regularisation_weights(0, 2)
    x = split(A, b, G, h, w)
    rng = np.random.default_rng(3)
    for _ in range(5):
        Ap = A * (1.0 + 1e-15 * rng.standard_normal(A.shape))
        xp = split(Ap, b, G, h, w)
        assert np.abs(xp - x).max() <= 1e-11 * np.abs(x).max()
