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
from biped_pin.ident.jackknife import jackknife, normal_equations, segment_bounds, t_quantile
from biped_pin.ident.regressor import parameters, stacked, thesis_groups
from biped_pin.sim.motor import MotorBank

Array = NDArray[np.float64]
WINDOW = 31  # [samples] Savitzky-Golay window of the rates (31 ms at 1 kHz)
POLYORDER = 4  # its polynomial order
SEGMENTS = 16  # the jackknife's segments (biped_pin.ident.jackknife)
MIN_SEGMENT = 4 * WINDOW  # [samples] the shortest segment
DETERMINED = 0.1  # a parameter is determined when its 95 % interval is within this share of its estimate


@dataclass(frozen=True)
class Identification:
    """Estimated base parameters and what they rest on.

    Attributes:
        names: Each base parameter: its thesis symbol where one matches, else its
            combination of Pinocchio's parameters.
        estimate: The estimate (units of each parameter).
        std_error: Its delete-one-segment jackknife standard error (:mod:`biped_pin.ident.jackknife`);
            NaN when a segment alone determines a parameter.
        interval: Half-width of its 95 % interval, Student's t with ``segments - 1`` degrees of
            freedom times ``std_error``. It covers the noise and what of the differentiation's
            bias varies along the log, not a bias common to every segment (docs/identification.md).
        sensitivity: RMS joint torque [N m] a 1 % change of the parameter makes that no change
            of the others can mimic (its column's distance from the others' span).
        true: The robot's table's value (NaN where unknown).
        physical: The estimate of the physically consistent fit (None unless asked).
        is_physical: Whether that physical robot lies within the 95 % interval of every estimate
            (None unless asked, or when there are no error bars).
        physical_move: |physical - estimate| / std_error per parameter (None unless asked).
        samples: Samples used. segments: the jackknife's segments. condition: condition number
            of the stacked base regressor (parameters in SI units). residual_rms: of the torque fit [N m].
        electrical: ``{"Ra": ..., "Kb": ...}`` per joint [ohm, V s/rad] with ``motors=True``.
        base: The base-parameter map.
    """

    names: tuple[str, ...]
    estimate: Array
    std_error: Array
    interval: Array
    sensitivity: Array
    true: Array
    physical: Array | None
    is_physical: bool | None
    physical_move: Array | None
    samples: int
    segments: int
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

    @property
    def determined(self) -> NDArray[np.bool_]:
        """Whether the log determines each parameter: its 95 % interval within
        :data:`DETERMINED` (10 %) of its estimate's magnitude.
        """
        return np.asarray(self.interval <= DETERMINED * np.abs(self.estimate))

    def predict(self, log, acceleration: str = "differentiated", motors: MotorBank | None = None
                ) -> tuple[Array, Array, Array]:
        """(predicted, measured) link torques [N m] (N, 7) of another walk log, from this estimate,
        and their times [s] (N,) (its rates as :func:`identify` takes them, the samples near a
        phase's ends left out; ``motors``: the known motors, Table 4.1 by default).
        """
        data = _samples([log], acceleration, None, 0, 1, segments=1)
        W = stacked(_model(), data["q"], data["qd"], data["qdd"])
        if self.electrical is not None:  # identified with the motors' unknowns
            W = np.hstack([W, motor_columns(data["qd"], data["qdd"])])
        measured = _measured(data, MotorBank() if motors is None else motors, self.electrical)
        predicted = self.base.columns(W) @ self.estimate
        return predicted.reshape(-1, 7), measured.reshape(-1, 7), data["time"]


def _model():
    from biped_pin.robot.thesis import load_thesis_robot

    return load_thesis_robot().model


