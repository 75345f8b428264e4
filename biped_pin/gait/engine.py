"""One walk engine for every biped: :func:`walk`.

A walk is a chain of replaceable links (docs/architecture.md):

1. the state machine of Fig. 4.13 lays out the phases;
2. the planner of the robot's base model plans each phase (the spring-foot
   pendulum of section 3.4 for the CoG) and the robot's IK provider solves its
   joint references (closed form for the thesis robot, numerical otherwise);
3. a plant simulates the walk under the tracking law;
4. the log records it in the world frame, with the ZMP's margins in the real
   support polygons.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from biped_pin.control.base import Controller
from biped_pin.errors import InvalidParameter
from biped_pin.gait.floating import plan_floating
from biped_pin.gait.log import WalkLog
from biped_pin.gait.params import BALANCED_GAITS, FLOATING_GAIT, WalkGait, steps_for_distance
from biped_pin.gait.record import build_log
from biped_pin.gait.state_machine import StepStateMachine
from biped_pin.gait.verdict import Criteria, Limits
from biped_pin.gait.welded import plan_welded
from biped_pin.planners import THESIS_OBSERVER_POLES, THESIS_POLES, SpringFootPendulum
from biped_pin.robot.interface import Biped
from biped_pin.robot.pendulum import derived_pendulum
from biped_pin.sim.factory import default_plant, get_plant
from biped_pin.sim.motor import MotorBank
from biped_pin.sim.plant import PlannedPhase, Plant
from biped_pin.sim.push import check_push

MAX_STEPS = 200
"""The most steps one walk takes unless ``max_steps`` says otherwise (a thesis
step at 1 kHz logs about 2.4 MB; 200 steps about 0.5 GB)."""

MAX_WALK_SAMPLES = 5_000_000
"""The most samples one walk logs ((n_steps + 1) phases of single plus double support at
``dt``; about 6 GB of log), checked before any work."""


FLOATING_PLAN_DT = 0.01
"""[s] a floating robot's plan step (its references interpolated to the control period)."""


def check_support_durations(gait: WalkGait, step: float = FLOATING_PLAN_DT) -> None:
    """A gait's single and double supports, each a whole number of plan steps of ``step`` [s]
    (a floating robot's 0.01 s by default).

    Raises:
        InvalidParameter: One is not.
    """
    for name, T in (("duration", gait.duration), ("ds_duration", gait.ds_duration),
                    ("first_ds", gait.double_support("first")), ("last_ds", gait.double_support("last"))):
        if T > 0 and (abs(round(T / step) * step - T) > 1e-9 * T or step > T):
            raise InvalidParameter(f"gait {name} = {T} s is not a whole number of the plan's {step} s steps")


def check_push_time(push, n_steps: int, gait: WalkGait, dt: float, ends: bool = True,
                    footsteps: Sequence | None = None):
    """The push checked (:func:`biped_pin.sim.push.check_push`) and starting within the walk.

    Raises:
        InvalidParameter: A bad push, one that starts at or after the walk's end, or one whose
            interval holds no control tick (it would never act: the plants apply the force over
            each control period that starts within it).
    """
    pushed = check_push(push)
    end = walk_samples(n_steps, gait, dt, ends, footsteps) * dt
    if pushed is not None and pushed[0] >= end:
        raise InvalidParameter(f"push from {pushed[0]:g} s: the walk ends at {end:.3g} s, so it would never act; "
                               "expected a start within the walk")
    # The plants apply the force over each control period whose start lies in [start, end).
    if pushed is not None and math.ceil(pushed[0] / dt - 1e-9) * dt >= pushed[1]:
        raise InvalidParameter(f"push from {pushed[0]:g} s to {pushed[1]:g} s holds no control tick (one every "
                               f"{dt:g} s), so it would never act; expected an interval that holds a multiple of dt")
    return pushed


def walk_samples(n_steps: int, gait: WalkGait, dt: float, ends: bool = True,
                 footsteps: Sequence | None = None) -> float:
    """How many samples a walk of ``n_steps`` logs at control period ``dt`` [s]: with
    ``ends``, a floating robot's first and last double supports; without, the thesis
    robot's (a double support at each change of base only). ``footsteps`` with their own
    timing (:class:`~biped_pin.planners.footsteps.Footstep`) set their supports'.
    """
    if footsteps is not None:
        ss = sum(gait.duration if f.duration is None else f.duration for f in footsteps)
        mid = sum(gait.ds_duration if f.ds_duration is None else f.ds_duration for f in footsteps[:-1])
        return (ss + mid + gait.double_support("first") + gait.double_support("last")) / dt
    ds = 0.0 if gait.ds_duration == 0 else n_steps * gait.ds_duration
    if ends and gait.ds_duration > 0:
        ds += gait.double_support("first") + gait.double_support("last")
    return ((n_steps + 1) * gait.duration + ds) / dt


