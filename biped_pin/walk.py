"""The step state machine of Fig. 4.13 and multi-step walks, section 4.2.2.

A periodic walk from the thesis's numbers (docs/gait.md has the derivation):
the torso point sweeps from -a to +a about the stance ankle in each single
support, the swing foot travels from the previous footprint to the next, and
the change of base is instantaneous. Continuity of the CoG across a change of
base needs a footprint spacing s = 2a; Table 4.2's "longitud de paso" of 0.3 m
is the swing foot's travel per step, 2s (a stride), so s = 0.15 m and
a = 0.075 m, 5 mm short of section 3.4's 0.08 m. The first step starts from
(4.15) and the final step returns to it, as states 3 and 6 say.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped_pin.control.base import Controller
from biped_pin.control.gains import thesis_controllers
from biped_pin.errors import InvalidInput, InvalidParameter
from biped_pin.ik import task_position
from biped_pin.model import BipedRobot
from biped_pin.motor import MotorBank
from biped_pin.simulate import StepLog, joint_trajectory, simulate_step
from biped_pin.support import LANDMARK_NAMES, RIGHT_STANCE_AT_ORIGIN, Stance, landmarks, swap_support
from planners import (
    THESIS_OBSERVER_POLES,
    THESIS_POLES,
    Gait,
    SpringFootPendulum,
    observer_gains,
    plan_cog_x,
    state_feedback_gains,
    step_references,
)
from planners._checks import check_fields
from planners._io import atomic_path

Array = NDArray[np.float64]

STATE_NAMES = {
    0: "initial posture; parameters and the number of steps set",
    1: "first step, right leg in support",
    2: "change of base (double support): left leg in support, counter + 1",
    3: "final step, left leg in support, back to the initial posture",
    4: "step, left leg in support",
    5: "change of base: right leg in support, counter + 1",
    6: "final step, right leg in support, back to the initial posture",
    7: "step, right leg in support",
    8: "change of base: left leg in support, counter + 1",
}
"""The states of Fig. 4.13, in the thesis's words."""

STEP_STATES = {1: ("first", "right"), 3: ("final", "left"), 4: ("middle", "left"),
               6: ("final", "right"), 7: ("middle", "right")}
SWAP_STATES = (2, 5, 8)


@dataclass
class StepStateMachine:
    """Fig. 4.13 as an explicit machine: ``advance()`` moves to the next state.

    Attributes:
        n_steps: The number of steps set in state 0 (changes of base to make).
        state: The current state, 0-8.
        counter: The step counter of states 2, 5 and 8.
        transitions: (time [s], from, to) for every transition taken.
        finished: True once the machine is back in state 0 after a final step.
    """

    n_steps: int
    state: int = 0
    counter: int = 0
    transitions: list[tuple[float, int, int]] = field(default_factory=list)
    finished: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.n_steps, (int, np.integer)) or self.n_steps < 1:
            raise InvalidParameter(f"n_steps = {self.n_steps!r}, expected a whole number >= 1")

    def next_state(self) -> int:
        """The state Fig. 4.13 leads to from the current one."""
        s = self.state
        if s == 0:
            return 1
        if s in (1, 4, 7):
            return {1: 2, 4: 5, 7: 8}[s]
        if s in (3, 6):
            return 0
        # 2, 5, 8: the counter was just incremented on entering; compare it.
        if s in (2, 8):
            return 3 if self.counter == self.n_steps else 4
        return 6 if self.counter == self.n_steps else 7  # s == 5

    def advance(self, t: float) -> int:
        """Take the next transition at time t [s]; returns the new state."""
        if self.finished:
            raise InvalidInput("the walk is over: the machine is back in state 0")
        new = self.next_state()
        if self.state in (3, 6):
            self.finished = True
        if new in SWAP_STATES:
            self.counter += 1
        self.transitions.append((float(t), self.state, new))
        self.state = new
        return new

    def sequence(self) -> list[int]:
        """The states a walk of ``n_steps`` visits, without changing this machine."""
        m = StepStateMachine(self.n_steps)
        seq = [0]
        while not m.finished:
            seq.append(m.advance(0.0))
        return seq


