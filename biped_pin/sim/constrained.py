"""Closed-loop simulation of a floating-base biped's walk, with its feet held by
Pinocchio's constrained dynamics.

The plant: the floating-base model, the soles in contact (both in double
support, the stance one in single support) as 6D rigid constraints, solved by
``pinocchio.constraintDynamics`` with Baumgarte stabilisation, semi-implicit
Euler at 1 kHz. The rotor inertias the robot's SRDF gives (r^2 Jm, in
``model.armature``) are kept with ``rotors=True``; their electrical data is not
in the robot files, so no voltage model.

The law: computed torque made contact-consistent. The desired acceleration
a* = a_d + Kv (v_d - v) + Kp (q_d - q) (the difference taken on the
configuration space) must satisfy M a* + h = S^T tau + J^T lambda with the
contacts' Jacobian J; tau (the actuated joints) and lambda (the contact
wrenches) are its least-squares solution, the computed-torque law (2.64) for a
robot whose feet are held. The ZMP comes from the simulated contact wrenches.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.control.whole_body import ContactConsistentCT, PlanReference
from biped_pin.errors import InvalidParameter
from biped_pin.robot.registry import FloatingBiped as Biped

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ConstrainedRun:
    """A simulated floating-base walk.

    Attributes:
        time: [s] (N,). q: configurations (N, nq); v: velocities (N, nv); a: accelerations (N, nv).
        q_ref: references (N, nq).
        tau: actuated joint torques [N m] (N, nv - 6).
        force: total contact force on the robot, world [N] (N, 3).
        sole_force: the contact force on each sole, right then left, world [N] (N, 2, 3).
        sole_cop: each sole's centre of pressure on the floor, world [m] (N, 2, 3); NaN off contact.
        zmp: ZMP of the contact wrenches on the floor [m] (N, 2).
        error: max |q - q_ref| over the joints and the base [rad or m] (N,).
        split_fallbacks: double-support ticks where no sole wrenches inside the friction
            pyramids and the soles realised the law's acceleration, so the law took the
            closest split (:mod:`biped_pin.sim.wrench_qp`).
    """

    time: Array
    q: Array
    v: Array
    a: Array
    q_ref: Array
    tau: Array
    force: Array
    sole_force: Array
    sole_cop: Array
    zmp: Array
    error: Array
    split_fallbacks: int = 0


def simulate_biped(b: Biped, plan_time: Array, plan_q: Array, plan_v: Array, plan_a: Array,
                   plan_sides: Sequence[tuple[str, ...]], kp: float = 400.0, kv: float = 40.0, dt: float = 1e-3,
                   rotors: bool = True, baumgarte: tuple[float, float] = (100.0, 20.0),
                   armature: Array | None = None, wrench: str = "qp", friction: float = 1.0,
                   engine: str = "auto") -> ConstrainedRun:
    """Track a planned motion in closed loop.

    Args:
        b: The biped.
        plan_time: The plan's sample times [s], at a constant period.
        plan_q: Its configurations (N, nq).
        plan_v: Its velocities (N, nv).
        plan_a: Its accelerations (N, nv).
        plan_sides: Per plan sample, the soles on the floor (``("right",)``, ``("right", "left")``).
        kp: Proportional gain of the error dynamics [1/s^2].
        kv: Derivative gain [1/s].
        dt: Simulation and control period [s]; must divide the plan's sample period.
        rotors: Keep the SRDF's reflected rotor inertias (``model.armature``).
        armature: Or give the reflected rotor inertias r^2 Jm of the actuated
            joints yourself [kg m^2] (nv - 6 values); overrides ``rotors``.
        baumgarte: (Kp, Kd) of the contact drift correction [1/s^2, 1/s].
        wrench: How double support splits torques and sole wrenches: ``"qp"``
            (unilateral, inside the friction pyramid and with the CoP in each sole,
            :mod:`biped_pin.sim.wrench_qp`) or ``"lstsq"`` (minimum norm).
        friction: The floor's friction coefficient for the QP's pyramid.
        engine: ``"python"`` (this module's loop, the reference), ``"compiled"`` (the
            same loop in the biped-pin-native extension,
            :mod:`biped_pin.sim.native_constrained`) or ``"auto"`` (compiled where installed).
    """
    from biped_pin.sim import native_constrained

    loop = native_constrained.resolve(engine)
    if not b.spec.floating:
        raise InvalidParameter(f"{b.spec.name}: simulate_biped is for floating-base bipeds")
    m = b.robot.model.copy()
    if armature is not None:
        arm = np.asarray(armature, dtype=float)
        if arm.shape != (m.nv - 6,) or not np.all(np.isfinite(arm)) or np.any(arm < 0):
            raise InvalidParameter(f"armature has shape {arm.shape}, expected {m.nv - 6} finite values >= 0 [kg m^2]")
        m.armature = np.concatenate([np.zeros(6), arm])
    elif not rotors:
        m.armature = np.zeros(m.nv)
    d = m.createData()
    step = float(plan_time[1] - plan_time[0])
    ratio = round(step / dt)
    if ratio < 1 or abs(ratio * dt - step) > 1e-9:
        raise InvalidParameter(f"dt = {dt} s must divide the plan's sample period {step} s")
    fid = {"right": m.getFrameId(b.spec.right_sole), "left": m.getFrameId(b.spec.left_sole)}
    law = ContactConsistentCT(b, m, kp, kv, wrench, friction)
    prox_args = (1e-12, 1e-10, 10)  # constraintDynamics' (accuracy, mu, max_iter)
    prox = pin.ProximalSettings(*prox_args)

    plan = PlanReference(m, plan_time, plan_q, plan_v, plan_a)

    def constraints(sides: tuple[str, ...], q: Array):
        pin.framesForwardKinematics(m, d, q)
        models = pin.StdVec_RigidConstraintModel()
        for side in sides:
            f = m.frames[fid[side]]
            cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, m, f.parentJoint, f.placement, 0,
                                          d.oMf[fid[side]], pin.ReferenceFrame.LOCAL)
            p = cm.m_baumgarte_parameters
            p.Kp, p.Kd = baumgarte
            cm.m_baumgarte_parameters = p
            models.append(cm)
        datas = pin.StdVec_RigidConstraintData()
        for cm in models:
            datas.append(cm.createData())
        pin.initConstraintDynamics(m, d, models, datas)
        return models, datas

    times = np.arange(plan_time[0], plan_time[-1] - dt / 2, dt)
    N = times.size
    if loop == "compiled":
        N_run, fallbacks, out = native_constrained.run(m, times, plan_time, plan_q, plan_v, plan_a, plan_sides,
                                               (fid["right"], fid["left"]), kp, kv, dt, baumgarte, prox_args, law)
        out_q, out_v, out_a, out_r, out_tau, out_f, out_soles, out_cop, out_zmp, err = out
    else:
        N_run, out_q, out_v, out_a, out_r, out_tau, out_f, out_soles, out_cop, out_zmp, err = _python_loop(
            m, d, times, plan, plan_sides, law, constraints, fid, prox, dt)
        fallbacks = law.fallbacks
    n = max(N_run, 2) if N_run < N else N
    cut = [x[:n] for x in (times, out_q, out_v, out_a, out_r, out_tau, out_f, out_soles, out_cop, out_zmp, err)]
    if N_run < 2:  # diverged at once: keep two samples, the second one marked non-finite
        for x in cut[1:]:
            x[N_run:] = np.nan
    time, q, v, a, q_ref, tau, force, sole_force, sole_cop, zmp, error = cut
    return ConstrainedRun(time, q, v, a, q_ref, tau, force, sole_force, sole_cop, zmp, error, int(fallbacks))


def _python_loop(m, d, times: Array, plan: PlanReference, plan_sides, law: ContactConsistentCT, constraints, fid,
                 prox, dt: float) -> tuple:
    """The reference loop: semi-implicit Euler on constraintDynamics under the law."""
    S_T, n_act = law.S_T, law.n_act
    effort = np.asarray(m.effortLimit[6:], dtype=float)  # [N m] the joints' torque limits
    N = times.size
    out_q, out_r = np.empty((N, m.nq)), np.empty((N, m.nq))
    out_tau, out_f, out_zmp = np.empty((N, n_act)), np.empty((N, 3)), np.empty((N, 2))
    out_v, out_a, err = np.empty((N, m.nv)), np.empty((N, m.nv)), np.empty(N)
    out_soles, out_cop = np.zeros((N, 2, 3)), np.full((N, 2, 3), np.nan)
    q, v = plan.q[0].copy(), np.zeros(m.nv)
    active: tuple[str, ...] | None = None
    models = datas = None
    N_run = N
    for k, t in enumerate(times):
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            N_run = k  # the state diverged: the run ends here, the verdict says so
            break
        sides = tuple(plan_sides[plan.index(t)])
        if sides != active:
            models, datas = constraints(sides, q)
            active = sides
        qr, vr, ar = plan.at(t)
        tau = np.clip(law.torque(q, v, qr, vr, ar, sides), -effort, effort)  # saturated at the effort limits
        a = pin.constraintDynamics(m, d, q, v, S_T @ tau, models, datas, prox)
        # The contact wrenches (LOCAL at each sole) to the world, about the origin.
        F, Mo = np.zeros(3), np.zeros(3)
        for side, lam in zip(sides, np.split(np.array(d.lambda_c), len(sides))):
            pin.updateFramePlacement(m, d, fid[side])
            P = d.oMf[fid[side]]
            w = P.act(pin.Force(lam[:3], lam[3:]))
            F, Mo = F + w.linear, Mo + w.angular
            out_soles[k, 0 if side == "right" else 1] = w.linear
            if lam[2] > 0:  # the sole's CoP (-m_y / f_z, m_x / f_z) in its frame, then on the floor
                out_cop[k, 0 if side == "right" else 1] = P.act(np.array([-lam[4] / lam[2], lam[3] / lam[2], 0.0]))
        out_a[k] = a
        out_q[k], out_v[k], out_r[k], out_tau[k], out_f[k] = q, v, qr, tau, F
        # No ZMP where the ground would have to pull (Fz <= 0): the plant marks it lifted.
        out_zmp[k] = [-Mo[1] / F[2], Mo[0] / F[2]] if F[2] > 0 else [0.0, 0.0]
        err[k] = float(np.abs(pin.difference(m, q, qr)).max())
        v = v + dt * a
        q = pin.integrate(m, q, v * dt)
    return N_run, out_q, out_v, out_a, out_r, out_tau, out_f, out_soles, out_cop, out_zmp, err