MIN_GRAVITY = 0.1  # [m/s^2] below it a walk has no ground reaction to speak of
MIN_MASS = 0.1  # [kg] the lightest robot a walk takes

CONTROLLERS = ("ct", "pd", "pdg", "pid")
"""Short names of the thesis robot's tracking laws (computed torque, PD, PD + gravity, PID)."""

FLOATING_CONTROLLERS = ("ct", "wbc")
"""A floating robot's laws: contact-consistent computed torque tracking the plan
(:mod:`biped_pin.control.whole_body`), or the torque-limited whole-body QP with the DCM
stabiliser on the measured state (:mod:`biped_pin.control.balance`; MuJoCo's floor)."""


def default_controller(base: str, plant=None) -> str:
    """The law a walk takes when none is named: ``"ct"`` for the thesis robot (``base``
    ``"welded"``); for a floating base, the whole-body QP (``"wbc"``) on MuJoCo's floor
    (``plant`` None or ``"contact-3d"``), and contact-consistent computed torque in the
    plants that hold the soles (``"constrained"``, ``"ideal"``), where no floor is there
    to balance on.
    """
    if base == "welded":
        return "ct"
    name = plant if plant is None or isinstance(plant, str) else str(getattr(plant, "name", plant))
    return "wbc" if name in (None, "contact-3d") else "ct"


def default_gait(robot: Biped, controller: str | None = None) -> WalkGait:
    """The gait a walk takes when none is given. Table 4.2's for the thesis robot; for a
    floating base under the whole-body QP (``"wbc"``, its default law), the robot's walking
    pace (:data:`~biped_pin.gait.params.BALANCED_GAITS`; a robot outside the registry gets
    :data:`FLOATING_GAIT`); under computed torque, :data:`FLOATING_GAIT`, the slow walk it
    holds. ``controller`` None: the robot's default law on its default plant.
    """
    if robot.base == "welded":
        return WalkGait()
    law = default_controller(robot.base) if controller is None else controller
    return BALANCED_GAITS.get(robot.name, FLOATING_GAIT) if law == "wbc" else FLOATING_GAIT


def check_floating_law(controller, plant) -> str:
    """The floating robot's law by its short name (None: :func:`default_controller`), and its
    plant's name (``plant`` None: the law's default, ``"constrained"`` for ct, ``"contact-3d"``
    for wbc).

    Raises:
        InvalidParameter: An unknown law, or wbc in a plant other than MuJoCo's floor.
    """
    if controller is None:
        controller = default_controller("floating", plant)
    if not isinstance(controller, str) or controller not in FLOATING_CONTROLLERS:
        raise InvalidParameter(f"controller = {controller!r}: a floating-base robot is tracked by one of "
                               f"{list(FLOATING_CONTROLLERS)} (contact-consistent computed torque, the whole-body "
                               "QP with the DCM stabiliser)")
    if plant is None:
        return "contact-3d" if controller == "wbc" else "constrained"
    name = plant if isinstance(plant, str) else str(getattr(plant, "name", plant))
    if controller == "wbc" and name != "contact-3d":
        raise InvalidParameter(f"controller 'wbc' with plant {name!r}: the whole-body QP balances on the measured "
                               "state of a real floor, expected plant 'contact-3d'")
    return name


