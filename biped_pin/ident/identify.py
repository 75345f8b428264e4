"""The base parameters of the thesis robot from its walk logs, by least squares.

The measured torque comes from the motors through their model (4.1)-(4.14):
with i = (V - Kb r qd) / Ra (4.6) the torque the gearbox delivers to the link is

    tau = r Ka i - r^2 fm qd - r^2 Jm qdd                       (4.10)

and the link torque is Y(q, qd, qdd) theta = Y_b theta_b (A.15). With the motor
constants known (Table 4.1) the unknowns are theta_b; with ``motors=True`` the
rotor inertias r^2 Jm and the viscous frictions (back-EMF and fm,
r^2 (Ka Kb / Ra + fm)) join them (those the torques can tell from the links'
inertias; :mod:`biped_pin.ident.base`), and Ra, Kb come from the armature's own
equation V = Ra i + Kb r qd (4.6) fitted to the logged currents, Ka = Kb (SI
units: the same constant).

Why the voltage and not the sampled current: the law holds V over each control
period while the back-EMF acts at once (its damping r^2 Ka Kb / Ra is 9.8 N m s/rad,
a time constant of a few ms on the ankle), so within a period qdd and i decay
from their sampled values: the samples are the peaks of a sawtooth whose mean
the smooth derivative of q sees (12 % apart on the thesis walk). V, constant
over the period, gives the mean torque of the mean motion exactly; the filtered
V with the filtered q, qd, qdd keeps the torque equation between like signals.

q is in the model's coordinates (the stance leg first), so at each change of
base it jumps: rates are taken within each phase. Accelerations are the
Savitzky-Golay derivatives of q (a real robot's log has no accelerations), or
the plant's own (``acceleration="logged"``), the noise-free reference.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidInput, InvalidParameter
from biped_pin.ident.base import BaseParameters, base_parameters, motor_columns
from biped_pin.ident.regressor import parameters, stacked, thesis_groups
from biped_pin.sim.motor import MotorBank

Array = NDArray[np.float64]
WINDOW = 31  # [samples] Savitzky-Golay window of the rates (31 ms at 1 kHz)
POLYORDER = 4  # its polynomial order


@dataclass(frozen=True)
class Identification:
    """Estimated base parameters and what they rest on.

    Attributes:
        names: Each base parameter: its thesis symbol where one matches, else its
            combination of Pinocchio's parameters.
        estimate, std_error: Least-squares estimate and its standard error (units of each parameter).
        true: The robot's table's value (NaN where unknown).
        physical: The estimate of the physically consistent fit (None unless asked).
        is_physical: Whether a physical robot (positive masses, positive definite
            pseudo-inertias) reproduces the unconstrained estimate's fit (None unless asked).
        samples: Samples used. condition: condition number of the stacked base
            regressor (parameters in SI units). residual_rms: of the torque fit [N m].
        electrical: ``{"Ra": ..., "Kb": ...}`` per joint [ohm, V s/rad] with ``motors=True``.
        base: The base-parameter map.
    """

    names: tuple[str, ...]
    estimate: Array
    std_error: Array
    true: Array
    physical: Array | None
    is_physical: bool | None
    samples: int
    condition: float
    residual_rms: float
    electrical: dict[str, Array] | None
    base: BaseParameters

    @property
    def relative_error(self) -> Array:
        """|estimate - true| / |true|; the absolute error where the true value is 0."""
        err = np.abs(self.estimate - self.true)
        big = np.abs(self.true) > 1e-12
        return np.where(big, err / np.where(big, np.abs(self.true), 1.0), err)

    def predict(self, log, acceleration: str = "differentiated", motors: MotorBank | None = None
                ) -> tuple[Array, Array]:
        """(predicted, measured) link torques [N m] (N, 7) of another walk log, from this estimate
        (its rates as :func:`identify` takes them; ``motors``: the known motors, Table 4.1 by default).
        """
        data = _samples([log], acceleration, None, 0, 1)
        W = stacked(_model(), data["q"], data["qd"], data["qdd"])
        if self.electrical is not None:  # identified with the motors' unknowns
            W = np.hstack([W, motor_columns(data["qd"], data["qdd"])])
        measured = _measured(data, MotorBank() if motors is None else motors, self.electrical)
        predicted = self.base.columns(W) @ self.estimate
        return predicted.reshape(-1, 7), measured.reshape(-1, 7)


def _model():
    from biped_pin.robot.thesis import load_thesis_robot

    return load_thesis_robot().model


def _rates(q: Array, voltage: Array, step: NDArray[np.int64], dt: float) -> tuple[Array, ...]:
    """Savitzky-Golay q, qd, qdd of q within each phase, and the voltages through the same
    filter (a parallel filter: the torque equation then holds between smoothed signals).
    """
    from scipy.signal import savgol_filter

    out = [np.empty_like(q) for _ in range(4)]
    for s in np.unique(step):
        sel = step == s
        n = int(sel.sum())
        w = min(WINDOW, n - (1 - n % 2))
        if w <= POLYORDER:
            raise InvalidInput(f"phase {s} has {n} samples, too few to differentiate (need {POLYORDER + 2})")
        for k in range(3):
            out[k][sel] = savgol_filter(q[sel], w, POLYORDER, deriv=k, delta=dt, axis=0)
        out[3][sel] = savgol_filter(voltage[sel], w, POLYORDER, axis=0)
    return tuple(out)


MAX_NOISE = (1.0, 100.0)
"""The largest noise identification takes: 1 rad of joint angle, 100 V of voltage (std)."""

MAX_ANGLE = 100.0
"""[rad] a log whose joint angles pass this is not a motion of the robot (16 turns)."""


def _samples(logs: Sequence, acceleration: str, noise: tuple[float, float] | None, seed: int,
             stride: int, reference: bool = False) -> dict[str, Array]:
    """The signals of the logs, stacked: q, qd, qdd, current, voltage (``reference``: q is the
    logged reference q_ref, never noisy, and its rates are differentiated).
    """
    rng = np.random.default_rng(seed)
    parts: dict[str, list[Array]] = {k: [] for k in ("q", "qd", "qdd", "current", "voltage")}
    for log in logs:
        if log.robot != "thesis":
            raise InvalidInput(f"a {log.robot!r} walk log: identification is for the thesis robot's logs")
        bad = ~(np.isfinite(log.current).all(axis=1) & np.isfinite(log.q).all(axis=1)
                & np.isfinite(log.voltage).all(axis=1))
        if bad.any():
            raise InvalidInput(f"the {log.plant} log has currents, voltages or joint angles that are not finite at "
                               f"{int(bad.sum())} of its {bad.size} samples (a diverged walk, or a plant without "
                               "motors): nothing to identify from there")
        if np.abs(log.q).max() > MAX_ANGLE:
            raise InvalidInput(f"the log's joint angles reach {np.abs(log.q).max():.3g} rad, more than {MAX_ANGLE} rad: "
                               "not a motion of the robot")
        if log.time.size < 2:
            raise InvalidInput(f"the log has {log.time.size} sample (its walk failed at once: {log.verdict_line()}); "
                               "identification needs a motion")
        q, cur, volt = (log.q_ref if reference else log.q).copy(), log.current.copy(), log.voltage.copy()
        if noise is not None and not reference:
            q += rng.normal(0.0, noise[0], q.shape)
            volt += rng.normal(0.0, noise[1], volt.shape)
        dt = float(np.median(np.diff(log.time)))
        if acceleration == "logged":
            qd, qdd = log.qd, log.qdd
        else:
            q, qd, qdd, volt = _rates(q, volt, log.step_index, dt)
        keep = slice(None, None, stride)
        for k, v in (("q", q), ("qd", qd), ("qdd", qdd), ("current", cur), ("voltage", volt)):
            parts[k].append(v[keep])
    return {k: np.concatenate(v) for k, v in parts.items()}


def _measured(data: dict[str, Array], bank: MotorBank, electrical: dict[str, Array] | None) -> Array:
    """The torque side of the fit, stacked (N 7,) [N m]: with the motors known, the link
    torque of (4.6) and (4.10), tau = r Ka (V - Kb r qd) / Ra - r^2 fm qd - r^2 Jm qdd;
    with their unknowns, r Ka V / Ra from the identified Ra and Kb (Ka = Kb), the back-EMF
    and friction being among the unknowns' viscous terms.
    """
    if electrical is None:
        return bank.joint_torque(data["voltage"], data["qd"], data["qdd"]).reshape(-1)
    return (bank.r * electrical["Kb"] / electrical["Ra"] * data["voltage"]).reshape(-1)


def _names(base: BaseParameters, model) -> tuple[str, ...]:
    """Thesis symbols for the base parameters that are exactly one of its groups (or minus one)."""
    groups = thesis_groups(model)
    B = base.matrix()
    out = []
    for i, expr in enumerate(base.expressions()):
        name = expr
        for sym, v in groups.items():
            row = np.zeros(B.shape[1])
            row[:v.size] = v
            if np.allclose(B[i], row, atol=1e-12):
                name = sym
            elif np.allclose(B[i], -row, atol=1e-12):
                name = f"-{sym}"
        out.append(name)
    return tuple(out)


def identify(logs, *, motors: bool = False, acceleration: str = "differentiated",
             noise: tuple[float, float] | None = None, seed: int = 0, stride: int = 1,
             physical: bool = False, table: MotorBank | None = None, estimator: str | None = None) -> Identification:
    """Estimate the thesis robot's base parameters from walk logs.

    Args:
        logs: A :class:`~biped_pin.gait.log.WalkLog` of the thesis robot, or several.
        motors: Estimate the rotor inertias and viscous frictions too, and Ra, Kb.
        acceleration: ``"differentiated"`` (Savitzky-Golay of q, the default) or
            ``"logged"`` (the plant's own accelerations, with the logged qd).
        noise: (joint angle [rad], voltage [V]) standard deviations of Gaussian noise
            added to the log's q and V before the fit, to study its effect.
        seed: The noise's seed.
        stride: Use every stride-th sample.
        physical: Also fit a physically consistent robot and say whether the
            unconstrained estimate is one (:mod:`biped_pin.ident.physical`).
        table: The motors assumed known (Table 4.1 when omitted).
        estimator: ``"iv"`` (instrumental variables: the regressor of the reference
            motion as instruments, consistent under joint noise; the default with
            differentiated rates) or ``"ls"`` (ordinary least squares, biased by noise
            in the regressor, errors in variables; the default with logged rates).

    Raises:
        InvalidInput: Not thesis-robot logs, or logs without currents.
        InvalidParameter: A bad option.
    """
    if acceleration not in ("differentiated", "logged"):
        raise InvalidParameter(f"acceleration = {acceleration!r}, expected 'differentiated' or 'logged'")
    if noise is not None and (len(noise) != 2 or not all(np.isfinite(noise)) or min(noise) < 0
                              or noise[0] > MAX_NOISE[0] or noise[1] > MAX_NOISE[1]):
        raise InvalidParameter(f"noise = {noise!r}, expected (angle std [rad], voltage std [V]) >= 0, at most "
                               f"{MAX_NOISE[0]} rad and {MAX_NOISE[1]} V")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidParameter(f"seed = {seed!r}, expected a whole number >= 0")
    if estimator is None:
        estimator = "ls" if acceleration == "logged" else "iv"
    if estimator not in ("iv", "ls"):
        raise InvalidParameter(f"estimator = {estimator!r}, expected 'iv' or 'ls'")
    if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
        raise InvalidParameter(f"stride = {stride!r}, expected a whole number >= 1")
    seq = list(logs) if isinstance(logs, (list, tuple)) else [logs]
    if not seq:
        raise InvalidInput("no walk logs to identify from")
    model = _model()
    data = _samples(seq, acceleration, noise, seed, stride)
    bank = MotorBank() if table is None else table
    base = base_parameters(model, motors=motors)
    W = stacked(model, data["q"], data["qd"], data["qdd"])
    electrical = None
    if motors:
        W = np.hstack([W, motor_columns(data["qd"], data["qdd"])])
        Ra, Kb = np.empty(7), np.empty(7)
        for j in range(7):  # (4.6): V = Ra i + Kb r qd, per joint
            A = np.column_stack([data["current"][:, j], bank.r[j] * data["qd"][:, j]])
            Ra[j], Kb[j] = np.linalg.lstsq(A, data["voltage"][:, j], rcond=None)[0]
        electrical = {"Ra": Ra, "Kb": Kb}
        true_full = np.concatenate([parameters(model), bank.armature, bank.reflected_damping])
    else:
        true_full = parameters(model)
    y = _measured(data, bank, electrical)
    Wb = base.columns(W)
    sv = np.linalg.svd(Wb, compute_uv=False)
    if not (np.all(np.isfinite(sv)) and sv[-1] > 1e-12 * sv[0]):
        raise InvalidInput(f"the logs' motion does not determine the {Wb.shape[1]} base parameters (its regressor is "
                           f"singular: {int((sv > 1e-12 * sv[0]).sum())} of them at most); a log that barely moves "
                           "identifies nothing")
    if estimator == "iv":
        # Instruments: the base regressor of the reference motion, which the controller
        # knows without noise and which moves with the true motion: (Z^T W) theta = Z^T y.
        ref = _samples(seq, "differentiated", None, seed, stride, reference=True)
        Zf = stacked(model, ref["q"], ref["qd"], ref["qdd"])
        Z = base.columns(np.hstack([Zf, motor_columns(ref["qd"], ref["qdd"])]) if motors else Zf)
        ZW = Z.T @ Wb
        est = np.asarray(np.linalg.solve(ZW, Z.T @ y), dtype=np.float64)
    else:
        est = np.asarray(np.linalg.lstsq(Wb, y, rcond=None)[0], dtype=np.float64)
    res = y - Wb @ est
    dof = max(Wb.shape[0] - Wb.shape[1], 1)
    sigma2 = float(res @ res) / dof
    cond = float(sv[0] / sv[-1])  # the 2-norm condition number, from the singular values above
    if estimator == "iv":
        ZWi = np.linalg.inv(ZW)
        cov = sigma2 * ZWi @ (Z.T @ Z) @ ZWi.T
    else:
        cov = sigma2 * np.linalg.pinv(Wb.T @ Wb)
    phys, is_phys = None, None
    if physical:
        from biped_pin.ident.physical import consistent_fit

        phys, is_phys = consistent_fit(model, base, est, cov)
    return Identification(
        names=_names(base, model), estimate=est, std_error=np.sqrt(np.maximum(np.diag(cov), 0.0)),
        true=base.of(true_full), physical=phys, is_physical=is_phys, samples=int(data["q"].shape[0]),
        condition=cond, residual_rms=float(np.sqrt(np.mean(res**2))), electrical=electrical, base=base)


__all__ = ["POLYORDER", "WINDOW", "Identification", "identify"]
