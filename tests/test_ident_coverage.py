"""The optimised excitation, the differentiation's bias, and error bars that cover the truth.

docs/identification.md's tables: every cell is computed here. The truth is the robot's
table (Table 2.1's base parameters); the error bars are the delete-one-segment jackknife's.
"""

import numpy as np
import pytest

from biped_pin import walk
from biped_pin.ident.excitation import exciting_log, fourier_series
from biped_pin.ident.identify import identify
from biped_pin.ident.optimal_excitation import optimise_excitation
from tests.helpers import SAGITTAL


@pytest.fixture(scope="module")
def design(robot):
    return optimise_excitation(robot)


@pytest.fixture(scope="module")
def logs(robot, design):
    return {"walk": walk(robot, 4, controller="ct", criteria=SAGITTAL), "stand": exciting_log(robot, 20.0),
            "optimised": exciting_log(robot, 20.0, coefficients=design.coefficients)}


def test_the_optimised_excitation_keeps_its_limits_and_conditions_the_regressor(robot, design, logs):
    """Swevers et al.'s design: from the random start (condition number 988 over one period) to
    53, starting at rest, every joint within 0.25 rad of the standing posture and the
    feed-forward voltage within 60 % of the 24 V supply. Checked on the log itself: its
    reference at 1 kHz, the law's voltages (feedback included), and the regressor of its 20 s."""
    assert design.start_condition == pytest.approx(988, rel=0.01)
    assert design.condition < design.start_condition / 10
    q, qd, qdd = fourier_series(design.coefficients, robot.q0, np.zeros(1))
    np.testing.assert_allclose(q[0], robot.q0, atol=1e-12)
    assert np.abs(qd).max() < 1e-6 and np.abs(qdd).max() < 1e-6
    log = logs["optimised"]
    assert np.abs(log.q_ref - robot.q0).max() <= 0.25 + 1e-4
    assert np.abs(log.voltage).max() <= 0.62 * 24.0  # 0.600 measured: the feedback adds almost nothing
    stand = identify(logs["stand"], acceleration="logged")
    optimised = identify(log, acceleration="logged")
    assert optimised.condition < stand.condition / 20  # 53 against 1940


def test_the_bias_of_differentiation_without_noise_is_bounded(logs):
    """Noise-free, differentiated rates (Savitzky-Golay of q, the voltage's hold mean): on the
    optimised excitation every base parameter whose value exceeds 1e-3 is within 2e-4 of it
    (relative; 1.6e-4 measured) and every one within 3e-5 absolute (1.5e-5 measured). Taking
    the held voltage V[k] at q[k] instead of the hold's mean made it 0.83."""
    idn = identify(logs["optimised"])
    big = np.abs(idn.true) > 1e-3
    assert idn.relative_error[big].max() < 2e-4
    assert np.abs(idn.estimate - idn.true).max() < 3e-5
    assert idn.determined.sum() == 14


COVERAGE = [  # log, noise, share within the 95 % interval, within 2 sigma, beyond 3 sigma, median |error| / sigma
    ("walk", None, 0.80, 0.80, 0.16, 0.91),
    ("walk", (1e-5, 0.005), 0.985, 0.985, 0.0, 0.39),
    ("walk", (1e-4, 0.05), 1.0, 1.0, 0.0, 0.09),
    ("stand", None, 1.0, 1.0, 0.0, 0.93),
    ("stand", (1e-5, 0.005), 0.975, 0.93, 0.005, 0.61),
    ("stand", (1e-4, 0.05), 0.97, 0.92, 0.005, 0.64),
    ("optimised", None, 0.52, 0.52, 0.32, 1.44),
    ("optimised", (1e-5, 0.005), 0.945, 0.94, 0.015, 0.65),
    ("optimised", (1e-4, 0.05), 0.945, 0.94, 0.015, 0.65),
]


@pytest.mark.parametrize("name, noise, interval, within2, beyond3, median", COVERAGE)
def test_the_error_bars_cover_the_truth(logs, name, noise, interval, within2, beyond3, median):
    """docs/identification.md's coverage table, over 8 noise draws (1 without noise), 25
    base parameters each. Calibrated bars have 95 % within the interval and 2 sigma, 0.3 %
    beyond 3 sigma and a median ratio of 0.67."""
    z, inside = [], []
    for seed in range(8 if noise else 1):
        idn = identify(logs[name], noise=noise, seed=seed)
        assert idn.segments == 16
        z.append(np.abs(idn.estimate - idn.true) / idn.std_error)
        inside.append(np.abs(idn.estimate - idn.true) <= idn.interval)
    z, inside = np.concatenate(z), np.concatenate(inside)
    # 8 draws: 200 ratios, shares to 0.03. One noise-free draw: 25 errors that are the
    # differentiation's bias, the size of their bars; the BLAS's summation order (OpenBLAS on
    # one thread or several, measured) moves 2 of the optimised log's 25 across a bar's edge
    # (52 -> 60 % inside, median 1.44 -> 1.35), so its shares hold to 3 of 25 and its median to 10 %.
    share, spread = (0.03, 0.06) if noise else (3 / 25, 0.10)
    assert abs(np.mean(inside) - interval) <= share and abs(np.mean(z < 2) - within2) <= share
    assert abs(np.mean(z > 3) - beyond3) <= share and abs(np.median(z) - median) <= spread * median
    if name == "optimised" and noise is not None:  # what the docs promise of an exciting log with noise
        assert 0.9 <= np.mean(inside) <= 0.99 and 0.5 <= np.median(z) <= 0.85


def test_with_one_segment_there_are_no_error_bars(logs):
    """The jackknife needs two segments; with one, the bars are NaN, not zero."""
    idn = identify(logs["stand"], segments=1)
    assert idn.segments == 1 and np.all(np.isnan(idn.std_error)) and not idn.determined.any()


def test_the_physical_fit_says_how_far_it_moved(logs):
    """--physical's move, in standard errors, is |physical - estimate| / std_error, and a
    physical estimate's consistent robot lies within its intervals."""
    idn = identify(logs["optimised"], noise=(1e-4, 0.05), physical=True)
    np.testing.assert_allclose(idn.physical_move, np.abs(idn.physical - idn.estimate) / idn.std_error)
    assert idn.is_physical == bool(np.all(np.abs(idn.physical - idn.estimate)
                                          <= idn.interval + 1e-6 * np.abs(idn.estimate) + 1e-9))
