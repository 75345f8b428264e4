"""The bounded CoG plan of section 3.4."""



import numpy as np
import pytest

from biped_pin.errors import BipedError
from biped_pin.planners import (
    FOOT_LENGTH,
    THESIS_X0,
    InvalidDesign,
    plan_cog_x,
)


@pytest.mark.parametrize("kwargs, words", [
    (dict(u_max=0.0), "u_max"),
    (dict(dt=0.003), "does not divide"),
    (dict(model="quantum"), "model"),
    (dict(x0=[0.0, 0.0]), "x0"),
])
def test_invalid_plan_arguments(pendulum, design, kwargs, words):
    with pytest.raises(InvalidDesign, match=words) as err:
        plan_cog_x(pendulum, *design, **kwargs)
    assert isinstance(err.value, BipedError)


def test_xf_is_not_an_equilibrium_but_rounds_one(pendulum):
    A, _ = pendulum.state_space()
    residual = A @ np.array([0.08, 0.0, 0.01, 0.0])
    assert abs(residual[3]) > 0.05
    eq = pendulum.equilibrium(0.08)
    np.testing.assert_allclose(A @ eq, 0.0, atol=1e-13)
    assert round(eq[2], 2) == 0.01


def test_plan_reaches_target_bounded_without_overshoot(plan, pendulum):
    assert np.all(np.abs(plan.xdd_cg) <= 1.0 + 1e-15)
    assert plan.saturated.any()  # the bound is active at the start
    # Within the 5T settling criterion of (3.27): e^-5 = 0.7 % of the 0.16 m travel.
    travel = 0.16
    assert abs(plan.x_cg[-1] - plan.target[0]) < np.exp(-5) * travel
    assert abs(plan.xd_cg[-1]) < np.exp(-5) * travel
    assert plan.x_cg.max() <= plan.target[0] + 1e-4 * travel  # no overshoot past xf
    # The ZMP stays on the chosen sole.
    assert np.all(np.abs(plan.zmp) < FOOT_LENGTH / 2)
    np.testing.assert_allclose(plan.zmp, 1500.0 * plan.phi / (16.5 * 9.8), rtol=1e-15)  # (3.15)-(3.16)


def test_observer_error_decays_as_its_poles_say(pendulum, design):
    """Without saturation the loop is linear: the error obeys e' = (A - l c) e exactly."""
    from scipy.linalg import expm

    k, ell = design
    x0 = np.array([0.01, 0.0, 0.001, 0.0])
    est0 = np.zeros(4)
    p = plan_cog_x(pendulum, k, ell, x0=x0, xf=[0.0, 0, 0, 0], estimate0=est0, u_max=1e9, duration=0.5, dt=1e-4)
    A, _ = pendulum.state_space()
    Ao = A - np.outer(ell, pendulum.output_matrix())
    for i in (1000, 2500, 5000):
        predicted = expm(Ao * p.time[i]) @ (x0 - est0)
        np.testing.assert_allclose(p.state[i] - p.estimate[i], predicted, atol=1e-10)


def test_nonlinear_plan_is_close_to_linear(pendulum, design, plan):
    nl = plan_cog_x(pendulum, *design, model="nonlinear")
    assert np.abs(nl.x_cg - plan.x_cg).max() < 2e-3


def test_x0_default_is_the_thesis():
    assert THESIS_X0 == (-0.08, 0.0, -0.01, 0.0)


@pytest.mark.parametrize("x0", [THESIS_X0, (-0.05, 0.1, 0.0, 0.0)])
def test_exact_zero_order_hold_agrees_with_the_rk4_reference(pendulum, design, x0):
    """The linear model's exact discretisation (a matrix exponential) and RK4 with the
    input held over each period integrate the same ODE: they differ by RK4's
    truncation error only, and saturate at the same samples."""
    ref = plan_cog_x(pendulum, *design, x0=x0, method="rk4")
    exact = plan_cog_x(pendulum, *design, x0=x0, method="zoh")
    np.testing.assert_allclose(exact.state, ref.state, atol=1e-8)
    np.testing.assert_allclose(exact.xdd_cg, ref.xdd_cg, atol=1e-6)
    assert np.array_equal(exact.saturated, ref.saturated) and exact.saturated.any()
    assert np.abs(exact.xdd_cg).max() <= 1.0
    with pytest.raises(BipedError, match="method"):
        plan_cog_x(pendulum, *design, model="nonlinear", method="zoh")
