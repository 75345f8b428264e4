"""Chapter 3: the spring-foot pendulum, its design, the CoG plan and the trajectories."""

import subprocess
import sys

import numpy as np
import pytest

from biped_pin.errors import BipedError
from biped_pin.planners import (
    FOOT_LENGTH,
    THESIS_OBSERVER_POLES,
    THESIS_POLES,
    THESIS_X0,
    Gait,
    InvalidDesign,
    SpringFootPendulum,
    UnreachableStep,
    controllability_matrix,
    line,
    observability_matrix,
    observer_gains,
    parabola_coefficients,
    plan_cog_x,
    quintic_blend,
    state_feedback_gains,
    step_references,
    swing_height,
)

K_PRINTED = np.array([66.75, 21.32, -224.78, -12.5])  # (3.29)
L_PRINTED = np.array([-0.9, -3.67, -0.05, -1.27])  # (3.34)


@pytest.fixture(scope="module")
def pendulum():
    return SpringFootPendulum()


@pytest.fixture(scope="module")
def design(pendulum):
    return state_feedback_gains(pendulum), observer_gains(pendulum)


@pytest.fixture(scope="module")
def plan(pendulum, design):
    return plan_cog_x(pendulum, *design)


def test_planners_never_import_pinocchio_or_the_rest_of_biped_pin():
    # planners is pure numerics: it may use the package's exception tree and
    # field checks, nothing that loads Pinocchio, the robot or the viewer.
    code = ("import sys, biped_pin.planners, biped_pin.plots.chapter3; "
            "allowed = ('biped_pin.planners', 'biped_pin.plots'); "
            "bad = [m for m in sys.modules if m.startswith('pinocchio') or (m.startswith('biped_pin.') "
            "and not m.startswith(allowed) and m not in ('biped_pin.errors', 'biped_pin.checks', 'biped_pin.io'))]; "
            "print(bad); raise SystemExit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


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


def test_closed_loop_poles_are_exact(pendulum, design):
    k, ell = design
    A, b = pendulum.state_space()
    c = pendulum.output_matrix()
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A - np.outer(b, k)).real), sorted(THESIS_POLES), atol=1e-9)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A - np.outer(ell, c)).real), sorted(THESIS_OBSERVER_POLES),
                               atol=1e-9)


def test_observer_gains_reproduce_3_34_to_the_printed_digits(design):
    _, ell = design
    np.testing.assert_array_equal(np.trunc(ell * 100) / 100, L_PRINTED)


def test_feedback_gains_against_3_29(pendulum, design):
    """(3.29) is not reproduced to its printed digits by any g, rounding of M l^2
    or of (a1, a2, b1): the designed k differs by at most 0.054 (2.4e-4 relative).
    The placement is sensitive: the printed k puts the poles at
    (-5.03, -7.75, -10.36, -14.84), up to 3.6 % from (3.28); still real and stable."""
    k, _ = design
    np.testing.assert_array_equal(np.round(k, 2), [66.77, 21.33, -224.83, -12.51])
    gap = np.abs(k - K_PRINTED)
    assert 0.01 < gap.max() < 0.06
    A, b = pendulum.state_space()
    eig = np.linalg.eigvals(A - np.outer(b, K_PRINTED))
    assert np.all(np.abs(eig.imag) < 1e-9)
    np.testing.assert_allclose(np.sort(eig.real), [-14.8357, -10.3610, -7.7536, -5.0328], atol=1e-4)


@pytest.mark.parametrize("poles, words", [
    ((-5, -5, -10, -15), "repeat"),
    ((-5, 8, -10, -15), "stable"),
    ((-5, -8, -10), "4 poles"),
])
def test_invalid_designs(pendulum, poles, words):
    with pytest.raises(InvalidDesign, match=words):
        state_feedback_gains(pendulum, poles)


def test_unobservable_output_is_refused(pendulum):
    with pytest.raises(InvalidDesign, match="unobservable"):
        observer_gains(pendulum, output="cog")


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


def test_nonlinear_plan_is_close_to_linear(pendulum, design, plan):
    nl = plan_cog_x(pendulum, *design, model="nonlinear")
    assert np.abs(nl.x_cg - plan.x_cg).max() < 2e-3


def test_blend_boundary_conditions():
    T = 2.0
    w, wd, wdd = quintic_blend(np.array([0.0, T]), T)
    np.testing.assert_allclose(w, [0, 1], atol=1e-15)
    np.testing.assert_allclose(wd, 0, atol=1e-15)
    np.testing.assert_allclose(wdd, 0, atol=1e-14)


