"""The plant interface behind every walk: the planned walk a plant runs, what it returns.

A plant takes the planned walk (one :class:`PlannedPhase` per phase of the
state machine, the joint references the robot's IK provider solved) and a
tracking law, simulates the robot, and returns a :class:`PlantRun`: what
happened, sample by sample, in the world frame. The walk engine logs it the
same way whatever the plant.

The plants that hold the soles are in :mod:`biped_pin.sim.held` (welded,
constrained, ideal), the MuJoCo contact plants in :mod:`biped_pin.sim.contact`
and :mod:`biped_pin.sim.contact_floating`; :mod:`biped_pin.sim.factory` resolves
a plant's name.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from biped_pin.control.base import Controller
from biped_pin.sim.motor import MotorBank
from biped_pin.sim.welded import JointTrajectory

Array = NDArray[np.float64]
Progress = Callable[[int, int], None] | None


@dataclass(frozen=True)
class PlannedPhase:
    """One phase of a planned walk.

    Attributes:
        state: Its state of Fig. 4.13.
        phase: ``"ss-right"``, ``"ss-left"`` or ``"ds"``.
        kind: ``"first"``, ``"middle"``, ``"final"`` (single supports) or ``"ds"``.
        start: Its start time in the walk [s].
        reference: Joint references, their times relative to ``start`` [s].
        cog_ref: The planner's point per reference sample, in the base frame [m] (n, 3).
        stance: The leg whose frame a welded robot's references are in: its single support's
            (None) or, in the thesis robot's double support, the next single support's leg.
    """

    state: int
    phase: str
    kind: str
    start: float
    reference: JointTrajectory
    cog_ref: Array
    stance: str | None = None

    @property
    def frame_leg(self) -> str:
        """The leg whose frame the references are in (the stance leg; "right" for a
        floating robot's double support, whose references are in the world).
        """
        if self.stance is not None:
            return self.stance
        return self.phase[3:] if self.phase.startswith("ss-") else "right"


@dataclass(frozen=True)
class PlantRun:
    """What a plant simulated, per sample (N), in the world frame where it applies.

    Attributes:
        time: [s]. step_index: the phase of each sample (index into the plan).
        q, qd, q_ref: configurations, velocities and references in the robot's coordinates.
        qdd: the accelerations the plant integrated at each sample [rad/s^2 or m/s^2] (N, nv).
        tau, voltage, current: actuated joints [N m, V, A]; NaN where there is no motor model.
        ground_force: total ground force on the robot [N] (N, 3), world.
        sole_force: the ground force on each sole, right then left [N] (N, 2, 3), world
            (NaN where the plant cannot split it).
        sole_cop: each sole's own centre of pressure on the floor, right then left [m]
            (N, 2, 3), world; NaN where that sole does not press or the plant cannot split.
        zmp: the ZMP on the floor [m] (N, 3), world.
        lifted: where no ZMP exists (the ground would have to pull).
        base_placement: world pose of the model's base (N, 4, 4).
        mirrored: the model is the world's mirror image in y (N,).
        failure: (time [s], what) of a blow-up the plant itself saw (MuJoCo's warnings),
            after which it stopped; None when it saw none. The verdict is ``diverged`` then.
        period_sole_force, period_sole_cop: each sole's force [N] and CoP [m] (N, 2, 3),
            world, over the control period that starts at each sample (the mean of the
            simulator's steps in it: :class:`~biped_pin.sim.contact_forces.PeriodWrench`);
            None where the plant does not step within a period (the log holds NaN).
    """

    time: Array
    step_index: NDArray[np.int64]
    q: Array
    qd: Array
    qdd: Array
    q_ref: Array
    tau: Array
    voltage: Array
    current: Array
    ground_force: Array
    sole_force: Array
    sole_cop: Array
    zmp: Array
    lifted: NDArray[np.bool_]
    base_placement: Array
    mirrored: NDArray[np.bool_]
    failure: tuple[float, str] | None = None
    period_sole_force: Array | None = None
    period_sole_cop: Array | None = None


class Plant(Protocol):
    """A simulated robot that runs a planned walk under a tracking law."""

    name: str
    bases: tuple[str, ...]  # the base models it simulates

    def run(self, biped, phases: Sequence[PlannedPhase], controller: Controller | str,
            motors: MotorBank | None, dt: float, progress: Progress = None) -> PlantRun:
        """Simulate the walk at control period ``dt`` [s]."""


def world_points(points: Array, base_placement: Array, mirrored: NDArray[np.bool_]) -> Array:
    """Points in the base frame (N, ..., 3) to the world, sample by sample [m]: y negated
    where the model is mirrored (left stance), then the base's placement.
    """
    P = np.array(points, dtype=float)
    P[..., 1] *= np.where(mirrored, -1.0, 1.0).reshape((-1,) + (1,) * (P.ndim - 2))
    R, t = base_placement[:, :3, :3], base_placement[:, :3, 3]
    if P.ndim == 3:
        R, t = R[:, None], t[:, None, :]
    # R p + t written out: elementwise, in a fixed order (no BLAS, whose kernels differ by machine).
    return P[..., 0:1] * R[..., :, 0] + P[..., 1:2] * R[..., :, 1] + P[..., 2:3] * R[..., :, 2] + t


__all__ = ["PlannedPhase", "Plant", "PlantRun", "Progress", "world_points"]
