"""The closed-loop simulation of one single-support phase, Fig. 4.2.

Plan (pendulum) -> Cartesian references -> IK with rates -> control law ->
motor voltages -> (4.14) -> integration. The control law runs once per sample
period dt, holding the voltages over the period (zero-order hold).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.checks import vector
from biped_pin.control.base import Controller, JointReference
from biped_pin.errors import InvalidInput
from biped_pin.io import atomic_path
from biped_pin.kinematics.closed_form import WALKING, Branches, joint_rates, solve_ik, task_position
from biped_pin.planners import (
    Gait,
    SpringFootPendulum,
    StepReferences,
    observer_gains,
    plan_cog_x,
    state_feedback_gains,
    step_references,
)
from biped_pin.robot.params import BipedParams
from biped_pin.sim import native
from biped_pin.sim.motor import MotorBank
from biped_pin.sim.reaction import ContactReport, contact_report, ground_reaction, lateral_margin, sole_margin

Array = NDArray[np.float64]


THESIS_LATERAL_SHIFT = 0.04  # [m] torso-point travel towards the stance foot in one step


@dataclass(frozen=True)
class JointTrajectory:
    """Joint references sampled at ``time`` [s]: q [rad], qd [rad/s], qdd [rad/s^2], each (N, 7)."""

    time: Array
    q: Array
    qd: Array
    qdd: Array

    def at(self, k: int) -> JointReference:
        """The reference of sample k."""
        return JointReference(self.q[k], self.qd[k], self.qdd[k])


def joint_trajectory(refs: StepReferences, branches: Branches = WALKING,
                     params: BipedParams | None = None) -> JointTrajectory:
    """IK of a step's Cartesian references, with joint rates, (2.8)-(2.38)."""
    cog, foot = refs.cog, refs.foot
    q = solve_ik(cog[0][:, :3], foot[0][:, :2], cog[0][:, 3], foot[0][:, 2], branches=branches, params=params).q
    order = lambda c, f: np.column_stack([c[:, :4], f[:, :3]])  # noqa: E731  task order of biped_pin.kinematics.closed_form
    qd, qdd = joint_rates(q, order(cog[1], foot[1]), order(cog[2], foot[2]), params=params)
    assert qdd is not None
    return JointTrajectory(refs.time.copy(), q, qd, qdd)


def thesis_step(robot: pin.RobotWrapper, gait: Gait | None = None, dt: float = 1e-3,
                pendulum: SpringFootPendulum | None = None) -> tuple[StepReferences, JointTrajectory]:
    """The single step of section 4.2 (Table 4.2) as biped-pin reads it.

    The CoG plan of section 3.4 (x0 = -0.08 m to xf = 0.08 m, poles (3.28), the
    observer on tau_R, |u| <= 1), the swing foot from 0.15 m behind the stance
    ankle to 0.15 m ahead (the 0.3 m of Table 4.2 as the foot's travel) with a
    0.04 m apex, the torso point from the pelvis centre (y = l3) 0.04 m towards
    the stance foot, at the height it has in (4.15), both pitches zero. The
    thesis gives no y_cgf; moving the torso point all the way over the stance
    foot (y = 0) needs q4 = 0.59 rad, which lowers it by 0.025 m and, at the
    constant height of (4.15), stretches the stance leg past its reach once the
    CoG is forward. 0.04 m keeps the stance knee bent by 0.22 rad at the end.
    The step starts from IK of its first sample, the consistent initial state.
    """
    p = robot.params
    z_cg = float(task_position(robot.q0)[2])
    l3 = p.pelvis.length if p is not None else 0.0835
    g = gait or Gait(cog_height=z_cg, cog_y_start=l3, cog_y_end=l3 - THESIS_LATERAL_SHIFT,
                     leg_length=(p.shin.length + p.thigh.length) if p is not None else 0.6)
    pend = pendulum or SpringFootPendulum()
    plan = plan_cog_x(pend, state_feedback_gains(pend), observer_gains(pend), duration=g.duration, dt=dt)
    refs = step_references(g, plan)
    return refs, joint_trajectory(refs, params=p)


