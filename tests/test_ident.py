"""The regressor of Appendix A (A.15), the base parameters, and identification from walk logs."""

import numpy as np
import pinocchio as pin
import pytest

from biped_pin import InvalidInput, InvalidParameter, walk
from biped_pin.ident.base import base_parameters
from biped_pin.ident.identify import identify
from biped_pin.ident.physical import from_free, is_physical_body
from biped_pin.ident.regressor import (
    mixed_regressor,
    parameter_names,
    parameters,
    regressor,
    stacked,
    thesis_groups,
    with_parameters,
)
from tests.helpers import SAGITTAL


@pytest.fixture(scope="module")
def ct_walk(robot):
    return walk(robot, 1, controller="ct", criteria=SAGITTAL)


def test_y_theta_is_rnea_for_table_2_1_and_for_random_robots(robot):
    """Y(q, qd, qdd) theta = RNEA to 1e-12 at random states, for Table 2.1's parameters and
    for random physical bodies (log-Cholesky of random numbers: any value is a robot)."""
    rng = np.random.default_rng(7)
    m = robot.model
    models = [m] + [with_parameters(m, from_free(rng.normal(size=70), 7)) for _ in range(3)]
    for mod in models:
        th, d = parameters(mod), mod.createData()
        for _ in range(5):
            q, v, a = (rng.uniform(-2, 2, 7) for _ in range(3))
            np.testing.assert_allclose(regressor(mod, d, q, v, a) @ th, pin.rnea(mod, mod.createData(), q, v, a),
                                       atol=1e-12 * max(1.0, np.abs(th).max()))


def test_the_mixed_regressor_is_h_a_plus_christoffel_c_v_plus_g(robot):
    """Y(q, qd, v, a) theta = H a + C(q, qd) v + g with Pinocchio's Christoffel C."""
    m, d = robot.model, robot.model.createData()
    rng = np.random.default_rng(8)
    th = parameters(m)
    for _ in range(5):
        q, qd, v, a = (rng.uniform(-2, 2, 7) for _ in range(4))
        C = pin.computeCoriolisMatrix(m, m.createData(), q, qd)
        H = pin.crba(m, m.createData(), q)
        H = np.triu(H) + np.triu(H, 1).T
        g = pin.computeGeneralizedGravity(m, m.createData(), q)
        np.testing.assert_allclose(mixed_regressor(m, d, q, qd, v, a) @ th, H @ a + C @ v + g, atol=1e-12)


def test_the_thesis_groups_are_the_closed_forms_of_section_2_5(robot):
    """A1 = m1 lc1 + m7 l1, A2 = m2 lc2 + (m1 + m7) l2, A3 = m7 lc7 from Table 2.1; and the
    printed h(7, 7) = m7 lc7^2 + Iyy7 and h(7, 6) = Iyy7 + m7 lc7^2 + A3 l1 c7 hold for
    Pinocchio's H with these groups."""
    p = robot.params
    th = parameters(robot.model)
    g = {k: v @ th for k, v in thesis_groups(robot.model).items()}
    assert g["A1"] == pytest.approx(p.shin.mass * p.shin.com + p.foot.mass * p.shin.length, rel=1e-14)
    assert g["A2"] == pytest.approx(p.thigh.mass * p.thigh.com + (p.shin.mass + p.foot.mass) * p.thigh.length,
                                    rel=1e-14)
    assert g["A3"] == pytest.approx(p.foot.mass * p.foot.com, rel=1e-14)
    assert g["m4 l4"] == pytest.approx(p.torso.mass * p.torso.length, rel=1e-14)
    h77 = p.foot.mass * p.foot.com**2 + p.foot.iyy
    for q7 in (0.0, 0.4, -1.1):
        q = np.array([0.1, -0.2, 0.3, 0.05, -0.3, 0.6, q7])
        H = pin.crba(robot.model, robot.model.createData(), q)
        assert H[6, 6] == pytest.approx(h77, rel=1e-12)
        assert H[5, 6] == pytest.approx(h77 + g["A3"] * p.shin.length * np.cos(q7), rel=1e-12)


