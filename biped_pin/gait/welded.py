"""The planned walk of the thesis robot, section 4.2.2: its single supports in the stance frame.

A periodic walk from the thesis's numbers (docs/gait.md has the derivation):
the torso point sweeps from -a to +a about the stance ankle in each single
support, the swing foot travels from the previous footprint to the next, and
the change of base is instantaneous (or, with ``ds_duration``, a held double
support follows it). Continuity of the CoG across a change of
base needs a footprint spacing s = 2a; Table 4.2's "longitud de paso" of 0.3 m
is the swing foot's travel per step, 2s (a stride), so s = 0.15 m and
a = 0.075 m, 5 mm short of section 3.4's 0.08 m. The first step starts from
(4.15) and the final step returns to it, as states 3 and 6 say. Each phase's
references are solved by the closed-form IK (2.8)-(2.38) with its rates.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from biped_pin.errors import InvalidParameter
from biped_pin.gait.params import WalkGait
from biped_pin.gait.state_machine import STEP_STATES, StepStateMachine
from biped_pin.kinematics.closed_form import task_position
from biped_pin.planners import Gait, SpringFootPendulum, observer_gains, plan_cog_x, state_feedback_gains, step_references
from biped_pin.robot.thesis import BipedRobot
from biped_pin.sim.plant import PlannedPhase
from biped_pin.sim.welded import JointTrajectory, joint_trajectory


def phase_gait(robot: BipedRobot, g: WalkGait, kind: str, z_cg: float) -> tuple[Gait, float]:
    """The single-support Gait (planners) and the CoG target [m] of one phase."""
    p = robot.params
    if p is None:
        raise InvalidParameter("the thesis walk needs a robot with known parameters (load_robot(params=...))")
    l3 = p.pelvis.length
    s, a, dy = g.advance, g.cog_sweep, g.lateral_shift
    start = task_position(robot.q0)  # the posture (4.15): x_cg, y, z, phx, x_p, z_p, php
    common = dict(duration=g.duration, apex_height=g.apex_height, cog_height=z_cg,
                  leg_length=p.shin.length + p.thigh.length,
                  hip_height=z_cg - p.torso.length - p.foot.length)
    if kind == "first":
        gait = Gait(foot_start=float(start[4]), step_length=s - float(start[4]), cog_y_start=float(start[1]),
                    cog_y_end=l3 - dy, foot_z_start=float(start[5]), torso_pitch_start=float(start[3]),
                    foot_pitch_start=float(start[6]), **common)
        return gait, a
    if kind == "middle":
        return Gait(foot_start=-s, step_length=2 * s, cog_y_start=l3 + dy, cog_y_end=l3 - dy, **common), a
    gait = Gait(foot_start=-s, step_length=float(start[4]) + s, cog_y_start=l3 + dy, cog_y_end=float(start[1]),
                foot_z_end=float(start[5]), torso_pitch_end=float(start[3]), foot_pitch_end=float(start[6]), **common)
    return gait, float(start[0])


class _SagittalPlan:
    """A LIPM plan of the torso point along x in one single support, read as a CogPlan."""

    def __init__(self, time: np.ndarray, x: np.ndarray, xd: np.ndarray, xdd: np.ndarray):
        self.time, self.x_cg, self.xd_cg, self.xdd_cg = time, x, xd, xdd
        self.state = np.column_stack([x, xd, np.zeros_like(x), np.zeros_like(x)])


def _lipm_step(robot: BipedRobot, x0: float, x_target: float, duration: float, dt: float,
               height: float) -> _SagittalPlan:
    """The torso point from x0 to x_target [m] at rest, its ZMP held in the stance sole
    (heel to toe, 10 mm in) with the reference blended across it: the LIPM planners'
    sagittal plan of one thesis step (the torso point as the LIPM's mass, as the thesis's
    own pendulum takes it).
    """
    from biped_pin.planners.footsteps import Support
    from biped_pin.planners.lipm_mpc import plan_lipm, resample

    P = robot.support_polygon("right")
    sole = np.array([[P[:, 0].max(), 1.0], [P[:, 0].min(), 1.0], [P[:, 0].min(), -1.0], [P[:, 0].max(), -1.0]])
    sup = [Support(0.0, duration, "ds", sole, np.array([x0, 0.0]), np.array([x_target, 0.0]))]
    g = float(np.linalg.norm(robot.model.gravity.linear))
    plan = plan_lipm(sup, height, g=g, start=np.array([x0, 0.0]))
    t = np.arange(int(round(duration / dt)) + 1, dtype=float) * dt
    r = resample(plan, t)
    return _SagittalPlan(t, r.com[:, 0], r.vel[:, 0], r.acc[:, 0])


@functools.lru_cache(maxsize=64)
def _design(pendulum: SpringFootPendulum, poles: tuple[float, ...], observer_poles: tuple[float, ...]):
    return state_feedback_gains(pendulum, poles), observer_gains(pendulum, observer_poles)


def _gains(pendulum: SpringFootPendulum, poles: tuple[float, ...], observer_poles: tuple[float, ...]):
    """The pole placements (3.28) of a pendulum, designed once per (pendulum, poles): a sweep's
    walks share them. Copies, so that no caller can change the cached gains.
    """
    k, ell = _design(pendulum, poles, observer_poles)
    return k.copy(), ell.copy()


def plan_welded(robot: BipedRobot, machine: StepStateMachine, gait: WalkGait, dt: float,
                pendulum: SpringFootPendulum, poles: Sequence[float], observer_poles: Sequence[float],
                planner: str = "thesis") -> list[PlannedPhase]:
    """The phases of the thesis walk, their references in each stance frame.

    The state machine is advanced through the walk; its transitions are the walk's.
    ``planner``: the spring-foot pendulum of section 3.4 (``"thesis"``), or the
    ZMP-constrained LIPM QP sagittally (``"mpc"``: each step from rest to rest, the ZMP
    held heel to toe; the lateral motion the thesis's quintic either way). Preview
    control is not offered here: it has no terminal condition, and the thesis's
    instantaneous change of base needs each step to end where the next one starts.

    ``gait.ds_duration`` > 0 adds a double support at each change of base: the next
    step's first posture held that long, both soles on the floor, in the new stance's
    frame (the thesis's change of base is instantaneous, 0).

    Raises:
        InvalidParameter: A first or last double support (the walk starts and ends
            standing), or a double support that is not a whole number of ``dt``.
        UnreachableStep, UnreachableTarget: The gait asks more than the legs reach.
    """
    if gait.first_ds is not None or gait.last_ds is not None:
        raise InvalidParameter(f"gait first_ds = {gait.first_ds}, last_ds = {gait.last_ds}: the thesis robot starts and "
                               "ends standing on both feet, its double supports are those at its changes of base "
                               "(ds_duration); expected None and None")
    ds = float(gait.ds_duration)
    if ds > 0 and (abs(round(ds / dt) * dt - ds) > 1e-9 * ds or dt > ds):
        raise InvalidParameter(f"gait ds_duration = {ds} s is not a whole number of the plan's {dt} s steps")
    k_fb, l_obs = _gains(pendulum, tuple(poles), tuple(observer_poles))
    z_cg = float(task_position(robot.q0)[2])
    steps = [(st, *STEP_STATES[st]) for st in machine.sequence() if st in STEP_STATES]
    phases: list[PlannedPhase] = []
    x_state = None  # the pendulum's state, carried across a change of base
    t_offset = 0.0
    for state, kind, leg in steps:
        gph, x_target = phase_gait(robot, gait, kind, z_cg)
        if x_state is None:
            x0 = pendulum.equilibrium(float(task_position(robot.q0)[0]))
        else:
            x0 = np.array([x_state[0] - gait.advance, x_state[1], 0.0, 0.0])
            x0[2] = pendulum.equilibrium(x0[0])[2]
        if planner == "thesis":
            plan = plan_cog_x(pendulum, k_fb, l_obs, x0=x0, xf=[x_target, 0, 0, 0], duration=gait.duration, dt=dt,
                              u_max=gait.cog_bound)
        else:
            plan = _lipm_step(robot, float(x0[0]), x_target, gait.duration, dt, z_cg)  # type: ignore[assignment]
        refs = step_references(gph, plan)
        jt = joint_trajectory(refs, params=robot.params)
        if phases and ds > 0:
            # A double support after the change of base: both soles on the floor, the next
            # step's first posture held in its stance frame (the CoG is between the feet).
            n = int(round(ds / dt))
            held = np.repeat(jt.q[:1], n + 1, axis=0)
            zero = np.zeros_like(held)
            phases.append(PlannedPhase(machine.state, "ds", "ds", t_offset,
                                       JointTrajectory(np.arange(n + 1, dtype=np.float64) * dt, held, zero, zero.copy()),
                                       np.repeat(refs.cog[0][:1, :3], n + 1, axis=0), stance=leg))
            t_offset += n * dt
        while machine.state != state:
            machine.advance(t_offset)
        phases.append(PlannedPhase(state, f"ss-{leg}", kind, t_offset, jt, refs.cog[0][:, :3].copy()))
        t_offset += gait.duration
        x_state = plan.state[-1]
        if kind != "final":
            machine.advance(t_offset)  # the change of base
    while not machine.finished:
        machine.advance(t_offset)
    return phases


__all__ = ["phase_gait", "plan_welded"]
