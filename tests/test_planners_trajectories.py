"""The blends (3.36)-(3.41): quintic, line, the swing parabola."""



import numpy as np
import pytest

from biped_pin.planners import (
    InvalidDesign,
    line,
    parabola_coefficients,
    quintic_blend,
    swing_height,
)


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
