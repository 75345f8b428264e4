"""Pole placement (3.24)-(3.29) and the observer (3.30)-(3.35)."""



import numpy as np
import pytest

from biped_pin.planners import (
    THESIS_OBSERVER_POLES,
    THESIS_POLES,
    InvalidDesign,
    observer_gains,
    state_feedback_gains,
)

K_PRINTED = np.array([66.75, 21.32, -224.78, -12.5])  # (3.29)
L_PRINTED = np.array([-0.9, -3.67, -0.05, -1.27])  # (3.34)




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


def test_the_printed_observer_gains_place_complex_poles(pendulum, design):
    """(3.34)'s l, to its printed two decimals, does not place (3.34)'s poles
    {-10, -16, -20, -30}: A - l c^T then has two complex pairs, -26.18 +- 7.26j and
    -11.32 +- 1.31j (the placement is that sensitive); the designed l places them."""
    _, ell = design
    A, _ = pendulum.state_space()
    c = pendulum.output_matrix()
    printed = np.sort_complex(np.linalg.eigvals(A - np.outer(L_PRINTED, c)))
    np.testing.assert_allclose(printed, [-26.1764 - 7.2612j, -26.1764 + 7.2612j, -11.3236 - 1.3109j,
                                         -11.3236 + 1.3109j], atol=1e-4)
    designed = np.linalg.eigvals(A - np.outer(ell, c))
    np.testing.assert_allclose(np.sort(designed.real), [-30, -20, -16, -10], atol=1e-9)
    assert np.abs(designed.imag).max() < 1e-9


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


@pytest.mark.parametrize("poles", [(-5.0, -8.0, -10.0, -15.0), (-1.0, -2.0, -3.0, -4.0), (-3.0, -9.0, -27.0, -40.0)])
def test_ackermann_agrees_with_scipys_place_poles(pendulum, poles):
    """The gains (Ackermann's formula, numpy only) against another engine: scipy's
    place_poles, for the state feedback and, by duality, the observer."""
    from scipy.signal import place_poles

    A, b = pendulum.state_space()
    c = pendulum.output_matrix()
    k = state_feedback_gains(pendulum, poles)
    np.testing.assert_allclose(k, place_poles(A, b.reshape(4, 1), poles).gain_matrix.ravel(), rtol=1e-9)
    ell = observer_gains(pendulum, [2 * p for p in poles])
    np.testing.assert_allclose(ell, place_poles(A.T, c.reshape(4, 1), [2 * p for p in poles]).gain_matrix.ravel(),
                               rtol=1e-9)