@dataclass(frozen=True)
class WalkGait:
    """Parameters of a periodic walk (Table 4.2, section 3.4).

    Attributes:
        duration: Single-support duration [s] (Table 4.2: 2).
        stride: The swing foot's travel in one step [m] (Table 4.2's 0.3 m
            "longitud de paso"). The footprints are stride / 2 apart.
        apex_height: Swing-sole apex [m] (Table 4.2: 0.04).
        lateral_shift: Torso-point travel towards the stance foot about the
            pelvis centre [m]: it goes from l3 + shift to l3 - shift in a middle step.
    """

    duration: float = 2.0
    stride: float = 0.3
    apex_height: float = 0.04
    lateral_shift: float = 0.04

    def __post_init__(self) -> None:
        check_fields(self, ("duration", "stride", "apex_height", "lateral_shift"), "gait", InvalidParameter)

    @property
    def advance(self) -> float:
        """Footprint spacing s = stride / 2: how far the robot moves per step [m]."""
        return self.stride / 2

    @property
    def cog_sweep(self) -> float:
        """a = s / 2: the torso point goes from -a to +a about the stance ankle [m]."""
        return self.advance / 2


@dataclass(frozen=True)
class WalkLog:
    """A simulated walk, every sample of every single support, in order.

    Attributes:
        time: [s], (N,), strictly increasing across steps (each change of base
            is instantaneous; the first sample of a step repeats the time of the
            last sample of the previous one and is dropped).
        q: model configuration [rad] (N, 7); qd [rad/s].
        q_d: joint references [rad] (N, 7).
        tau, voltage, current: [N m], [V], [A], (N, 7).
        reaction_torque: tau_1 = tau_R (3.5) [N m], (N,).
        stance_leg: "right" or "left" per sample, (N,).
        state: the state machine's state per sample, (N,).
        step_index: which single support the sample belongs to, (N,).
        stance_placement: world pose of the stance sole per sample, (N, 4, 4).
        zmp_world: the ZMP in world coordinates [m], (N, 3).
        zmp_margin: sagittal ZMP margin on the stance sole [m], (N,).
        lateral_margin: lateral ZMP margin [m], (N,).
        landmark_names: names of ``landmarks`` columns.
        landmarks: world positions of joints, soles and torso point [m], (N, L, 3).
        com_world: whole-body centre of mass [m], (N, 3).
        cog_ref_world: the torso-point reference in the world [m], (N, 3).
        transitions: (time, from, to) of the state machine, (T, 3).
        controller: the law's name.
    """

    time: Array
    q: Array
    qd: Array
    q_d: Array
    tau: Array
    voltage: Array
    current: Array
    reaction_torque: Array
    stance_leg: NDArray[np.str_]
    state: NDArray[np.int64]
    step_index: NDArray[np.int64]
    stance_placement: Array
    zmp_world: Array
    zmp_margin: Array
    lateral_margin: Array
    landmark_names: NDArray[np.str_]
    landmarks: Array
    com_world: Array
    cog_ref_world: Array
    transitions: Array
    controller: str

    def landmark(self, name: str) -> Array:
        """World trajectory of one landmark (``"torso_point"``, ``"left_sole"``, ...) [m], (N, 3)."""
        names = list(self.landmark_names)
        if name not in names:
            raise InvalidInput(f"no landmark {name!r}; expected one of {names}")
        return self.landmarks[:, names.index(name)]

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the log as .npz, whole or not at all."""
        arrays: dict[str, Array] = {k: np.asarray(v) for k, v in self.__dict__.items()}
        with atomic_path(path, suffix=".npz") as tmp:
            np.savez_compressed(tmp, **arrays)  # type: ignore[arg-type]
        return Path(path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> WalkLog:
        """Read a log written by :meth:`save`."""
        try:
            with np.load(path, allow_pickle=False) as z:
                kw = {k: z[k] for k in cls.__dataclass_fields__}
        except (OSError, KeyError, ValueError) as exc:
            raise InvalidInput(f"{path}: not a walk log ({exc})") from exc
        kw["controller"] = str(kw["controller"])
        return cls(**kw)

    def save_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the main signals as a flat CSV (one row per sample), whole or not at all."""
        with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            cog = self.landmark("torso_point")
            w.writerow(["time_s", "state", "step", "stance_leg"]
                       + [f"q{j + 1}_rad" for j in range(7)] + [f"q{j + 1}_ref_rad" for j in range(7)]
                       + [f"tau{j + 1}_Nm" for j in range(7)] + [f"V{j + 1}_V" for j in range(7)]
                       + ["tau_R_Nm", "zmp_x_m", "zmp_y_m", "zmp_margin_m", "cog_x_m", "cog_y_m", "cog_z_m",
                          "com_x_m", "com_y_m", "com_z_m"])
            for k in range(self.time.size):
                w.writerow([f"{self.time[k]:.6f}", int(self.state[k]), int(self.step_index[k]), self.stance_leg[k]]
                           + [f"{v:.9g}" for v in (*self.q[k], *self.q_d[k], *self.tau[k], *self.voltage[k])]
                           + [f"{v:.9g}" for v in (self.reaction_torque[k], self.zmp_world[k, 0], self.zmp_world[k, 1],
                                                   self.zmp_margin[k], *cog[k], *self.com_world[k])])
        return Path(path)