def walk(
    robot: Biped,
    n_steps: int,
    gait: WalkGait | None = None,
    *,
    controller: str | Controller | None = None,
    plant: str | Plant | None = None,
    motors: MotorBank | None = None,
    dt: float = 1e-3,
    plan_dt: float | None = None,
    pendulum: SpringFootPendulum | None = None,
    poles: Sequence[float] = THESIS_POLES,
    observer_poles: Sequence[float] = THESIS_OBSERVER_POLES,
    progress: Callable[[int, int], None] | None = None,
    max_steps: int = MAX_STEPS,
    criteria: Criteria | None = None,
    planner: str | None = None,
    footsteps: Sequence | None = None,
    push=None,
    k_dcm: float | None = None,
) -> WalkLog:
    """Walk ``n_steps`` changes of base with the state machine of Fig. 4.13.

    Args:
        robot: Any biped (:func:`biped_pin.load_robot`): the thesis robot or a registry robot.
        n_steps: Number of steps (changes of base), 1 to ``max_steps``. The walk
            has n_steps + 1 single supports: a first step from the standing
            posture, n_steps - 1 middle steps, and a final step back to it.
        gait: The walk's parameters (:func:`default_gait` when omitted).
        controller: A law, or the short name of a default one (:data:`CONTROLLERS` for the
            thesis robot, :data:`FLOATING_CONTROLLERS` for a floating base); when omitted,
            :func:`default_controller`: ``"ct"`` for the thesis robot, and for a floating base
            ``"wbc"`` on MuJoCo's floor (the default plant) or ``"ct"`` in a plant that holds
            the soles.
        plant: The simulated robot: a name of :data:`biped_pin.sim.factory.PLANTS`
            or a plant; the robot's default (``"welded"`` for the thesis robot,
            ``"contact-3d"`` for a floating base under ``"wbc"``, ``"constrained"`` under
            ``"ct"``) when omitted.
        motors: The actuators (Table 4.1 for the thesis robot when omitted).
        push: ``(start [s], end [s], (fx, fy, fz) [N])``, a world force on the base (the thesis
            robot's torso) over that time of the walk; a MuJoCo contact plant named in ``plant``.
            It acts over each control period ``dt`` that starts within [start, end) (so its
            impulse is the force times those periods); an interval that holds none is refused.
        dt: Control period and log sample time [s].
        plan_dt: The plan's sample period [s]: ``dt`` for the thesis robot,
            0.01 s for a floating base (its references interpolated in between).
        pendulum: The CoG planner's model (Table 3.1 for the thesis robot, the
            robot's derived pendulum otherwise).
        poles: The CoG planner's state-feedback poles [1/s] ((3.28) by default).
        observer_poles: Its observer's poles [1/s] (twice (3.28) by default).
        progress: Optional callable(done_phases, total_phases).
        max_steps: The largest ``n_steps`` accepted (memory grows with it).
        criteria: The verdict's thresholds and the floor's friction
            (:class:`~biped_pin.gait.verdict.Criteria`; the defaults when omitted).
        planner: The CoM planner: ``"thesis"`` (the spring-foot pendulum of section 3.4),
            or, for a floating base, ``"preview"`` (Kajita's ZMP preview control) or
            ``"mpc"`` (the LIPM QP with the ZMP held in the supports); docs/planners.md.
            When omitted, ``"mpc"`` under ``"wbc"`` (continuous walking), else ``"thesis"``.
        k_dcm: Under ``"wbc"``, the DCM stabiliser's gain [1/s] (3 when None; 0: no balance
            feedback, neither of the ZMP nor of the footholds; docs/control.md).
        footsteps: For a floating base with a LIPM planner, the footsteps
            (:mod:`biped_pin.planners.footsteps`: side steps, a walk to a target pose),
            one per single support: ``n_steps + 1`` of them.

    Returns:
        The log, with its physical verdict (``log.verdict``: ``"walks"`` or the
        first failure). A walk that fails ends at its failure: the log holds its
        samples up to the verdict's time and none after it.

    Raises:
        InvalidParameter: A bad n_steps, gait, controller or plant.
        UnreachableStep, UnreachableTarget: The gait asks more than the legs reach.
    """
    if isinstance(n_steps, bool) or not isinstance(n_steps, int) or not 1 <= n_steps <= max_steps:
        raise InvalidParameter(f"n_steps = {n_steps!r}, expected a whole number from 1 to {max_steps} "
                               "(max_steps raises the limit)")
    if not isinstance(robot, Biped):
        raise InvalidParameter(f"robot = {robot!r}, expected a biped from biped_pin.load_robot()")
    if not robot.spec.walkable:
        raise InvalidParameter(f"{robot.name} cannot walk here: {robot.spec.why}")
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not 0 < dt <= 0.1:
        raise InvalidParameter(f"dt = {dt!r} s, expected a control period in (0, 0.1] s")
    gravity = float(np.linalg.norm(robot.robot.model.gravity.linear))
    if not gravity >= MIN_GRAVITY or not robot.mass >= MIN_MASS:
        raise InvalidParameter(f"{robot.name}: gravity {gravity:.3g} m/s^2 and mass {robot.mass:.3g} kg; a walk needs "
                               f"gravity >= {MIN_GRAVITY} m/s^2 and a robot of >= {MIN_MASS} kg (with neither, no "
                               "ground reaction or ZMP exists)")
    if controller is None:
        controller = default_controller(robot.base, plant)
    if robot.base == "floating":
        named = check_floating_law(controller, plant)
        plant = named if plant is None else plant
    elif not isinstance(controller, Controller) and controller not in CONTROLLERS:
        raise InvalidParameter(f"controller = {controller!r}, expected one of {list(CONTROLLERS)} or a Controller")
    if planner is None:
        planner = "mpc" if controller == "wbc" else "thesis"
    if controller == "wbc" and planner == "thesis":
        raise InvalidParameter("controller 'wbc' (a floating robot's default on MuJoCo's floor) with planner 'thesis': "
                               "the whole-body QP balances a continuous walk "
                               "from a LIPM planner; the thesis's pendulum stops the CoM at each step and carries it "
                               "across in blended double supports; expected planner 'mpc' (the default) or 'preview', "
                               "or controller 'ct'")
    g = default_gait(robot, controller if isinstance(controller, str) else "ct") if gait is None else gait
    if not isinstance(g, WalkGait):
        raise InvalidParameter(f"gait = {gait!r}, expected a biped_pin.WalkGait")
    ends = robot.base == "floating"
    timed = footsteps if robot.base == "floating" and footsteps is not None and len(footsteps) == n_steps + 1 \
        else None
    count = walk_samples(n_steps, g, dt, ends, timed)
    if count > MAX_WALK_SAMPLES:
        raise InvalidParameter(f"{n_steps} steps, {count * dt:.3g} s of walk at dt = {dt} s, make {count:.3g} samples, "
                               f"more than {MAX_WALK_SAMPLES:.0e}")
    if robot.base == "floating":
        step = FLOATING_PLAN_DT if plan_dt is None else plan_dt
        check_support_durations(g, step)
        for i, f in enumerate(footsteps or ()):
            for name, T in (("duration", getattr(f, "duration", None)), ("ds_duration", getattr(f, "ds_duration", None))):
                if T is not None and (abs(round(T / step) * step - T) > 1e-9 * T or step > T):
                    raise InvalidParameter(f"footstep {i} {name} = {T} s is not a whole number of the plan's {step} s "
                                           "steps")
    if k_dcm is not None and controller != "wbc":
        raise InvalidParameter(f"k_dcm = {k_dcm!r}: the gain of controller 'wbc', expected controller='wbc' "
                               f"(not {controller!r})")
    if k_dcm is not None and plant is not None and not isinstance(plant, str):
        raise InvalidParameter(f"k_dcm = {k_dcm!r} with a plant object: the plant takes its own "
                               "(FloatingContactPlant(k_dcm=...)); expected the plant by name, or no k_dcm")
    pushed = check_push_time(push, n_steps, g, dt, ends, timed)
    crit = Criteria() if criteria is None else criteria
    p = get_plant(default_plant(robot.base) if plant is None else plant, robot.base, crit.friction, pushed, k_dcm)
    law: Controller | str = controller
    if robot.base == "welded":
        law = _thesis_law(robot, controller, motors)
        name = law.name
    else:
        name = "computed torque" if controller == "ct" else "whole-body QP + DCM"
    if plan_dt is None and robot.base == "welded":
        plan_dt = dt  # the thesis robot's references are sampled at the control period
    phases, transitions = plan(robot, n_steps, g, dt=plan_dt, pendulum=pendulum,
                               poles=poles, observer_poles=observer_poles, planner=planner, footsteps=footsteps)
    run = p.run(robot, phases, law, motors, dt, progress)
    return build_log(robot, phases, run, name, p.name, transitions, crit, getattr(p, "contact", False),
                     actuator_limits(robot, motors))


