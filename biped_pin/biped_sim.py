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

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.biped_walk import BipedWalkLog, _hull, _rect, motion_rates, polygon_margin
from biped_pin.errors import InvalidParameter
from biped_pin.robots import Biped

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BipedSimLog:
    """A simulated floating-base walk.

    Attributes:
        time: [s] (N,). q: configurations (N, nq). q_ref: references (N, nq).
        tau: actuated joint torques [N m] (N, nv - 6).
        force: total contact force on the robot, world [N] (N, 3).
        zmp: ZMP of the contact wrenches on the floor [m] (N, 2).
        margin: ZMP margin inside the support polygon [m] (N,).
        error: max |q - q_ref| over the joints and the base [rad or m] (N,).
    """

    time: Array
    q: Array
    q_ref: Array
    tau: Array
    force: Array
    zmp: Array
    margin: Array
    error: Array


def simulate_biped(b: Biped, plan: BipedWalkLog, kp: float = 400.0, kv: float = 40.0, dt: float = 1e-3,
                   rotors: bool = True, baumgarte: tuple[float, float] = (100.0, 20.0),
                   armature: Array | None = None) -> BipedSimLog:
    """Track a planned walk (:func:`biped_pin.biped_walk.walk_biped`) in closed loop.

    Args:
        b: The biped.
        plan: Its planned walk (the references, and which feet are down).
        kp: Proportional gain of the error dynamics [1/s^2].
        kv: Derivative gain [1/s].
        dt: Simulation and control period [s]; must divide the plan's sample period.
        rotors: Keep the SRDF's reflected rotor inertias (``model.armature``).
        armature: Or give the reflected rotor inertias r^2 Jm of the actuated
            joints yourself [kg m^2] (nv - 6 values); overrides ``rotors``.
        baumgarte: (Kp, Kd) of the contact drift correction [1/s^2, 1/s].
    """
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
    step = float(plan.time[1] - plan.time[0])
    ratio = round(step / dt)
    if ratio < 1 or abs(ratio * dt - step) > 1e-9:
        raise InvalidParameter(f"dt = {dt} s must divide the plan's sample period {step} s")
    fid = {"right": m.getFrameId(b.spec.right_sole), "left": m.getFrameId(b.spec.left_sole)}
    n_act = m.nv - 6
    S_T = np.zeros((m.nv, n_act))
    S_T[6:] = np.eye(n_act)
    prox = pin.ProximalSettings(1e-12, 1e-10, 10)

    # The plan's velocities and accelerations at its own samples (central
    # differences), interpolated linearly between them: second differences of
    # an interpolated q would put all the acceleration at the knots (ten times
    # too large, for a tenth of the time).
    n_plan = plan.time.size
    V, A = motion_rates(m, plan.q, step)

    def ref(t: float) -> tuple[Array, Array, Array]:
        i = min(int((t - plan.time[0]) / step + 1e-9), n_plan - 2)
        s = min(max((t - plan.time[i]) / step, 0.0), 1.0)
        return (pin.interpolate(m, plan.q[i], plan.q[i + 1], s), (1 - s) * V[i] + s * V[i + 1],
                (1 - s) * A[i] + s * A[i + 1])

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

    times = np.arange(plan.time[0], plan.time[-1] - dt / 2, dt)
    N = times.size
    out_q, out_r = np.empty((N, m.nq)), np.empty((N, m.nq))
    out_tau, out_f, out_zmp = np.empty((N, n_act)), np.empty((N, 3)), np.empty((N, 2))
    margin, err = np.empty(N), np.empty(N)
    q, v = plan.q[0].copy(), np.zeros(m.nv)
    active: tuple[str, ...] | None = None
    models = datas = None
    for k, t in enumerate(times):
        i = min(int((t - plan.time[0]) / step + 1e-9), plan.time.size - 1)
        ph = str(plan.phase[i])
        sides = ("right", "left") if ph == "ds" else (ph.split("-")[1],)
        if sides != active:
            models, datas = constraints(sides, q)
            active = sides
        qr, vr, ar = ref(t)
        a_star = ar + kv * (vr - v) + kp * pin.difference(m, q, qr)
        pin.computeAllTerms(m, d, q, v)
        J = np.vstack([pin.getFrameJacobian(m, d, fid[s], pin.ReferenceFrame.LOCAL) for s in sides])
        x = np.linalg.lstsq(np.hstack([S_T, J.T]), d.M @ a_star + d.nle, rcond=None)[0]
        tau = x[:n_act]
        a = pin.constraintDynamics(m, d, q, v, S_T @ tau, models, datas, prox)
        # The contact wrenches (LOCAL at each sole) to the world, about the origin.
        F, Mo = np.zeros(3), np.zeros(3)
        rects = []
        for side, lam in zip(sides, np.split(np.array(d.lambda_c), len(sides))):
            pin.updateFramePlacement(m, d, fid[side])
            P = d.oMf[fid[side]]
            w = P.act(pin.Force(lam[:3], lam[3:]))
            F, Mo = F + w.linear, Mo + w.angular
            yaw = np.arctan2(P.rotation[1, 0], P.rotation[0, 0])
            rects.append(_rect(P.translation[:2], yaw, b.spec.foot_length, b.spec.foot_width))
        out_q[k], out_r[k], out_tau[k], out_f[k] = q, qr, tau, F
        out_zmp[k] = [-Mo[1] / F[2], Mo[0] / F[2]]
        margin[k] = polygon_margin(out_zmp[k], _hull(np.vstack(rects)))
        err[k] = float(np.abs(pin.difference(m, q, qr)).max())
        v = v + dt * a
        q = pin.integrate(m, q, v * dt)
    return BipedSimLog(times, out_q, out_r, out_tau, out_f, out_zmp, margin, err)
