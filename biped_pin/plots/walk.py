"""Figures 4.4-4.11 of the thesis and the tracking table, from step logs."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from biped_pin.io import write_text  # noqa: E402
from biped_pin.plots.chapter3 import save  # noqa: E402
from biped_pin.robot.params import JOINT_NAMES, THESIS_PARAMS, BipedParams  # noqa: E402
from biped_pin.sim.welded import StepLog  # noqa: E402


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


def chapter_4_figures(logs: Mapping[str, StepLog], folder: str | os.PathLike[str],
                      params: BipedParams | None = None) -> list[Path]:
    """Write Figs. 4.4-4.11 (PNG) and ``tracking.md`` (the table) into ``folder``."""
    out = Path(folder)
    paths = [save(joint_figure(logs, j), out / f"fig_4_{j + 4}.png") for j in range(7)]
    paths.append(save(reaction_torque_figure(logs, params), out / "fig_4_11.png"))
    paths.append(write_text(out / "tracking.md", tracking_table(logs)))
    return paths


def verdicted(fig: Figure, log) -> Figure:
    """The figure titled with the walk's verdict (its log ends there); a short log's
    samples drawn as points, so that a walk failing at once still shows its one sample.
    """
    end = "" if log.walks else "; the walk, and these plots, end there"
    fig.suptitle(f"verdict: {log.verdict_line()}{end}", fontsize=9)
    if log.time.size < 20:
        for ax in fig.axes:
            for line in ax.get_lines():
                if np.size(line.get_xdata()) <= log.time.size:  # the log's, not a limit drawn across the axes
                    line.set_marker("o")
    return fig


def walk_figures(log, folder: str | os.PathLike[str], params: BipedParams | None = None) -> list[Path]:
    """Figures of any robot's :class:`~biped_pin.gait.log.WalkLog`: joint tracking, CoG/CoM/ZMP in the
    world with the soles, the ZMP margins, and (the thesis robot) the reaction torque with its limits,
    each titled with the verdict. Returns the PNG paths.
    """
    p = THESIS_PARAMS if params is None else params
    out = Path(folder)
    thesis = log.robot == "thesis"
    if thesis:
        fig, axes = plt.subplots(7, 1, figsize=(10, 12), sharex=True, constrained_layout=True)
        for j, ax in enumerate(axes):
            ax.plot(log.time, log.q_ref[:, j], "--", lw=1, label="$q_d$")
            ax.plot(log.time, log.q[:, j], "-", lw=1, label="$q$")
            ax.set_ylabel(f"$q_{j + 1}$ [rad]")
            ax.grid(True, alpha=0.3)
        axes[0].legend(loc="upper right")
        axes[0].set_title(f"joint tracking over the walk ({log.controller}); model coordinates, mirrored after each swap")
        axes[-1].set_xlabel("t [s]")
    else:
        fig, axes = plt.subplots(1, 1, figsize=(10, 4), constrained_layout=True)
        axes.plot(log.time, np.abs(log.tracking_error()).max(axis=1))
        axes.set_yscale("log")
        axes.set_ylabel("max |q - q_ref| over the joints [rad]")
        axes.set_xlabel("t [s]")
        axes.set_title(f"{log.robot}: joint tracking ({log.controller}, {log.plant} plant)")
        axes.grid(True, alpha=0.3)
    paths = [save(verdicted(fig, log), out / "walk_joints.png")]

    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 6), sharex=True, constrained_layout=True)
    for ax, k, label in ((a, 0, "x"), (b, 1, "y")):
        ax.plot(log.time, log.cog_ref[:, k], label="torso point (planned)" if thesis else "CoM (planned)")
        ax.plot(log.time, log.com[:, k], label="centre of mass")
        ax.plot(log.time, log.zmp[:, k], lw=0.8, label="ZMP")
        ax.plot(log.time, log.sole_placement[:, 0, k, 3], "k:", lw=0.8, label="right sole")
        ax.plot(log.time, log.sole_placement[:, 1, k, 3], "k--", lw=0.8, label="left sole")
        ax.set_ylabel(f"world {label} [m]")
        ax.grid(True, alpha=0.3)
    a.legend(fontsize=8)
    a.set_title(f"{log.robot}: CoG, CoM and ZMP in the world")
    b.set_xlabel("t [s]")
    paths.append(save(verdicted(fig, log), out / "walk_cog_zmp.png"))

    fig, ax = plt.subplots(figsize=(10, 4), constrained_layout=True)
    finite = np.isfinite(log.zmp_margin)
    ax.plot(log.time[finite], log.sagittal_margin[finite] * 1e3, label="sagittal (heel, toe)")
    ax.plot(log.time[finite], log.lateral_margin[finite] * 1e3, label="lateral (sides)")
    ax.plot(log.time[finite], log.zmp_margin[finite] * 1e3, "k", lw=0.8, label="support polygon")
    ax.axhline(0, color="r", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("ZMP margin [mm]")
    ax.set_title(f"{log.robot}: the ZMP inside the real support polygon (negative: outside)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    paths.append(save(verdicted(fig, log), out / "walk_margins.png"))
    if not thesis:
        return paths

    fig, ax = plt.subplots(figsize=(10, 4), constrained_layout=True)
    ax.plot(log.time, log.tau[:, 0], label=r"$\tau_R = \tau_1$")
    fz = p.total_mass * p.gravity
    ax.axhline(p.foot_length / 2 * fz, color="k", ls=":", label="static limits $\\pm (L/2) M g$")
    ax.axhline(-p.foot_length / 2 * fz, color="k", ls=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[N m]")
    ax.set_title("reaction torque at the stance ankle")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    paths.append(save(verdicted(fig, log), out / "walk_reaction_torque.png"))
    return paths
