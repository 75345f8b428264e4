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

from biped_pin.params import JOINT_NAMES, THESIS_PARAMS, BipedParams  # noqa: E402
from biped_pin.simulate import StepLog  # noqa: E402
from planners._io import write_text  # noqa: E402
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


def chapter_4_figures(logs: Mapping[str, StepLog], folder: str | os.PathLike[str],
                      params: BipedParams | None = None) -> list[Path]:
    """Write Figs. 4.4-4.11 (PNG) and ``tracking.md`` (the table) into ``folder``."""
    out = Path(folder)
    paths = [save(joint_figure(logs, j), out / f"fig_4_{j + 4}.png") for j in range(7)]
    paths.append(save(reaction_torque_figure(logs, params), out / "fig_4_11.png"))
    paths.append(write_text(out / "tracking.md", tracking_table(logs)))
    return paths


def walk_figures(log, folder: str | os.PathLike[str], params: BipedParams | None = None) -> list[Path]:
    """Figures of a :class:`~biped_pin.walk.WalkLog`: joint tracking, CoG/CoM/ZMP in the world,
    and the reaction torque with its limits. Returns the PNG paths.
    """
    p = THESIS_PARAMS if params is None else params
    out = Path(folder)
    fig, axes = plt.subplots(7, 1, figsize=(10, 12), sharex=True, constrained_layout=True)
    for j, ax in enumerate(axes):
        ax.plot(log.time, log.q_d[:, j], "--", lw=1, label="$q_d$")
        ax.plot(log.time, log.q[:, j], "-", lw=1, label="$q$")
        ax.set_ylabel(f"$q_{j + 1}$ [rad]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"joint tracking over the walk ({log.controller}); model coordinates, mirrored after each swap")
    axes[-1].set_xlabel("t [s]")
    paths = [save(fig, out / "walk_joints.png")]

    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 6), sharex=True, constrained_layout=True)
    cog = log.landmark("torso_point")
    for ax, k, label in ((a, 0, "x"), (b, 1, "y")):
        ax.plot(log.time, cog[:, k], label="torso point")
        ax.plot(log.time, log.com_world[:, k], label="centre of mass")
        ax.plot(log.time, log.zmp_world[:, k], lw=0.8, label="ZMP")
        ax.plot(log.time, log.stance_placement[:, k, 3], "k:", label="stance ankle")
        ax.set_ylabel(f"world {label} [m]")
        ax.grid(True, alpha=0.3)
    a.legend(fontsize=8)
    a.set_title("CoG, CoM and ZMP in the world")
    b.set_xlabel("t [s]")
    paths.append(save(fig, out / "walk_cog_zmp.png"))

    fig, ax = plt.subplots(figsize=(10, 4), constrained_layout=True)
    ax.plot(log.time, log.reaction_torque, label=r"$\tau_R = \tau_1$")
    fz = p.total_mass * p.gravity
    ax.axhline(p.foot_length / 2 * fz, color="k", ls=":", label="static limits $\\pm (L/2) M g$")
    ax.axhline(-p.foot_length / 2 * fz, color="k", ls=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[N m]")
    ax.set_title("reaction torque at the stance ankle")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    paths.append(save(fig, out / "walk_reaction_torque.png"))
    return paths