def test_the_base_parameters_number_what_the_joint_axes_imply(robot):
    """Six pitch joints with parallel axes (y) keep three parameters each (m c_x, m c_z and
    I_yy about the joint, the masses beyond folded in), the torso's roll joint (x, at right
    angles to them) keeps seven (m c_y, m c_z, I_xx, I_xy, I_yy - I_zz, I_xz, I_yz): 6 x 3 + 7."""
    b = base_parameters(robot.model)
    assert b.rank == 6 * 3 + 7
    kept = [b.names[j] for j in b.independent]
    for joint in ("stance_ankle", "stance_knee", "stance_hip", "swing_hip", "swing_knee", "swing_ankle"):
        assert sorted(k.split(".")[1] for k in kept if k.startswith(joint + ".")) == ["I_yy", "mc_x", "mc_z"]
    torso = sorted(k.split(".")[1] for k in kept if k.startswith("pelvis_torso_roll."))
    assert torso == sorted(["mc_y", "mc_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz"])
    # Y theta = Y_b theta_b at states the base was not computed from, for any theta.
    rng = np.random.default_rng(11)
    W = stacked(robot.model, *rng.uniform(-3, 3, (3, 40, 7)))
    th = rng.normal(size=70)
    np.testing.assert_allclose(W @ th, b.columns(W) @ b.of(th), atol=1e-9)
    # The same set whatever the random states (no floating-point pivot race).
    assert np.array_equal(base_parameters(robot.model, seed=5).independent, b.independent)


def test_noise_free_log_gives_the_base_parameters_to_1e_8(ct_walk):
    """From the plant's own q, qd, qdd and the logged voltages: every base parameter to
    1e-8 relative (absolute where the table's value is 0), named -A1, -A2, -A3 where the
    thesis's groups are base parameters."""
    idn = identify(ct_walk, acceleration="logged")
    assert np.all(idn.relative_error < 1e-8), idn.relative_error.max()
    for sym in ("-A1", "-A2", "-A3", "m4 l4"):
        assert sym in idn.names
    assert idn.residual_rms < 1e-10


def test_with_motor_unknowns_the_motors_come_out_too(ct_walk):
    """Ra and Kb from (4.6), the rotor inertias and viscous terms beside the links'."""
    idn = identify(ct_walk, acceleration="logged", motors=True)
    np.testing.assert_allclose(idn.electrical["Ra"], 0.2, rtol=1e-9)
    np.testing.assert_allclose(idn.electrical["Kb"], 0.014, rtol=1e-9)
    assert idn.base.rank == 25 + 5 + 7  # two rotor inertias fold into link inertias (joints 1 and 4)
    assert np.all(idn.relative_error < 1e-8)


def test_output_noise_error_falls_as_the_square_root_of_the_samples(robot):
    """Voltage noise 0.05 V (the motors draw a few volts): the median error of the
    well-determined parameters falls with the number of walks as N^-1/2 (slope measured
    over 1 to 8 walks, 3 noise draws each)."""
    log = walk(robot, 1, controller="ct", criteria=SAGITTAL)
    ref = identify(log, acceleration="logged")
    good = np.abs(ref.true) > 1e-3
    ns, errs = [1, 2, 4, 8], []
    for n in ns:
        e = [np.median(identify([log] * n, acceleration="logged", noise=(0.0, 0.05), seed=s).relative_error[good])
             for s in range(3)]
        errs.append(np.mean(e))
    slope = np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert -0.8 < slope < -0.3, (errs, slope)


def test_a_physical_estimate_is_called_physical_and_an_impossible_one_is_not(robot, ct_walk):
    """The consistent fit reproduces the noise-free estimate (a real robot made the data);
    data made by an impossible robot (the swing foot's inertia about its ankle negative,
    which no body has) is reported as not physical."""
    idn = identify(ct_walk, acceleration="logged", physical=True)
    assert idn.is_physical is True
    np.testing.assert_allclose(idn.physical, idn.estimate, rtol=1e-6, atol=1e-8)
    names = parameter_names(robot.model)
    th = parameters(robot.model)
    bad = th.copy()
    bad[names.index("swing_ankle.I_yy")] = -0.01
    assert not is_physical_body(bad[-10:])
    from biped_pin.ident.physical import consistent_fit

    b = base_parameters(robot.model)
    est = b.of(bad)  # what a noise-free fit of that robot's torques returns
    std = 1e-3 * np.abs(est) + 1e-6
    _, ok = consistent_fit(robot.model, b, est, std, 2 * std)
    assert ok is False
    _, ok = consistent_fit(robot.model, b, b.of(th), std, 2 * std)
    assert ok is True