def _rates(q: Array, voltage: Array, piece: NDArray[np.int64], dt: float) -> tuple[Array, ...]:
    """Savitzky-Golay q, qd, qdd of q within each piece (a phase, or its part in one
    segment), the voltages through the same filter (a parallel filter: the torque equation
    then holds between smoothed signals), and the mask of the samples whose window lies
    whole inside their piece: at a piece's ends the filter extrapolates its polynomial,
    and the second derivative there amplifies noise many times (those samples are dropped).

    The law holds V[k] over [t_k, t_k+1) (a zero-order hold), so the sample q[k] sits where
    V[k-1] ends and V[k] starts: its voltage is their mean. Taking V[k] alone misaligns the
    torque by half a period, a bias that grows with dV/dt: on the optimised excitation it
    was an error of 0.011 in a base parameter (0.83 of its value), and 6e-5 with the mean.
    """
    from scipy.signal import savgol_filter

    out = [np.empty_like(q) for _ in range(4)]
    keep = np.zeros(q.shape[0], dtype=bool)
    for s in np.unique(piece):
        idx = np.flatnonzero(piece == s)
        n = idx.size
        w = min(WINDOW, n - (1 - n % 2))
        if w <= POLYORDER:
            raise InvalidInput(f"a phase of the log has {n} samples, too few to differentiate (need {POLYORDER + 2})")
        for k in range(3):
            out[k][idx] = savgol_filter(q[idx], w, POLYORDER, deriv=k, delta=dt, axis=0)
        v = voltage[idx].copy()
        v[1:] = 0.5 * (v[1:] + v[:-1])  # the hold's mean about each sample (a piece's first keeps its own)
        out[3][idx] = savgol_filter(v, w, POLYORDER, axis=0)
        keep[idx[w // 2:n - w // 2]] = True
    return (*out, keep)


MAX_NOISE = (1.0, 100.0)
"""The largest noise identification takes: 1 rad of joint angle, 100 V of voltage (std)."""

MAX_ANGLE = 100.0
"""[rad] a log whose joint angles pass this is not a motion of the robot (16 turns)."""


def _segments(logs: Sequence, segments: int, stride: int) -> list[NDArray[np.int64]]:
    """Each log's jackknife segment labels (:func:`~biped_pin.ident.jackknife.segment_bounds`),
    numbered on from the previous log's: ``segments`` shared in proportion to the logs' lengths,
    each at least :data:`MIN_SEGMENT` samples long after the stride (so that the half windows
    left out at its ends are at most a quarter of it).
    """
    total = sum(log.time.size for log in logs)
    out, offset = [], 0
    for log in logs:
        n = log.time.size
        k = max(1, min(int(round(segments * n / total)), n // (stride * MIN_SEGMENT)))
        lab = segment_bounds(log.step_index, k, WINDOW) + offset
        out.append(lab)
        offset = int(lab.max()) + 1
    return out


def _samples(logs: Sequence, acceleration: str, noise: tuple[float, float] | None, seed: int,
             stride: int, reference: bool = False, segments: int = SEGMENTS) -> dict[str, Array]:
    """The signals of the logs, stacked: q, qd, qdd, current, voltage, and each sample's
    segment and time (``reference``: q is the logged reference q_ref, never noisy, and its
    rates are differentiated). Rates are differentiated within each phase of each segment,
    and the samples within half a window of a piece's ends are left out.
    """
    rng = np.random.default_rng(seed)
    parts: dict[str, list[NDArray[np.generic]]] = {k: [] for k in ("q", "qd", "qdd", "current", "voltage", "segment",
                                                                   "time")}
    for log in logs:
        _check(log)
    for log, seg in zip(logs, _segments(logs, segments, stride)):
        q, cur, volt = (log.q_ref if reference else log.q).copy(), log.current.copy(), log.voltage.copy()
        if noise is not None and not reference:
            q += rng.normal(0.0, noise[0], q.shape)
            volt += rng.normal(0.0, noise[1], volt.shape)
        dt = float(np.median(np.diff(log.time)))
        if acceleration == "logged":
            qd, qdd, inside = log.qd, log.qdd, np.ones(log.time.size, dtype=bool)
        else:
            piece = np.unique(np.column_stack([seg, log.step_index]), axis=0, return_inverse=True)[1].ravel()
            q, qd, qdd, volt, inside = _rates(q, volt, piece, dt)
        keep = np.flatnonzero(inside)[::stride]
        for k, v in (("q", q), ("qd", qd), ("qdd", qdd), ("current", cur), ("voltage", volt), ("segment", seg),
                     ("time", log.time)):
            parts[k].append(v[keep])
    return {k: np.concatenate(v) for k, v in parts.items()}


def _check(log) -> None:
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
             physical: bool = False, table: MotorBank | None = None, estimator: str | None = None,
             segments: int = SEGMENTS) -> Identification:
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
        segments: The jackknife's segments, shared among the logs in proportion to their
            lengths (fewer where a segment would keep fewer than 124 samples; 1 gives no error
            bars). Segments are taken as independent: the same log given twice counts twice.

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
    if isinstance(segments, bool) or not isinstance(segments, (int, np.integer)) or not 1 <= segments <= 1000:
        raise InvalidParameter(f"segments = {segments!r}, expected a whole number from 1 to 1000")
    seq = list(logs) if isinstance(logs, (list, tuple)) else [logs]
    if not seq:
        raise InvalidInput("no walk logs to identify from")
    model = _model()
    data = _samples(seq, acceleration, noise, seed, stride, segments=segments)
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
    _, sv, Vt = np.linalg.svd(Wb, full_matrices=False)
    if not (np.all(np.isfinite(sv)) and sv[-1] > 1e-12 * sv[0]):
        raise InvalidInput(f"the logs' motion does not determine the {Wb.shape[1]} base parameters (its regressor is "
                           f"singular: {int((sv > 1e-12 * sv[0]).sum())} of them at most); a log that barely moves "
                           "identifies nothing")
    rows = np.repeat(data["segment"], 7)  # each sample's seven torque rows
    if estimator == "iv":
        # Instruments: the base regressor of the reference motion, which the controller
        # knows without noise and which moves with the true motion: (Z^T W) theta = Z^T y.
        ref = _samples(seq, "differentiated", None, seed, stride, reference=True, segments=segments)
        Zf = stacked(model, ref["q"], ref["qd"], ref["qdd"])
        Z = base.columns(np.hstack([Zf, motor_columns(ref["qd"], ref["qdd"])]) if motors else Zf)
    labels = np.unique(rows)
    K = labels.size
    if estimator == "iv":
        A = np.array([Z[rows == k].T @ Wb[rows == k] for k in labels])
        b = np.array([Z[rows == k].T @ y[rows == k] for k in labels])
        fit = normal_equations(A, b)
    else:
        def fit(k: int | None) -> Array | None:  # by QR, not the normal equations: cond^2 is 1e10 on a walk
            keep = slice(None) if k is None else rows != labels[k]
            sol, _, rank, _ = np.linalg.lstsq(Wb[keep], y[keep], rcond=None)
            return np.asarray(sol, dtype=np.float64) if rank == Wb.shape[1] else None
    est, cov = jackknife(fit, K)
    if est is None:
        raise InvalidInput("the reference motion's regressor does not determine the base parameters together with "
                           "the measured one (Z^T W is singular): the logs' references do not move")
    res = y - Wb @ est
    cond = float(sv[0] / sv[-1])  # the 2-norm condition number, from the singular values above
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    interval = t_quantile(K - 1) * std
    # A column's distance from the others' span is 1 / sqrt(((Wb^T Wb)^-1)_ii), from the SVD.
    distance = 1.0 / np.sqrt(np.sum((Vt.T / sv) ** 2, axis=1))
    sensitivity = 0.01 * np.abs(est) * distance / np.sqrt(Wb.shape[0])
    phys, is_phys, move = None, None, None
    if physical:
        from biped_pin.ident.physical import consistent_fit

        phys, is_phys = consistent_fit(model, base, est, std, interval)
        move = np.abs(phys - est) / np.where(std > 0, std, np.nan)
        if not np.all(np.isfinite(interval)):  # no error bars: nothing to judge the fit against
            is_phys = None
    return Identification(
        names=_names(base, model), estimate=est, std_error=std, interval=interval, sensitivity=sensitivity,
        true=base.of(true_full), physical=phys, is_physical=is_phys, physical_move=move,
        samples=int(data["q"].shape[0]), segments=K, condition=cond,
        residual_rms=float(np.sqrt(np.mean(res**2))), electrical=electrical, base=base)


__all__ = ["DETERMINED", "MIN_SEGMENT", "POLYORDER", "SEGMENTS", "WINDOW", "Identification", "identify"]