@dataclass(frozen=True)
class _Phase:
    state: int
    kind: str
    leg: str


def _phase_gait(robot: BipedRobot, g: WalkGait, kind: str, z_cg: float) -> tuple[Gait, float]:
    """The single-support Gait (planners) and the CoG target of one phase."""
    p = robot.params
    assert p is not None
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


def walk(
    robot: BipedRobot,
    n_steps: int,
    gait: WalkGait | None = None,
    controller: str | Controller = "ct",
    motors: MotorBank | None = None,
    dt: float = 1e-3,
    pendulum: SpringFootPendulum | None = None,
    start: Stance = RIGHT_STANCE_AT_ORIGIN,
    progress=None,
    poles: Sequence[float] = THESIS_POLES,
    observer_poles: Sequence[float] = THESIS_OBSERVER_POLES,
) -> WalkLog:
    """Walk ``n_steps`` changes of base with the state machine of Fig. 4.13.

    Args:
        robot: The thesis robot (its parameters set).
        n_steps: Number of steps (changes of base), >= 1. The walk has
            n_steps + 1 single supports: a first step from (4.15), n_steps - 1
            middle steps, and a final step back to (4.15).
        gait: The walk's parameters (:class:`WalkGait` defaults: Table 4.2).
        controller: A law, or the short name of a default one ("ct", "pd", "pdg", "pid").
        motors: The actuators (Table 4.1 when omitted).
        dt: Control period and sample time [s].
        pendulum: The CoG planner's model (Table 3.1 when omitted).
        start: The stance of state 1: right foot at the world origin.
        progress: Optional callable(done_phases, total_phases) for a progress bar.
        poles: The CoG planner's state-feedback poles [1/s] ((3.28) by default).
        observer_poles: Its observer's poles [1/s] (twice (3.28) by default).

    Raises:
        InvalidParameter: n_steps < 1 or a bad gait.
        UnreachableStep, UnreachableTarget: The gait asks more than the legs reach.
    """
    if robot.params is None:
        raise InvalidParameter("walk needs a robot with known parameters (load_robot(params=...))")
    machine = StepStateMachine(n_steps)
    g = WalkGait() if gait is None else gait
    law = thesis_controllers(robot, motors)[controller] if isinstance(controller, str) else controller
    pend = SpringFootPendulum() if pendulum is None else pendulum
    k_fb, l_obs = state_feedback_gains(pend, poles), observer_gains(pend, observer_poles)
    z_cg = float(task_position(robot.q0)[2])

    phases: list[_Phase] = []
    seq = machine.sequence()
    for st in seq:
        if st in STEP_STATES:
            kind, leg = STEP_STATES[st]
            phases.append(_Phase(st, kind, leg))

    stance = start
    q, qd = robot.q0.copy(), np.zeros(7)
    x_state = None  # pendulum state carried across a change of base
    chunks: list[dict] = []
    t_offset = 0.0
    for i, ph in enumerate(phases):
        # Move the machine to this phase's state, logging transitions at the current time.
        while machine.state != ph.state:
            machine.advance(t_offset)
        gph, x_target = _phase_gait(robot, g, ph.kind, z_cg)
        if x_state is None:
            x_cg0 = float(task_position(q)[0])
            x0 = pend.equilibrium(x_cg0)
        else:
            x0 = np.array([x_state[0] - g.advance, x_state[1], 0.0, 0.0])
            x0[2] = pend.equilibrium(x0[0])[2]
        plan = plan_cog_x(pend, k_fb, l_obs, x0=x0, xf=[x_target, 0, 0, 0], duration=g.duration, dt=dt)
        refs = step_references(gph, plan)
        jt = joint_trajectory(refs, params=robot.params)
        log = simulate_step(robot, jt, law, motors, q0=q, qd0=qd)
        chunks.append(_chunk(robot, log, stance, ph, i, t_offset, refs, drop_first=i > 0))
        t_offset += g.duration
        x_state = plan.state[-1]
        q, qd = log.q[-1], log.qd[-1]
        if progress is not None:
            progress(i + 1, len(phases))
        if ph.kind != "final":
            # Change of base (2.39)-(2.40): the same posture, the other foot as base.
            machine.advance(t_offset)
            q_new, stance = swap_support(robot, q, stance)
            qd = -qd[::-1].copy()
            q = q_new
    while not machine.finished:
        machine.advance(t_offset)
    return _assemble(chunks, machine, law.name)