def test_blend_derivatives_by_finite_differences():
    T, h = 2.0, 1e-6
    t = np.linspace(0.01, 1.99, 50)
    w, wd, wdd = quintic_blend(t, T)
    np.testing.assert_allclose(wd, (quintic_blend(t + h, T)[0] - quintic_blend(t - h, T)[0]) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(wdd, (quintic_blend(t + h, T)[1] - quintic_blend(t - h, T)[1]) / (2 * h), atol=1e-7)


def test_printed_3_39_is_not_the_derivative_of_3_38():
    T, t = 2.0, 1.3
    printed = 60 / T**3 * t - 180 / T**4 * t**2 + 12 / T**5 * t**3
    assert abs(printed - quintic_blend(t, T)[2]) > 0.1


def test_line_3_36_and_3_40():
    y, yd, ydd = line(np.array([0.0, 1.0, 2.0]), 2.0, 0.0835, 0.0)
    np.testing.assert_allclose(y, [0.0835, 0.0835 / 2, 0.0], atol=1e-15)
    # By hand from (3.38)-(3.39) at t = t_f / 2: wd = 15 / (8 t_f) = 0.9375 1/s, wdd = 0.
    np.testing.assert_allclose(yd, [0.0, -0.0835 * 0.9375, 0.0], atol=1e-15)
    np.testing.assert_allclose(ydd, 0.0, atol=1e-14)


@pytest.mark.parametrize("zi, zf, h", [(0.0, 0.0, 0.04), (0.0, 0.02, 0.04), (0.01, 0.0, 0.05), (0.0, 0.04, 0.04)])
def test_swing_height_apex_and_ends(zi, zf, h):
    T = 2.0
    t = np.linspace(0, T, 200001)
    z, zd, zdd = swing_height(t, T, zi, zf, h)
    assert z[0] == pytest.approx(zi, abs=1e-12) and z[-1] == pytest.approx(zf, abs=1e-12)
    assert z.max() <= h + 1e-12
    A, B = parabola_coefficients(zi, zf, h)
    w_star = -B / (2 * A)
    assert 0.0 <= w_star <= 1.0 + 1e-12
    assert A * w_star**2 + B * w_star + zi == pytest.approx(h, abs=1e-12)
    assert abs(zd[0]) < 1e-12 and abs(zd[-1]) < 1e-12 and abs(zdd[0]) < 1e-12 and abs(zdd[-1]) < 1e-12
    hh = 1e-6
    tm = np.linspace(0.05, 1.95, 40)
    np.testing.assert_allclose(swing_height(tm, T, zi, zf, h)[1],
                               (swing_height(tm + hh, T, zi, zf, h)[0] - swing_height(tm - hh, T, zi, zf, h)[0]) / (2 * hh),
                               atol=1e-8)


def test_printed_parabola_misses_the_apex_for_unequal_ends():
    A, B = parabola_coefficients(0.0, 0.02, 0.04, form="printed")
    w = np.linspace(0, 1, 100001)
    peak = (A * w**2 + B * w).max()
    # The printed form peaks at z_pi - B^2 / (4 A) = 0.14^2 / 0.48 = 0.040833 m, above h.
    assert peak == pytest.approx(0.14**2 / 0.48, abs=1e-9)
    assert peak > 0.04 + 5e-4
    assert parabola_coefficients(0.0, 0.0, 0.04, "printed") == pytest.approx(parabola_coefficients(0.0, 0.0, 0.04))


def test_apex_below_an_end_is_refused():
    with pytest.raises(InvalidDesign, match="apex"):
        parabola_coefficients(0.0, 0.05, 0.04)


def test_step_references(plan):
    refs = step_references(Gait(), plan)
    cog, foot = refs.cog, refs.foot
    assert cog[0].shape == (plan.time.size, 4) and foot[0].shape == (plan.time.size, 3)
    np.testing.assert_allclose(foot[0][[0, -1], 0], [-0.15, 0.15], atol=1e-15)
    assert foot[0][:, 1].max() == pytest.approx(0.04, abs=1e-9)
    np.testing.assert_array_equal(cog[2][:, 0], plan.xdd_cg)


def test_step_longer_than_the_legs_is_refused(plan):
    with pytest.raises(UnreachableStep, match="leg reaches"):
        step_references(Gait(step_length=1.0, foot_start=-0.5), plan)


def test_bad_gait_value_is_named():
    with pytest.raises(InvalidDesign, match="duration"):
        Gait(duration=-2.0)


def test_chapter_3_figures_are_written(plan, tmp_path):
    from biped_pin.plots.chapter3 import chapter_3_figures

    paths = chapter_3_figures(plan, step_references(Gait(), plan), tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig_3_5.png", "fig_3_6.png", "fig_3_7.png", "fig_3_9.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


def test_x0_default_is_the_thesis():
    assert THESIS_X0 == (-0.08, 0.0, -0.01, 0.0)