def test_identification_rejects_what_it_cannot_use(robot, ct_walk):
    import dataclasses

    with pytest.raises(InvalidParameter, match="acceleration"):
        identify(ct_walk, acceleration="guessed")
    with pytest.raises(InvalidParameter, match="estimator"):
        identify(ct_walk, estimator="ml")
    with pytest.raises(InvalidInput, match="no walk logs"):
        identify([])
    with pytest.raises(InvalidInput, match="thesis robot"):
        identify(dataclasses.replace(ct_walk, robot="talos_legs"))
    no_motors = dataclasses.replace(ct_walk, current=np.full_like(ct_walk.current, np.nan))
    with pytest.raises(InvalidInput, match="that are not finite at"):
        identify(no_motors)


@pytest.fixture(scope="module")
def stand_log(robot):
    from biped_pin.ident.excitation import exciting_log

    return exciting_log(robot, 10.0)


def test_joint_noise_error_falls_with_the_samples_under_instrumental_variables(stand_log):
    """Joint-angle noise 1e-4 rad, rates by Savitzky-Golay. The noise's share of the error
    (estimate minus the noise-free estimate, median over the well-determined parameters)
    falls with the samples under IV, slope about -1/2 over 1 to 8 records; under least
    squares it does not fall: noise in the regressor biases it (errors in variables)."""
    clean = identify(stand_log)
    clean1 = identify(stand_log, segments=1)  # one segment per record: the records' count alone varies
    good = np.abs(clean.true) > 1e-3
    ls_clean = identify(stand_log, estimator="ls").estimate

    def share(idn, reference):
        return np.median(np.abs(idn.estimate - reference)[good] / np.abs(clean.true[good]))

    ns = [1, 2, 4, 8]
    iv = [np.mean([share(identify([stand_log] * n, noise=(1e-4, 0.0), seed=s, segments=1), clean1.estimate)
                   for s in range(1, 5)])
          for n in ns]
    ls = [np.mean([share(identify([stand_log] * n, noise=(1e-4, 0.0), seed=s, estimator="ls"), ls_clean)
                   for s in (1, 2)]) for n in (1, 8)]
    slope = np.polyfit(np.log(ns), np.log(iv), 1)[0]
    assert -0.8 < slope < -0.25, (iv, slope)
    assert ls[-1] > 0.5 * ls[0]  # least squares: a bias that more samples do not remove
    assert iv[-1] < 0.1 * ls[-1]


def test_an_exciting_motion_conditions_the_regressor_and_predicts_another_walk(robot, stand_log):
    """The thesis walk alone leaves the torso's and pelvis's rotational inertias barely
    excited (raw condition number ~1.7e4); the stand's Fourier motion brings it down
    about tenfold, and its estimate predicts the torques of a PD + gravity walk it never saw."""
    w = walk(robot, 2, controller="ct", criteria=SAGITTAL)
    a, b = identify(w, acceleration="logged"), identify([w, stand_log], acceleration="logged")
    assert b.condition < a.condition / 5
    other = walk(robot, 1, controller="pdg", criteria=SAGITTAL)
    rms = {}
    for key, logs in (("walk", [w]), ("both", [w, stand_log])):
        p, m, _ = identify(logs).predict(other)
        rms[key] = float(np.sqrt(np.mean((p - m) ** 2)) / np.sqrt(np.mean(m**2)))  # relative to the torques
    assert rms["both"] < 0.02 and rms["both"] < 0.2 * rms["walk"], rms


