"""``biped-pin identify``: the thesis robot's base parameters from walk logs."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from biped_pin.cli.common import (
    Staging,
    output_folder,
    refuse_foreign_files,
    refuse_overwriting_inputs,
    report,
    usage,
)

NAME_WIDTH = 48  # characters of a parameter's name on the console
OUTPUTS = ("identification.csv", "identification_torques.png")
COLUMNS = ("parameter", "estimate", "interval95", "std_error", "determined", "sensitivity_Nm", "true", "relative_error")
"""The table's columns: the 95 % interval's half-width, the jackknife standard error, whether the
interval lies within 10 % of the estimate, the RMS torque [N m] a 1 % change makes that no other
parameter can mimic, the table's value and the relative error against it."""


def _noise(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        parts = tuple(float(x) for x in text.split(","))
    except ValueError:
        parts = ()
    if len(parts) != 2 or not all(np.isfinite(parts)) or min(parts) < 0 or parts[0] > 1.0 or parts[1] > 100.0:
        usage(f"argument --noise: {text!r}, expected ANGLE_RAD,VOLTAGE_V, two numbers >= 0, at most 1 rad and 100 V "
              "(e.g. 1e-4,0.05)")
    return parts  # type: ignore[return-value]


def identify_verb(args: argparse.Namespace) -> int:
    """Identify, print the table, write it (CSV) and the torque figure."""
    from biped_pin.gait.log import WalkLog
    from biped_pin.ident.identify import DETERMINED, MIN_SEGMENT, identify

    noise = _noise(args.noise)
    if args.seed < 0:
        usage(f"argument --seed: {args.seed}, expected a whole number >= 0")
    if not 1 <= args.segments <= 1000:
        usage(f"argument --segments: {args.segments}, expected a whole number from 1 to 1000")
    out = output_folder(args.out, "--out")
    refuse_overwriting_inputs(out, "identify", set(OUTPUTS), args.logs, "--out")
    refuse_foreign_files(out, "identify", set(OUTPUTS), "--out")
    for path in args.logs:
        if not Path(path).is_file():
            usage(f"argument LOG: {path!r} is not a file, expected a walk log (.npz) written by 'biped-pin walk'")
    seen: dict[Path, str] = {}
    for path in args.logs:  # the jackknife takes logs as independent records: one file twice is not
        key = Path(path).resolve()
        if key in seen:
            usage(f"argument LOG: {path!r} is {seen[key]!r} again; give each log once")
        seen[key] = path
    logs = [WalkLog.load(p) for p in args.logs]
    idn = identify(logs, motors=args.motors, acceleration=args.accel, noise=noise, seed=args.seed,
                   physical=args.physical, segments=args.segments)
    rows = [COLUMNS]
    for k, name in enumerate(idn.names):
        rows.append((name, f"{idn.estimate[k]:.9g}", f"{idn.interval[k]:.3g}", f"{idn.std_error[k]:.3g}",
                     "yes" if idn.determined[k] else "no", f"{idn.sensitivity[k]:.3g}", f"{idn.true[k]:.9g}",
                     f"{idn.relative_error[k]:.3g}"))
    widths = (NAME_WIDTH, 14, 10, 10, 10, 13, 14, 10)
    for r in rows:  # the console shows a combination's first terms; the CSV has it whole
        name = r[0] if len(r[0]) <= NAME_WIDTH else r[0][:NAME_WIDTH - 3] + "..."
        print(f"{name:<{NAME_WIDTH}}  " + "  ".join(f"{c:>{w}}" for c, w in zip(r[1:], widths[1:])))
    print(f"{idn.base.rank} base parameters from {idn.samples} samples; {int(idn.determined.sum())} determined (95 % "
          f"interval within {DETERMINED:.0%} of the estimate; jackknife over {idn.segments} segments); condition "
          f"number {idn.condition:.3g}; torque residual {idn.residual_rms:.3g} N m (rms)")
    if not np.all(np.isfinite(idn.std_error)):
        print("no error bars: " + ("one segment gives none (--segments)" if idn.segments < 2 else
                                   "leaving one segment out leaves the others unable to determine every parameter"))
    if idn.electrical is not None:
        print("Ra [ohm]:", np.array2string(idn.electrical["Ra"], precision=4),
              " Kb [V s/rad]:", np.array2string(idn.electrical["Kb"], precision=5))
    if args.segments != idn.segments:
        print(f"--segments {args.segments}: {idn.segments} used (a segment keeps at least {MIN_SEGMENT} samples)")
    if idn.physical is not None and idn.is_physical is None:
        k = int(np.argmax(np.abs(idn.physical - idn.estimate)))
        print(f"the consistent fit cannot be judged without error bars; its largest move is {idn.names[k][:60]}: "
              f"{idn.estimate[k]:.6g} -> {idn.physical[k]:.6g}")
    if idn.is_physical is not None:
        print("the estimate is " + ("physical: a consistent robot lies within every parameter's 95 % interval"
                                    if idn.is_physical else
                                    "NOT physical: no robot with positive masses and inertias lies within its intervals"))
        move = idn.physical_move
        if move is not None and idn.physical is not None and np.any(np.isfinite(move)):
            k = int(np.nanargmax(move))
            print(f"the consistent fit moved the estimate by at most {move[k]:.3g} standard errors ({idn.names[k][:60]}: "
                  f"{idn.estimate[k]:.6g} -> {idn.physical[k]:.6g})")
    stage = Staging(out, "identify")
    with stage as tmp:
        with open(tmp / OUTPUTS[0], "w", newline="", encoding="utf-8") as fh:
            csv.writer(fh).writerows(rows)
        _figure(idn, logs[0], args.accel, tmp / OUTPUTS[1])
    report(stage.written)
    return 0


def _figure(idn, log, acceleration: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    predicted, measured, t = idn.predict(log, acceleration=acceleration)
    fig, axes = plt.subplots(7, 1, figsize=(8, 12), sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(t, measured[:, j], ".", ms=1, label="measured (motor model)")
        ax.plot(t, predicted[:, j], ".", ms=0.5, label="predicted (Y_b theta_b)")
        ax.set_ylabel(f"tau{j + 1} [N m]")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Joint torques of the first log: measured and predicted by the estimate")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


__all__ = ["identify_verb"]
