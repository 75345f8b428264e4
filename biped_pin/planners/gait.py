"""One single-support step's Cartesian references (Fig. 4.2, first block).

The torso point ("CoG") moves along x by the pendulum plan, along y by the
line (3.36), at a constant height; the swing foot moves along x by (3.40) and
up and down by the parabola (3.41); torso and foot pitch stay zero (the
flat-ground case of (2.37)-(2.38)). Positions are in the stance-sole frame [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_pin.checks import check_fields
from biped_pin.errors import InvalidDesign, UnreachableStep
from biped_pin.planners.cog_plan import CogPlan, steps_in
from biped_pin.planners.trajectories import quintic_blend, swing_height

Array = NDArray[np.float64]

FOOT_LENGTH = 0.34
"""Sole length along x, centred on the ankle [m]. The thesis gives none. The
pendulum plan of section 3.4 with Table 3.1 (|u| <= 1 m/s^2 from x0 to xf)
puts the ZMP 0.160 m behind and 0.105 m ahead of the ankle: the saturated
step of u at t = 0 excites the undamped foot spring (12.2 rad/s). 0.34 m holds
that with 1 cm to spare at the heel (docs/errata.md)."""
FOOT_WIDTH = 0.10
"""Sole width along y, centred on the ankle [m]. Not in the thesis."""


@dataclass(frozen=True)
class Gait:
    """Parameters of one step (Table 4.2 and section 3.4).

    Attributes:
        duration: Single-support duration [s] (Table 4.2: 2).
        step_length: Swing-foot travel along x during the step [m] (Table 4.2: 0.3);
            negative for a step backwards.
        apex_height: Maximum swing-sole height h [m] (Table 4.2: 0.04).
        cog_height: Torso-point height above the stance sole, constant [m].
        foot_start: Swing sole's x at the start [m]; the end is foot_start + step_length.
        cog_y_start: Torso point's y at the start [m] (3.36).
        cog_y_end: Torso point's y at the end [m] (3.36).
        foot_z_start: Swing sole's height at the start [m] (3.41).
        foot_z_end: Swing sole's height at the end [m] (3.41).
        torso_pitch_start: phi_x at the start [rad], blended by w to ``torso_pitch_end``.
        torso_pitch_end: phi_x at the end [rad] (0: the flat-ground case (2.37)).
        foot_pitch_start: phi_p at the start [rad], blended by w to ``foot_pitch_end``.
        foot_pitch_end: phi_p at the end [rad] (0: (2.38)).
        leg_length: Hip-to-ankle reach of a leg, l1 + l2 [m], for the reach check.
        hip_height: Height of the hips above the ankles of a flat foot on the
            floor, for the reach check [m] (0.5855 m at the thesis's q0).
    """

    duration: float = 2.0
    step_length: float = 0.3
    apex_height: float = 0.04
    cog_height: float = 0.79
    foot_start: float = -0.15
    cog_y_start: float = 0.0835
    cog_y_end: float = 0.0
    leg_length: float = 0.6
    hip_height: float = 0.5855
    foot_z_start: float = 0.0
    foot_z_end: float = 0.0
    torso_pitch_start: float = 0.0
    torso_pitch_end: float = 0.0
    foot_pitch_start: float = 0.0
    foot_pitch_end: float = 0.0

    def __post_init__(self) -> None:
        check_fields(self, ("duration", "apex_height", "cog_height", "leg_length", "hip_height"), "gait", InvalidDesign)
        check_fields(self, ("step_length", "foot_start", "cog_y_start", "cog_y_end", "foot_z_start", "foot_z_end",
                            "torso_pitch_start", "torso_pitch_end", "foot_pitch_start", "foot_pitch_end"),
                     "gait", InvalidDesign, positive=False)


@dataclass(frozen=True)
class StepReferences:
    """Sampled Cartesian references of one step; each array has shape (N,).

    ``cog`` and ``foot`` hold (position, velocity, acceleration) stacks:
    ``cog[k]`` has shape (N, 4) for (x, y, z, pitch) and ``foot[k]`` shape (N, 3)
    for (x, z, pitch), k = 0, 1, 2 [m, m/s, m/s^2; rad, rad/s, rad/s^2].
    """

    time: Array
    cog: tuple[Array, Array, Array]
    foot: tuple[Array, Array, Array]


def step_references(gait: Gait, plan: CogPlan, foot_form: str = "apex_max") -> StepReferences:
    """References of one step, sampled at the plan's times.

    The hips are taken above the torso point (torso upright, (2.37)); a swing
    ankle farther from its hip than ``leg_length`` at any sample is unreachable.

    Raises:
        InvalidDesign: The plan does not span the gait's duration.
        UnreachableStep: The swing foot leaves the leg's reach.
    """
    t = plan.time
    n = steps_in(gait.duration, float(t[1] - t[0])) if t.size > 1 else 0
    if t.size != n + 1 or abs(t[-1] - gait.duration) > 1e-9:
        raise InvalidDesign(f"plan spans {t[-1]} s, the gait's single support lasts {gait.duration} s")
    T = gait.duration
    w, wd, wdd = quintic_blend(t, T)  # one blend for every straight move, as line() would compute it

    def move(start: float, end: float) -> tuple[Array, Array, Array]:
        d = end - start
        return start + d * w, d * wd, d * wdd

    y = move(gait.cog_y_start, gait.cog_y_end)
    fx = move(gait.foot_start, gait.foot_start + gait.step_length)
    fz = swing_height(t, T, gait.foot_z_start, gait.foot_z_end, gait.apex_height, foot_form)
    phx = move(gait.torso_pitch_start, gait.torso_pitch_end)
    php = move(gait.foot_pitch_start, gait.foot_pitch_end)
    zero = np.zeros_like(t)
    reach = np.hypot(fx[0] - plan.x_cg, gait.hip_height - fz[0])
    worst = int(np.argmax(reach))
    if reach[worst] > gait.leg_length:
        raise UnreachableStep(
            f"at t = {t[worst]:.3f} s the swing ankle is {reach[worst]:.3f} m from its hip, the leg reaches "
            f"{gait.leg_length:.3f} m (step_length = {gait.step_length} m, foot_start = {gait.foot_start} m)"
        )
    cog_pos = np.column_stack([plan.x_cg, y[0], np.full_like(t, gait.cog_height), phx[0]])
    cog_vel = np.column_stack([plan.xd_cg, y[1], zero, phx[1]])
    cog_acc = np.column_stack([plan.xdd_cg, y[2], zero, phx[2]])
    foot = tuple(np.column_stack([fx[k], fz[k], php[k]]) for k in range(3))
    return StepReferences(time=t, cog=(cog_pos, cog_vel, cog_acc), foot=foot)  # type: ignore[arg-type]