def actuator_limits(robot: Biped, motors: MotorBank | None = None) -> Limits:
    """What the robot's actuators can give: the thesis robot's motors their supply
    voltage (Table 4.1's motors when ``motors`` is None); a floating-base robot's
    joints their model's ``effortLimit`` [N m]; every robot's joints their model's
    ``velocityLimit`` [rad/s].
    """
    m = robot.robot.model
    if robot.base == "welded":
        bank = MotorBank() if motors is None else motors
        return Limits(tuple(m.names[1:]), voltage=np.asarray(bank.v_max, dtype=float),
                      speed=np.array(m.velocityLimit, dtype=float))
    return Limits(tuple(m.names[2:]), torque=np.array(m.effortLimit[6:], dtype=float),
                  speed=np.array(m.velocityLimit[6:], dtype=float))


def plan(robot: Biped, n_steps: int, gait: WalkGait | None = None, *, dt: float | None = None,
         pendulum: SpringFootPendulum | None = None, poles: Sequence[float] = THESIS_POLES,
         observer_poles: Sequence[float] = THESIS_OBSERVER_POLES, planner: str | None = None,
         footsteps: Sequence | None = None,
         ) -> tuple[list[PlannedPhase], list[tuple[float, int, int]]]:
    """The planned walk: its phases with their joint references (the robot's IK
    provider solved them), and the state machine's transitions (time [s], from, to).

    ``dt`` is the plan's sample period [s] (1 ms for the thesis robot, 10 ms for a
    floating base by default); the other arguments are :func:`walk`'s. ``planner`` None:
    :func:`walk`'s default for the robot's default law (the thesis's for the thesis robot,
    the LIPM QP, ``"mpc"``, for a floating base). ``gait`` None: the default gait of a walk
    with this planner (a floating base's slow walk under the thesis's planner, its walking
    pace under a LIPM planner), so that ``plan(robot, n)`` plans what ``walk(robot, n)`` walks.
    """
    if planner is None:
        planner = "thesis" if robot.base == "welded" else "mpc"
    g = default_gait(robot, "ct" if planner == "thesis" else None) if gait is None else gait
    machine = StepStateMachine(n_steps)
    if robot.base == "welded" and footsteps is not None:
        raise InvalidParameter("footsteps: the thesis robot walks straight ahead, sagittally (docs/planners.md)")
    if robot.base == "welded":
        from biped_pin.gait.floating import PLANNERS

        if planner not in PLANNERS:
            raise InvalidParameter(f"planner = {planner!r}, expected one of {list(PLANNERS)}")
        if planner == "preview":
            raise InvalidParameter("planner = 'preview': the thesis robot's steps must end at rest where the next "
                                   "begins (its change of base is instantaneous), which preview control does not "
                                   "guarantee; expected 'thesis' or 'mpc' (docs/planners.md)")
        pend = SpringFootPendulum() if pendulum is None else pendulum
        phases = plan_welded(robot, machine, g, 1e-3 if dt is None else dt,  # type: ignore[arg-type]
                             pend, poles, observer_poles, planner)
    else:
        pend = derived_pendulum(robot) if pendulum is None else pendulum  # type: ignore[arg-type]
        phases = plan_floating(robot, machine, g, FLOATING_PLAN_DT if dt is None else dt, pend, poles, observer_poles,
                               planner,
                               footsteps)
    return phases, machine.transitions


