"""A contact plant on MuJoCo: the robot floating, its soles in unilateral, frictional contact.

The same rigid bodies as the Pinocchio model (:mod:`biped_pin.sim.mujoco_model`),
the same motors (armature, back-EMF and friction, the voltage's torque) and the
same tracking laws at the same control period: only the contact is new. Nothing
welds the stance foot: it can tip about a sole edge, slide, lift, and the swing
foot lands by an impact with the floor. The laws keep using Pinocchio's model of
the thesis (base welded at the stance sole), so model and plant now differ where
contact does.

The thesis robot has one physical body in MuJoCo. Its Table 2.1 places a leg
link's CoG lc from the ankle and the knee on the stance leg but from the hip and
the knee on the swing leg (docs/errata.md); the MuJoCo body keeps the
distribution of the model with the right leg in support (the URDF as written),
so while the left leg is in support the law's model has the legs' CoGs where
the plant does not (|l - 2 lc| along each link; docs/contact.md measures what
that changes).

Coordinates: MuJoCo's hinges are (q1, ..., q7) of the right-stance model; with
the left leg in support the law sees the thesis's swapped configuration
q' = -(q7, ..., q1) (2.39)-(2.40), and its torques map back the same way.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.control.base import Controller, JointReference
from biped_pin.errors import InvalidParameter, ModelLoadError
from biped_pin.sim.contact_forces import sole_wrenches
from biped_pin.sim.motor import MotorBank
from biped_pin.sim.mujoco_model import CONTACT_SOLIMP, CONTACT_SOLREF, mjcf
from biped_pin.sim.mujoco_watch import Watch, check_settle, contact_parameters, press_to_floor, standing_trouble
from biped_pin.sim.plant import PlannedPhase, PlantRun, Progress
from biped_pin.sim.push import check_push

Array = NDArray[np.float64]
SUBSTEPS = 4  # MuJoCo steps per control period by default (250 us at 1 kHz)
TORSO_BODY = "pelvis_torso_roll"  # the thesis robot's torso body, where a push is applied


class ContactPlant:
    """MuJoCo with the soles in contact with a floor of friction ``friction``.

    Args:
        mode: ``"planar"`` (the base held in the sagittal plane: the thesis's implicit
            assumption made explicit) or ``"3d"``.
        friction: The floor's friction coefficient.
        settle: Before the walk, the robot stands this long [s] in its initial
            posture under the first phase's law (reference held), so that the walk
            starts from a loaded, resting contact rather than from soles that just
            touch the floor; the log begins after it.
        touching: The soles that can touch the floor (both by default; one, to
            compare a single support with the welded plant while the swing foot
            passes the floor as it does there).
        push: (start [s], end [s], force [N]): a world-frame force on the torso's
            body (the thesis robot's ``pelvis_torso_roll``) over that interval of
            the walk's time, to test how much the walk withstands.
        distribution: Where the one physical body has its shins' and thighs' CoGs:
            ``"right"`` (the URDF as written: the right leg's links as the stance
            leg's of Table 2.1, the left's as the swing leg's) or ``"left"`` (the
            mirror: the model of the left leg in support). docs/contact.md measures
            what the choice changes.
        substeps: MuJoCo steps per control period (its step is ``dt / substeps``;
            docs/contact.md's convergence study chose the default).
        loaded: Start loaded (the default): both soles flat (:func:`flat_posture`) and
            pressed into the floor to the depth at which it carries the robot at rest
            (:func:`~biped_pin.sim.mujoco_watch.press_to_floor`). False starts from
            (4.15) as printed with the right sole just touching: the soles carry
            nothing while the law already holds the robot's weight.
        solref, solimp: MuJoCo's contact parameters of the soles and the floor
            (:data:`~biped_pin.sim.mujoco_model.CONTACT_SOLREF`, ``CONTACT_SOLIMP``).
        engine: ``"compiled"`` (:mod:`biped_pin.sim.native_planar`: the loop in C++, the
            thesis's four laws with Table 4.1's motors or unlimited ideal actuators), ``"python"`` (the
            reference loop) or ``"auto"`` (compiled where it applies).
    """

    bases = ("welded",)
    contact = True

    def __init__(self, mode: str = "planar", friction: float = 1.0, settle: float = 0.5,
                 touching: tuple[str, ...] = ("right", "left"),
                 push: tuple[float, float, tuple[float, float, float]] | None = None,
                 distribution: str = "right", substeps: int = SUBSTEPS, loaded: bool = True,
                 solref: tuple[float, float] = CONTACT_SOLREF, solimp: tuple[float, ...] = CONTACT_SOLIMP,
                 engine: str = "auto"):
        from biped_pin.sim.native_planar import ENGINES

        if engine not in ENGINES:
            raise InvalidParameter(f"engine = {engine!r}, expected one of {ENGINES} for the thesis robot's contact plant")
        self.engine = engine
        if mode not in ("planar", "3d"):
            raise InvalidParameter(f"mode = {mode!r}, expected 'planar' or '3d'")
        if not (isinstance(friction, (int, float)) and np.isfinite(friction) and friction > 0):
            raise InvalidParameter(f"friction = {friction!r}, expected a finite number > 0")
        self.mode, self.friction, self.settle = mode, float(friction), check_settle(settle)
        if not set(touching) <= {"right", "left"}:
            raise InvalidParameter(f"touching = {touching!r}, expected 'right' and/or 'left'")
        self.touching = tuple(touching)
        self.push = check_push(push)
        if distribution not in ("right", "left"):
            raise InvalidParameter(f"distribution = {distribution!r}, expected 'right' or 'left'")
        self.distribution = distribution
        if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 1000:
            raise InvalidParameter(f"substeps = {substeps!r}, expected a whole number from 1 to 1000")
        self.substeps, self.loaded = substeps, bool(loaded)
        self.solref, self.solimp = contact_parameters(solref, solimp)
        self.name = f"contact-{mode}"

    def build(self, biped, motors: MotorBank, dt: float):
        """The MuJoCo model and data of ``biped`` with these motors, at control period ``dt`` [s]."""
        try:
            import mujoco
        except ImportError as exc:
            raise ModelLoadError("MuJoCo is not installed (pip install 'biped-pin[contact]')") from exc
        gV, gE = motors.linear_coefficients()
        drag = gE + motors.r**2 * motors.fm  # back-EMF and motor friction [N m s/rad]
        soles: list[tuple[str, str, float, float]] = []  # (geom, frame, length [m], width [m])
        for leg in ("right", "left"):
            length, width = (float(v) for v in np.ptp(biped.support_polygon(leg), axis=0))
            soles.append((f"{leg}_sole", biped.sole_frame(leg), length, width))
        xml = mjcf(self.body_model(biped), soles, self.mode, self.friction, dt / self.substeps, motors.armature, drag,
                   solref=self.solref, solimp=self.solimp)
        model = mujoco.MjModel.from_xml_string(xml)
        for leg in ("right", "left"):
            if leg not in self.touching:
                g = model.geom(f"{leg}_sole").id
                model.geom_contype[g] = model.geom_conaffinity[g] = 0
        return model, mujoco.MjData(model), gV

    def body_model(self, biped):
        """The Pinocchio model whose bodies MuJoCo simulates: the biped's, or with
        ``distribution="left"`` its shins' and thighs' CoGs moved to the other end's
        distance (lc from one end becomes lc from the other, |l - 2 lc| along the link).
        """
        m = biped.model
        if self.distribution == "right":
            return m
        m = m.copy()
        for joint, child in (("stance_ankle", "stance_knee"), ("stance_knee", "stance_hip"),
                             ("swing_hip", "swing_knee"), ("swing_knee", "swing_ankle")):
            j = m.getJointId(joint)
            length = abs(m.jointPlacements[m.getJointId(child)].translation[2])  # the link's length [m]
            I = m.inertias[j]
            c = I.lever.copy()
            c[2] = np.sign(c[2]) * (length - abs(c[2]))
            m.inertias[j] = type(I)(I.mass, c, I.inertia)
        return m

    def run(self, biped, phases: Sequence[PlannedPhase], controller: Controller | str,
            motors: MotorBank | None, dt: float, progress: Progress = None) -> PlantRun:
        """Run the walk: each phase's law on the stance leg's coordinates, MuJoCo in between.

        The run ends at the first of MuJoCo's warnings (:class:`~biped_pin.sim.mujoco_watch.Watch`),
        which the run's ``failure`` reports with its time; a failure while standing
        has a time before the walk (negative) and a one-sample log of the start.
        """
        if isinstance(controller, str):
            raise InvalidParameter("the contact plant takes a Controller; the engine resolves names")
        with Watch() as watch:
            return self._run(biped, phases, controller, motors, dt, progress, watch)

    def _run(self, biped, phases: Sequence[PlannedPhase], controller: Controller,
             motors: MotorBank | None, dt: float, progress: Progress, watch: Watch) -> PlantRun:
        import mujoco

        bank = MotorBank() if motors is None else motors
        model, data, gV = self.build(biped, bank, dt)
        nroot = 3 if self.mode == "planar" else 7
        nvroot = 3 if self.mode == "planar" else 6
        if self.mode == "3d":
            data.qpos[3] = 1.0  # the identity quaternion
        start = flat_posture(biped) if self.loaded else np.asarray(biped.q0, dtype=float)
        data.qpos[nroot:] = start
        site = [model.site(f"{leg}_sole").id for leg in ("right", "left")]
        feet = [{model.geom(f"{leg}_sole").id} for leg in ("right", "left")]
        n = sum(ph.reference.time.size for ph in phases) - (len(phases) - 1)
        out = {k: np.empty((n, 7)) for k in ("q", "qd", "qdd", "q_ref", "voltage")}
        base, sole_f, zmp = np.empty((n, 4, 4)), np.zeros((n, 2, 3)), np.zeros((n, 3))
        sole_cop = np.full((n, 2, 3), np.nan)
        time, which, mirrored = np.empty(n), np.empty(n, dtype=np.int64), np.empty(n, dtype=bool)
        torso = model.body(TORSO_BODY).id if self.push else -1
        buffers = (out, base, sole_f, sole_cop, zmp, time, which, mirrored)

        def record(k: int, t: float, i: int, left: bool, q: Array, qd: Array, r: Array, V: Array) -> None:
            """The log's sample k: the state the law saw, and the ground's wrench on the soles."""
            time[k], which[k], mirrored[k] = t, i, left
            out["q"][k], out["qd"][k], out["q_ref"][k], out["voltage"][k] = q, qd, r, V
            j_st = 1 if left else 0
            base[k] = np.eye(4)
            base[k, :3, :3] = data.site_xmat[site[j_st]].reshape(3, 3)
            base[k, :3, 3] = data.site_xpos[site[j_st]]
            sole_f[k], sole_cop[k], zmp[k] = sole_wrenches(model, data, feet)

        hold = JointReference(start.copy(), np.zeros(7), np.zeros(7))
        controller.reset()
        V0 = self._command(controller, bank, 0.0, start, np.zeros(7), hold)
        if self.loaded:
            press_to_floor(model, data, 1 if self.mode == "planar" else 2, 1 if self.mode == "planar" else 2, gV * V0)
        else:
            mujoco.mj_forward(model, data)
        record(0, -self.settle, 0, False, start, np.zeros(7), start, V0)
        out["qdd"][0] = np.nan
        from biped_pin.sim import native_planar

        if native_planar.resolve(self.engine, controller, bank) == "compiled":
            return self._compiled(biped, model, data, controller, bank, phases, feet, site, (nroot, nvroot), dt,
                                  start, torso, progress, watch, buffers)
        failure = self._stand(model, data, controller, bank, gV, hold, nroot, nvroot, dt, watch, feet)
        if failure is not None:
            return self._cut(*buffers, 1, bank, failure)
        k = 0
        for i, ph in enumerate(phases):
            left = ph.frame_leg == "left"
            controller.reset()
            ref = ph.reference
            landed = None  # a thesis double support's landing: measured minus planned posture [rad]
            for s in range(0 if i == 0 else 1, ref.time.size):
                qj, vj = data.qpos[nroot:].copy(), data.qvel[nvroot:].copy()
                q, qd = (-qj[::-1], -vj[::-1]) if left else (qj, vj)
                r = ref.at(s)
                if ph.kind == "ds" and ph.stance is not None:
                    landed = q - ref.q[0] if landed is None else landed
                    r = landing_blend(r, landed, float(ref.time[s] - ref.time[0]), float(ref.time[-1] - ref.time[0]))
                V = self._command(controller, bank, float(ref.time[s]), q, qd, r)
                record(k, ph.start + ref.time[s], i, left, q, qd, r.q, V)
                ctrl = gV * V
                data.ctrl[:] = -ctrl[::-1] if left else ctrl
                if self.push is not None:
                    on = self.push[0] <= time[k] < self.push[1]
                    data.xfrc_applied[torso, :3] = self.push[2] if on else 0.0
                bad = self._step(model, data, watch, self.substeps)
                qa = data.qacc[nvroot:]
                out["qdd"][k] = np.nan if bad else (-qa[::-1] if left else qa)
                k += 1
                if bad is not None:
                    return self._cut(*buffers, k, bank, (time[k - 1] + bad[0] * dt / self.substeps, bad[1]))
            if progress is not None:
                progress(i + 1, len(phases))
        return self._cut(*buffers, k, bank, None)

    def _compiled(self, biped, model, data, controller: Controller, bank: MotorBank, phases, feet, site, roots,
                  dt: float, start: Array, torso: int, progress: Progress, watch: Watch, buffers) -> PlantRun:
        """The stand and walk in the compiled loop (:mod:`biped_pin.sim.native_planar`)."""
        import mujoco

        from biped_pin.sim import native_planar
        from biped_pin.sim.mujoco_watch import STANDING_FORCE

        out, base, sole_f, sole_cop, zmp, time, which, mirrored = buffers
        weight = float(mujoco.mj_getTotalmass(model) * np.linalg.norm(model.opt.gravity))
        (k, kind, tick, done, force, *arrays), ticks = native_planar.run(
            biped.model, model, data, controller, bank, phases, feet, site, roots[0], roots[1], self.substeps,
            self.settle, dt, STANDING_FORCE * weight, start, torso, self.push, progress)
        if kind in (1, 2):  # while standing: the one-sample log of the start
            at = -self.settle + (tick + 1) * dt
            if kind == 1:
                when, what = at - dt + done * dt / self.substeps, watch.check(data) or "a non-finite acceleration"
            else:
                when, what = at, str(standing_trouble(force, (0,), weight))
            return self._cut(out, base, sole_f, sole_cop, zmp, time, which, mirrored, 1, bank,
                             (when, f"while standing before the walk: {what}"))
        for key, a in zip(("q", "qd", "qdd", "q_ref", "voltage"), arrays[:5]):
            out[key][:k] = a[:k]
        for buf, a in zip((base, sole_f, sole_cop, zmp), arrays[5:]):
            buf[:k] = a[:k]
        time[:k], which[:k], mirrored[:k] = ticks[0][:k], ticks[1][:k], ticks[2][:k]
        bad = None if kind == 0 else (time[k - 1] + done * dt / self.substeps,
                                      watch.check(data) or "a non-finite acceleration")
        return self._cut(out, base, sole_f, sole_cop, zmp, time, which, mirrored, k, bank, bad)

    @staticmethod
    def _command(controller: Controller, bank: MotorBank, t: float, q: Array, qd: Array, r) -> Array:
        """The law's armature voltages [V] at this state, saturated at the supply."""
        tau = controller.torque(t, q, qd, r)
        qdd_exp = controller.expected_acceleration() if controller.compensates_motor_inertia else None
        return bank.clip(bank.voltage(tau, qd, qdd_exp))

    @staticmethod
    def _step(model, data, watch: Watch, substeps: int) -> tuple[int, str] | None:
        """``substeps`` MuJoCo steps; (steps done, what MuJoCo warned) at the first warning, else None."""
        import mujoco

        counted = data.warning.number
        for j in range(substeps):
            mujoco.mj_step(model, data)
            if counted.any() or not np.isfinite(data.qacc).all():
                return j + 1, watch.check(data) or "a non-finite acceleration"
        return None

    def _stand(self, model, data, controller: Controller, bank: MotorBank, gV: Array, hold, nroot: int,
               nvroot: int, dt: float, watch: Watch, feet) -> tuple[float, str] | None:
        """Hold the starting posture for ``settle`` seconds (see the class docstring); a
        failure (time [s] before the walk, what) if MuJoCo warned meanwhile, the stance
        (right) sole lifted or the ground's force blew up.
        """
        import mujoco

        weight = float(mujoco.mj_getTotalmass(model) * np.linalg.norm(model.opt.gravity))
        controller.reset()
        for s in range(int(round(self.settle / dt))):
            q, qd = data.qpos[nroot:].copy(), data.qvel[nvroot:].copy()
            data.ctrl[:] = gV * self._command(controller, bank, s * dt, q, qd, hold)
            bad = self._step(model, data, watch, self.substeps)
            at = -self.settle + (s + 1) * dt
            if bad is not None:
                return at - dt + bad[0] * dt / self.substeps, f"while standing before the walk: {bad[1]}"
            trouble = standing_trouble(sole_wrenches(model, data, feet)[0], (0,), weight)
            if trouble is not None:
                return at, f"while standing before the walk: {trouble}"
        return None

    @staticmethod
    def _cut(out, base, sole_f, sole_cop, zmp, time, which, mirrored, k, bank,
             failure: tuple[float, str] | None) -> PlantRun:
        """The run up to sample k (a run MuJoCo warned about ends at its warning)."""
        o = {key: v[:k] for key, v in out.items()}
        tau = bank.joint_torque(o["voltage"], o["qd"], o["qdd"])
        ground = sole_f[:k].sum(axis=1)
        return PlantRun(time=time[:k], step_index=which[:k], q=o["q"], qd=o["qd"], qdd=o["qdd"], q_ref=o["q_ref"], tau=tau,
                        voltage=o["voltage"], current=bank.current(o["voltage"], o["qd"]), ground_force=ground,
                        sole_force=sole_f[:k], sole_cop=sole_cop[:k], zmp=zmp[:k], lifted=ground[:, 2] <= 0.0,
                        base_placement=base[:k], mirrored=mirrored[:k], failure=failure)


def landing_blend(r: JointReference, landed: Array, t: float, T: float) -> JointReference:
    """The thesis robot's double-support reference ``t`` seconds into a double support of
    ``T`` s: the plan's held posture plus ``landed`` (the posture measured at the change of
    base minus the plan's, in the new stance's coordinates) w(t / T), with w the quintic
    from 1 to 0 of zero slope and curvature at both ends (1 - (3.37)'s blend), and its rates.

    The swing leg's tracking error at touchdown becomes, at the instantaneous relabelling
    (2.39)-(2.40), the new stance leg's error, where the gains are the stance's: without
    the blend PD turns a 10 mrad lag of its swing ankle into a torque that stands the new
    stance foot on its toe (docs/contact.md). With it the torques change from the landing
    posture to the plan's over the double support.
    """
    u = min(t / T, 1.0) if T > 0 else 1.0
    w = 1.0 - u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    dw = -30.0 * u**2 * (1.0 - u) ** 2 / T if u < 1.0 else 0.0
    ddw = -60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / T**2 if u < 1.0 else 0.0
    return JointReference(r.q + w * landed, r.qd + dw * landed, r.qdd + ddw * landed)


def flat_posture(biped) -> Array:
    """The posture (4.15) as the thesis means it: both soles flat on the floor.

    Read as printed, (4.15) leaves the left (swing) sole pitched by -3 mrad and
    0.12 mm below the right one (its pitches sum to -0.003 rad); a floor then
    loads that sole's heel alone. Here the stance leg and the torso keep (4.15)'s
    q1..q4, and the swing leg's q5, q6, q7 are solved so that the left sole lies
    where (4.15) puts it along x, at the right sole's height, flat (to 1e-12).
    """
    import pinocchio as pin
    from scipy.optimize import least_squares

    m = biped.model
    d = m.createData()
    fid = m.getFrameId(biped.sole_frame("left"))
    q0 = np.asarray(biped.q0, dtype=float)
    pin.framesForwardKinematics(m, d, q0)
    x0 = float(d.oMf[fid].translation[0])

    def residual(x: Array) -> Array:
        q = np.concatenate([q0[:4], x])
        pin.framesForwardKinematics(m, d, q)
        T = d.oMf[fid]
        return np.array([T.translation[0] - x0, T.translation[2], T.rotation[2, 0]])

    sol = least_squares(residual, q0[4:], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return np.concatenate([q0[:4], sol.x])


__all__ = ["SUBSTEPS", "TORSO_BODY", "ContactPlant", "flat_posture", "landing_blend"]
