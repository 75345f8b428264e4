"""Figures 3.5, 3.6, 3.7 and 3.9 of the thesis, regenerated with matplotlib (Agg)."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from biped_pin.io import atomic_path  # noqa: E402
from biped_pin.planners.cog_plan import CogPlan  # noqa: E402
from biped_pin.planners.gait import StepReferences  # noqa: E402


def _two(title_a: str, title_b: str) -> tuple[Figure, list]:
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    axes[0].set_title(title_a)
    axes[1].set_title(title_b)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("t [s]")
    return fig, list(axes)


def figure_3_5(plan: CogPlan) -> Figure:
    """a) x_cg, b) phi."""
    fig, (a, b) = _two("Fig. 3.5a  CoG position $x_{cg}$", r"Fig. 3.5b  foot angle $\phi$")
    a.plot(plan.time, plan.x_cg)
    a.set_ylabel("[m]")
    b.plot(plan.time, plan.phi)
    b.set_ylabel("[rad]")
    return fig


def figure_3_6(plan: CogPlan) -> Figure:
    """a) the control xdd_cg, b) xd_cg."""
    fig, (a, b) = _two(r"Fig. 3.6a  control $\ddot x_{cg}$", r"Fig. 3.6b  CoG velocity $\dot x_{cg}$")
    a.plot(plan.time, plan.xdd_cg)
    a.set_ylabel("[m/s$^2$]")
    b.plot(plan.time, plan.xd_cg)
    b.set_ylabel("[m/s]")
    return fig


def figure_3_7(plan: CogPlan) -> Figure:
    """Observer: a) x_cg vs its estimate, b) phi vs its estimate."""
    fig, (a, b) = _two(r"Fig. 3.7a  $x_{cg}$ (—) vs $\hat x_{cg}$ (- -)", r"Fig. 3.7b  $\phi$ (—) vs $\hat\phi$ (- -)")
    a.plot(plan.time, plan.x_cg, "-", plan.time, plan.estimate[:, 0], "--")
    a.set_ylabel("[m]")
    b.plot(plan.time, plan.phi, "-", plan.time, plan.estimate[:, 2], "--")
    b.set_ylabel("[rad]")
    return fig


def figure_3_9(refs: StepReferences) -> Figure:
    """a) y_cg(t), b) the swing foot's path z_p vs x_p."""
    fig, (a, b) = _two("Fig. 3.9a  trajectory of $y_{cg}$", "Fig. 3.9b  swing-foot trajectory")
    a.plot(refs.time, refs.cog[0][:, 1])
    a.set_ylabel("[m]")
    b.plot(refs.foot[0][:, 0], refs.foot[0][:, 1])
    b.set_xlabel("$x_p$ [m]")
    b.set_ylabel("$z_p$ [m]")
    return fig


def save(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Write a figure to ``path`` whole or not at all (temporary file, then rename)."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        plt.close(fig)
    return Path(path)


def chapter_3_figures(plan: CogPlan, refs: StepReferences, folder: str | os.PathLike[str]) -> list[Path]:
    """Write figures 3.5, 3.6, 3.7 and 3.9 as PNG files in ``folder``; returns their paths."""
    out = Path(folder)
    return [
        save(figure_3_5(plan), out / "fig_3_5.png"),
        save(figure_3_6(plan), out / "fig_3_6.png"),
        save(figure_3_7(plan), out / "fig_3_7.png"),
        save(figure_3_9(refs), out / "fig_3_9.png"),
    ]