def _thesis_law(robot, controller: str | Controller, motors: MotorBank | None) -> Controller:
    from biped_pin.control.gains import thesis_controllers

    if isinstance(controller, Controller):
        return controller
    if controller not in CONTROLLERS:
        raise InvalidParameter(f"controller = {controller!r}, expected one of {list(CONTROLLERS)} or a Controller")
    return thesis_controllers(robot, motors)[controller]


def walk_to(robot: Biped, distance: float, gait: WalkGait | None = None, **kwargs) -> WalkLog:
    """Walk towards a target ``distance`` [m] ahead, Fig. 4.12: as many whole steps
    as fit before it (a target is not walked into; the remainder is < one step).
    """
    law = kwargs.get("controller")
    law = default_controller(robot.base, kwargs.get("plant")) if law is None else law
    g = default_gait(robot, law if isinstance(law, str) else "ct") if gait is None else gait
    n, _ = steps_for_distance(distance, g)
    return walk(robot, n, g, **kwargs)


__all__ = ["CONTROLLERS", "FLOATING_CONTROLLERS", "FLOATING_PLAN_DT", "MAX_STEPS", "MAX_WALK_SAMPLES", "actuator_limits",
           "check_support_durations", "check_floating_law", "check_push_time", "default_controller",
           "default_gait", "plan", "walk",
           "walk_samples", "walk_to"]