@dataclass(frozen=True)
class StepLog:
    """Everything a simulated step produced, sampled at ``time`` (N samples).

    Attributes:
        time: [s]. q, qd, qdd: simulated joints [rad, rad/s, rad/s^2], (N, 7).
        q_d, qd_d, qdd_d: references, (N, 7).
        tau: joint torque delivered to the links, (2.60) [N m], (N, 7).
        voltage: armature voltages [V]; current: armature currents [A], (N, 7).
        ankle_torque: tau_1 = tau_R (3.5) [N m], (N,).
        ground_force: ground reaction force on the stance foot [N], (N, 3).
        ground_moment: its moment about the sole origin [N m], (N, 3).
        zmp: ZMP on the sole plane, stance frame [m], (N, 2).
        zmp_margin: sagittal foot-rotation margin, ZMP to heel or toe [m], (N,).
        lateral_margin: ZMP to the sole's side edges [m], (N,).
        lifted: whether the ground would have to pull, (N,).
        controller: the law's name.
    """

    time: Array
    q: Array
    qd: Array
    qdd: Array
    q_d: Array
    qd_d: Array
    qdd_d: Array
    tau: Array
    voltage: Array
    current: Array
    ankle_torque: Array
    ground_force: Array
    ground_moment: Array
    zmp: Array
    zmp_margin: Array
    lateral_margin: Array
    lifted: NDArray[np.bool_]
    controller: str

    def contact(self) -> ContactReport:
        """When and by how much the ZMP passed the heel or toe (:class:`ContactReport`)."""
        return contact_report(self.time, self.zmp_margin, self.lifted)

    def lateral_contact(self) -> ContactReport:
        """The same for the sole's side edges (a plane the thesis does not check)."""
        return contact_report(self.time, self.lateral_margin, self.lifted)

    def tracking_error(self) -> Array:
        """q - q_d per sample [rad], (N, 7)."""
        return self.q - self.q_d

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the log as .npz, whole or not at all."""
        data = asdict(self)
        data["controller"] = np.array(self.controller)
        with atomic_path(path, suffix=".npz") as tmp:
            np.savez_compressed(tmp, **data)
        return Path(path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> StepLog:
        """Read a log written by :meth:`save`."""
        try:
            with np.load(path, allow_pickle=False) as z:
                kw = {f.name: z[f.name] for f in fields(cls)}
        except (OSError, KeyError, ValueError) as exc:
            raise InvalidInput(f"{path}: not a step log ({exc})") from exc
        kw["controller"] = str(kw["controller"])
        return cls(**kw)


ReferenceFunction = Callable[[float], JointReference]


def simulate(
    robot: pin.RobotWrapper,
    reference: JointTrajectory | ReferenceFunction,
    controller: Controller,
    motors: MotorBank | None = None,
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
    damping: ArrayLike = 0.0,
    integrator: str = "rk4",
    time: ArrayLike | None = None,
    hold: bool = True,
    engine: str = "auto",
) -> StepLog:
    """Simulate the robot in closed loop, Fig. 4.2, and log every sample.

    Args:
        robot: The plant (its Pinocchio model, without armature: the motors add it).
        reference: Sampled joint references (their sample period is the control
            period dt), or a function of time giving the reference (then ``time``
            gives the samples).
        controller: The law; it is reset first.
        motors: The actuators: Table 4.1's motors when omitted, or
            :class:`~biped_pin.sim.motor.IdealActuators` for the bare model (2.60).
        q0: Initial configuration [rad]; default the first reference sample.
        qd0: Initial joint velocities [rad/s]; default the first reference sample.
        damping: Joint viscous friction D of (2.50) [N m s/rad], scalar or 7.
        integrator: ``"rk4"`` (fixed step dt) or ``"scipy"`` (DOP853 at rtol
            1e-10 between control ticks, the reference).
        time: Sample times [s] when ``reference`` is a function.
        hold: True: the law runs once per period and its voltages are held
            (zero-order hold, a digital controller). False: the law is evaluated
            at every integrator stage (an ideal continuous controller; needs a
            reference function and a law without internal state).
        engine: ``"python"`` (this function's own loop, the reference), or a compiled
            loop of :mod:`biped_pin.sim.native`: ``"compiled"`` (on libpinocchio's ABA),
            ``"closed-form"`` (on the thesis robot's generated closed form); each raises
            saying why where it cannot run. ``"auto"``: the first that applies.
    """
    bank = MotorBank() if motors is None else motors
    if isinstance(reference, JointTrajectory):
        t = reference.time
        ref_at = reference.at
        ref_fn: ReferenceFunction | None = None
    else:
        if time is None:
            raise InvalidInput("a reference function needs the sample times, time=...")
        t = np.asarray(time, dtype=float)
        ref_fn = reference
        ref_at = lambda k: reference(float(t[k]))  # noqa: E731
    n = t.size
    if n < 2:
        raise InvalidInput("the run needs at least two samples")
    dts = np.diff(t)
    dt = float(dts[0])
    if dt <= 0 or not np.allclose(dts, dt, rtol=1e-9, atol=0):
        raise InvalidInput("samples must be at a constant, positive period")
    if integrator not in ("rk4", "scipy"):
        raise InvalidInput(f"integrator = {integrator!r}, expected 'rk4' or 'scipy'")
    if not hold and (ref_fn is None or integrator != "rk4"):
        raise InvalidInput("hold=False needs a reference function and integrator='rk4'")
    D = np.broadcast_to(np.asarray(damping, dtype=float), (7,)).copy()
    plant = bank.with_armature(robot.model)
    pdata = plant.createData()
    links, ldata = robot.model, robot.model.createData()
    loss = bank.r**2 * bank.fm + D  # motor friction and joint friction [N m s/rad]

    first = ref_at(0)
    q = first.q.copy() if q0 is None else vector(q0, "q0")
    qd = first.qd.copy() if qd0 is None else vector(qd0, "qd0")
    controller.reset()

    limited = bool(np.isfinite(bank.v_max).any())

    def command(tk: float, q: Array, qd: Array, ref: JointReference) -> Array:
        tau_cmd = controller.torque(tk, q, qd, ref)
        qdd_exp = controller.expected_acceleration() if controller.compensates_motor_inertia else None
        V = bank.voltage(tau_cmd, qd, qdd_exp)
        return bank.clip(V) if limited else V

    gV, gE = bank.linear_coefficients()
    drag = gE + loss  # back-EMF, motor friction and joint friction [N m s/rad]

    def accel(q: Array, qd: Array, V: Array) -> Array:
        return pin.aba(plant, pdata, q, qd, gV * V - drag * qd)  # (4.14)

    out = {k: np.empty((n, 7)) for k in ("q", "qd", "qdd", "tau", "voltage", "current", "q_d", "qd_d", "qdd_d")}
    gf, gm, zmp = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 2))
    lifted = np.zeros(n, dtype=bool)

    loop, params = native.resolve(engine, controller, bank, integrator, hold, ref_fn is None, robot)
    compiled = loop != "python"
    if compiled:
        assert isinstance(reference, JointTrajectory)
        out["q"], out["qd"], out["qdd"], out["voltage"] = native.run_loop(
            links, controller, bank, drag, t, reference.q, reference.qd, reference.qdd, q, qd, params)
        out["q_d"], out["qd_d"], out["qdd_d"] = reference.q.copy(), reference.qd.copy(), reference.qdd.copy()

    for k in range(0 if compiled else n):
        tk = float(t[k])
        ref = ref_at(k)
        V = command(tk, q, qd, ref)
        qdd = accel(q, qd, V)
        out["q"][k], out["qd"][k], out["qdd"][k] = q, qd, qdd
        out["q_d"][k], out["qd_d"][k], out["qdd_d"][k] = ref.q, ref.qd, ref.qdd
        out["voltage"][k] = V
        if k == n - 1:
            break

        if integrator == "rk4":
            if hold:
                a1 = qdd
                q2, v2 = q + 0.5 * dt * qd, qd + 0.5 * dt * a1
                a2 = accel(q2, v2, V)
                q3, v3 = q + 0.5 * dt * v2, qd + 0.5 * dt * a2
                a3 = accel(q3, v3, V)
                q4, v4 = q + dt * v3, qd + dt * a3
                a4 = accel(q4, v4, V)
            else:
                assert ref_fn is not None
                a1 = qdd
                q2, v2 = q + 0.5 * dt * qd, qd + 0.5 * dt * a1
                a2 = accel(q2, v2, command(tk + 0.5 * dt, q2, v2, ref_fn(tk + 0.5 * dt)))
                q3, v3 = q + 0.5 * dt * v2, qd + 0.5 * dt * a2
                a3 = accel(q3, v3, command(tk + 0.5 * dt, q3, v3, ref_fn(tk + 0.5 * dt)))
                q4, v4 = q + dt * v3, qd + dt * a3
                a4 = accel(q4, v4, command(tk + dt, q4, v4, ref_fn(tk + dt)))
            q = q + dt / 6.0 * (qd + 2 * v2 + 2 * v3 + v4)
            qd = qd + dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
            continue
        from scipy.integrate import solve_ivp

        def rhs(_t: float, x: Array, V: Array = V) -> Array:
            return np.concatenate([x[7:], accel(x[:7], x[7:], V)])

        x = solve_ivp(rhs, (0.0, dt), np.concatenate([q, qd]), method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
        q, qd = x[:7].copy(), x[7:].copy()

    # Derived signals, after the run (they do not feed back).
    out["tau"] = bank.joint_torque(out["voltage"], out["qd"], out["qdd"]) - D * out["qd"]
    out["current"] = bank.current(out["voltage"], out["qd"])
    ankle = out["tau"][:, 0].copy()
    if compiled or (engine == "auto" and native.extension() is not None):
        gf, gm, zmp, lifted = native.ground_reactions(links, out["q"], out["qd"], out["qdd"])
    else:
        for k in range(n):
            gr = ground_reaction(links, ldata, out["q"][k], out["qd"][k], out["qdd"][k])
            gf[k], gm[k], zmp[k], lifted[k] = gr.force, gr.moment, gr.zmp, gr.lifted
    return StepLog(
        time=t.copy(), q=out["q"], qd=out["qd"], qdd=out["qdd"],
        q_d=out["q_d"], qd_d=out["qd_d"], qdd_d=out["qdd_d"],
        tau=out["tau"], voltage=out["voltage"], current=out["current"], ankle_torque=ankle,
        ground_force=gf, ground_moment=gm, zmp=zmp,
        zmp_margin=sole_margin(zmp, robot.params), lateral_margin=lateral_margin(zmp, robot.params),
        lifted=lifted, controller=controller.name,
    )


def simulate_step(
    robot: pin.RobotWrapper,
    references: JointTrajectory,
    controller: Controller,
    motors: MotorBank | None = None,
    dt: float | None = None,
    integrator: str = "rk4",
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
    damping: ArrayLike = 0.0,
    engine: str = "auto",
) -> StepLog:
    """One single-support phase, Fig. 4.2: :func:`simulate` with sampled references.

    ``dt`` [s], when given, must equal the references' sample period (the
    control period); the references fix it. ``engine`` as in :func:`simulate`.
    """
    if dt is not None and abs(float(references.time[1] - references.time[0]) - dt) > 1e-12:
        raise InvalidInput(f"dt = {dt} s differs from the references' period "
                           f"{references.time[1] - references.time[0]} s; resample the references")
    return simulate(robot, references, controller, motors, q0, qd0, damping, integrator, engine=engine)