def _chunk(robot: BipedRobot, log: StepLog, stance: Stance, ph: _Phase, index: int, t0: float, refs,
           drop_first: bool) -> dict:
    sl = slice(1, None) if drop_first else slice(None)
    n = log.time[sl].size
    lm = [landmarks(robot, q, stance) for q in log.q[sl]]
    names = list(LANDMARK_NAMES)
    from biped_pin.kinematics import com_position

    com = np.array([stance.to_world(com_position(robot, q)) for q in log.q[sl]])
    zmp_model = np.column_stack([log.zmp[sl], np.zeros(n)])
    return dict(
        time=log.time[sl] + t0, q=log.q[sl], qd=log.qd[sl], q_d=log.q_d[sl], tau=log.tau[sl],
        voltage=log.voltage[sl], current=log.current[sl], reaction_torque=log.ankle_torque[sl],
        stance_leg=np.array([stance.leg] * n), state=np.full(n, ph.state), step_index=np.full(n, index),
        stance_placement=np.repeat(stance.placement.homogeneous[None], n, axis=0),
        zmp_world=stance.to_world(zmp_model), zmp_margin=log.zmp_margin[sl], lateral_margin=log.lateral_margin[sl],
        landmark_names=np.array(names), landmarks=np.array([[d[k] for k in names] for d in lm]),
        com_world=com, cog_ref_world=stance.to_world(refs.cog[0][sl, :3]),
    )


def _assemble(chunks: list[dict], machine: StepStateMachine, name: str) -> WalkLog:
    keys = [k for k in chunks[0] if k != "landmark_names"]
    cat = {k: np.concatenate([c[k] for c in chunks]) for k in keys}
    return WalkLog(**cat, landmark_names=chunks[0]["landmark_names"],
                   transitions=np.array(machine.transitions, dtype=float).reshape(-1, 3), controller=name)


def steps_for_distance(distance: float, gait: WalkGait | None = None) -> tuple[int, float]:
    """Fig. 4.12: the whole number of steps that covers ``distance`` [m] without
    passing it, and the distance left over [m] (the robot stops short of the target).
    """
    g = WalkGait() if gait is None else gait
    if not isinstance(distance, (int, float)) or not math.isfinite(distance) or distance < 0:
        raise InvalidParameter(f"distance = {distance!r} m, expected a finite number >= 0")
    n = int(math.floor(distance / g.advance + 1e-9))
    if n < 1:
        raise InvalidParameter(f"distance = {distance} m is shorter than one step ({g.advance} m)")
    return n, distance - n * g.advance


def walk_to(robot: BipedRobot, distance: float, gait: WalkGait | None = None, **kwargs) -> WalkLog:
    """Walk towards a target ``distance`` [m] ahead, Fig. 4.12: as many whole steps
    as fit before it (a target is not walked into; the remainder is < one step).
    """
    n, _ = steps_for_distance(distance, gait)
    return walk(robot, n, gait, **kwargs)


__all__ = ["STATE_NAMES", "StepStateMachine", "WalkGait", "WalkLog", "steps_for_distance", "walk", "walk_to"]