def test_the_cli_identifies_from_a_log_and_writes_the_table_and_figure(robot, ct_walk, tmp_path):
    import csv

    from tests.helpers import run_cli

    path = ct_walk.save(tmp_path / "walk.npz")
    r = run_cli("identify", str(path), "--accel", "logged", "--physical", "--out", str(tmp_path / "idn"))
    assert r.returncode == 0, r.stderr
    assert "25 base parameters" in r.stdout and "the estimate is physical" in r.stdout
    assert "the consistent fit moved the estimate by at most" in r.stdout
    with open(tmp_path / "idn" / "identification.csv", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["parameter", "estimate", "interval95", "std_error", "determined", "sensitivity_Nm", "true",
                       "relative_error"]
    assert len(rows) == 26
    a1 = next(r for r in rows if r[0] == "-A1")
    assert float(a1[1]) == pytest.approx(-0.25375, rel=1e-8)
    assert a1[4] == "yes" and float(a1[5]) > 0  # a noise-free log determines A1
    assert (tmp_path / "idn" / "identification_torques.png").stat().st_size > 10_000
    bad = run_cli("identify", str(path), "--noise", "1e-4", "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and "--noise" in bad.stderr and not (tmp_path / "x").exists()


@pytest.mark.parametrize("change, code, words", [
    ("a NaN voltage", 1, "voltages or joint angles that are not finite at"),
    ("q x 1e300", 1, "not a motion of the robot"),
    ("--seed -1", 2, "argument --seed"),
    ("--noise 1e308,1e308", 2, "argument --noise"),
    ("--segments 0", 2, "argument --segments"),
    ("reversed time", 1, "strictly increasing"),
])
def test_identify_refuses_bad_input_in_one_line(ct_walk, tmp_path, change, code, words):
    """Hostile or broken inputs to `identify` end in one line naming the input (exit 1 for
    a bad log, 2 for a bad flag), never a traceback from inside numpy or scipy."""
    from tests.helpers import run_cli

    path = ct_walk.save(tmp_path / "walk.npz")
    args = []
    if change.startswith("--"):
        args = change.split()
    else:
        with np.load(path) as z:
            f = dict(z)
        if change == "a NaN voltage":
            f["voltage"] = f["voltage"].copy()
            f["voltage"][10, 2] = np.nan
        elif change == "q x 1e300":
            f["q"] = f["q"] * 1e300
        else:
            f["time"] = f["time"][::-1].copy()
        path = tmp_path / "bad.npz"
        np.savez(path, **f)
    r = run_cli("identify", str(path), *args, "--out", str(tmp_path / "o"))
    assert r.returncode == code and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def coverage_logs(robot):
    from biped_pin.ident.excitation import exciting_log

    return {"walk": walk(robot, 4, controller="ct", criteria=SAGITTAL), "stand": exciting_log(robot, 20.0)}


def test_differentiated_accelerations_are_far_from_the_simulators(coverage_logs):
    """The default rates (Savitzky-Golay of q): their qdd is 15 % (the stand) to 19 % (the
    walk) RMS away from the plant's own (docs/identification.md)."""
    from scipy.signal import savgol_filter

    from biped_pin.ident.identify import POLYORDER, WINDOW  # noqa: F401  (the filter the docs name)

    gaps = {}
    for name, log in coverage_logs.items():
        dt = float(np.median(np.diff(log.time)))
        qdd = np.empty_like(log.qdd)
        for s in np.unique(log.step_index):
            sel = log.step_index == s
            qdd[sel] = savgol_filter(log.q[sel], WINDOW, POLYORDER, deriv=2, delta=dt, axis=0)
        gaps[name] = np.sqrt(np.mean((qdd - log.qdd) ** 2)) / np.sqrt(np.mean(log.qdd**2))
    assert 0.14 < gaps["stand"] < 0.165 and 0.18 < gaps["walk"] < 0.20, gaps


def test_identify_without_error_bars_says_so_and_refuses_one_log_twice(ct_walk, tmp_path):
    """One segment: no error bars, so the consistent fit is not judged (no 'physical' verdict
    against NaN intervals); a segment count the log cannot hold is reduced and the CLI says so;
    the same file twice would count one record as two independent ones, and is refused."""
    from tests.helpers import run_cli

    idn = identify(ct_walk, segments=1, physical=True)
    assert idn.is_physical is None and idn.physical is not None and np.all(np.isnan(idn.std_error))
    path = ct_walk.save(tmp_path / "walk.npz")
    r = run_cli("identify", str(path), "--segments", "1", "--physical", "--out", str(tmp_path / "a"))
    assert r.returncode == 0, r.stderr
    assert "no error bars" in r.stdout and "cannot be judged without error bars" in r.stdout
    assert "the estimate is" not in r.stdout
    r = run_cli("identify", str(path), "--segments", "1000", "--out", str(tmp_path / "b"))
    assert r.returncode == 0 and "--segments 1000: 32 used" in r.stdout, r.stdout  # 4001 samples / 124
    r = run_cli("identify", str(path), str(tmp_path / "." / "walk.npz"), "--out", str(tmp_path / "c"))
    assert r.returncode == 2 and "give each log once" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    junk = tmp_path / "junk.npz"
    junk.write_text("not an archive")
    r = run_cli("identify", str(junk), "--out", str(tmp_path / "d"))
    assert r.returncode == 1 and r.stderr.count("not a walk log") == 1, r.stderr
