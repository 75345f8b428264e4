"""Figures 4.4-4.11 of the thesis and the tracking table, from step logs."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from biped_pin.params import JOINT_NAMES, THESIS_PARAMS, BipedParams  # noqa: E402
from biped_pin.simulate import StepLog  # noqa: E402
from planners.figures import save  # noqa: E402


def joint_figure(logs: Mapping[str, StepLog], joint: int) -> Figure:
    """Figs. 4.4-4.10: joint ``joint`` (0-based), desired (- -) vs simulated (—), one panel per law."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True, constrained_layout=True)
    for ax, log in zip(axes.ravel(), logs.values()):
        ax.plot(log.time, log.q_d[:, joint], "--", label="$q_d$")
        ax.plot(log.time, log.q[:, joint], "-", label="$q$")
        ax.set_title(log.controller)
        ax.set_ylabel(f"$q_{joint + 1}$ [rad]")
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    axes[0, 0].legend()
    fig.suptitle(f"Fig. 4.{joint + 4}  joint {joint + 1} ({JOINT_NAMES[joint]})")
    return fig


def reaction_torque_figure(logs: Mapping[str, StepLog], params: BipedParams | None = None) -> Figure:
    """Fig. 4.11: the reaction torque tau_R = tau_1 (3.5) with its limits d_min F_z, d_max F_z."""
    p = THESIS_PARAMS if params is None else params
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for log in logs.values():
        ax.plot(log.time, log.ankle_torque, label=log.controller)
    any_log = next(iter(logs.values()))
    fz = any_log.ground_force[:, 2]
    ax.plot(any_log.time, p.foot_length / 2 * fz, "k:", label="limits $\\pm (L/2) F_z$")
    ax.plot(any_log.time, -p.foot_length / 2 * fz, "k:")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\tau_R = \tau_1$ [N m]")
    ax.set_title(r"Fig. 4.11  reaction torque $\tau_R$")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def tracking_table(logs: Mapping[str, StepLog]) -> str:
    """Markdown table of RMS and maximum tracking error per joint per law [mrad]."""
    head = "| law | " + " | ".join(f"q{j + 1} RMS / max" for j in range(7)) + " | ZMP margin min [mm] |"
    lines = [head, "|" + "---|" * 9]
    for log in logs.values():
        e = log.tracking_error()
        rms, mx = np.sqrt((e**2).mean(axis=0)) * 1e3, np.abs(e).max(axis=0) * 1e3
        cells = " | ".join(f"{a:.2f} / {b:.2f}" for a, b in zip(rms, mx))
        lines.append(f"| {log.controller} | {cells} | {log.zmp_margin.min() * 1e3:.1f} |")
    return "\n".join(lines) + "\n"


def _write_text(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def chapter_4_figures(logs: Mapping[str, StepLog], folder: str | os.PathLike[str],
                      params: BipedParams | None = None) -> list[Path]:
    """Write Figs. 4.4-4.11 (PNG) and ``tracking.md`` (the table) into ``folder``."""
    out = Path(folder)
    paths = [save(joint_figure(logs, j), out / f"fig_4_{j + 4}.png") for j in range(7)]
    paths.append(save(reaction_torque_figure(logs, params), out / "fig_4_11.png"))
    paths.append(_write_text(out / "tracking.md", tracking_table(logs)))
    return paths
