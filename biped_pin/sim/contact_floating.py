"""The MuJoCo contact plant for a floating-base biped (Talos legs, G1, ...).

The same rigid bodies as the Pinocchio model (:mod:`biped_pin.sim.mujoco_model`:
its free flyer becomes MuJoCo's free joint), the SRDF's reflected rotor inertias
as joint armature, and the robot's real sole geometry in unilateral, frictional
contact with the floor: a box of the support rectangle (Talos) or the collision
spheres of each foot (G1). The law is the whole-body QP with the DCM stabiliser
(:class:`~biped_pin.control.balance.BalancedWholeBody`, ``"wbc"``) or
contact-consistent computed torque (:class:`~biped_pin.control.whole_body.ContactConsistentCT`,
``"ct"``), each on Pinocchio's model; nothing holds the soles, so a foot can tip,
slide or lift and the swing foot lands by an impact. Under ``"wbc"`` the loop runs
compiled where the extension is built (:mod:`biped_pin.sim.native_contact`), this
module's Python loop being its reference.

Coordinates: Pinocchio's free flyer is (p, quaternion x y z w) with its linear
and angular velocities in the base frame; MuJoCo's free joint is (p, quaternion
w x y z) with the linear velocity in the world frame and the angular in the
body frame. :class:`StateMap` converts; the joints are matched by name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter, ModelLoadError
from biped_pin.sim.mujoco_model import CONTACT_SOLIMP, CONTACT_SOLREF, mjcf
from biped_pin.sim.mujoco_watch import MAX_SETTLE, Watch, contact_parameters, press_to_floor, standing_trouble
from biped_pin.sim.plant import PlannedPhase, PlantRun, Progress
from biped_pin.sim.push import check_push

Array = NDArray[np.float64]
SUBSTEPS = 4  # MuJoCo steps per control period by default (250 us at 1 kHz)
FLOATING_LAWS = {"ct": "ct", "computed torque": "ct", "wbc": "wbc", "whole-body QP + DCM": "wbc"}
"""The laws a floating robot walks under here, by name: contact-consistent computed torque
(:mod:`biped_pin.control.whole_body`), or the torque-limited whole-body QP with the DCM
stabiliser (:mod:`biped_pin.control.balance`)."""


def pin_frame_z(model, data, q: Array, frame: str) -> float:
    """The height of a Pinocchio frame at configuration q [m]."""
    import pinocchio as pin

    pin.framesForwardKinematics(model, data, q)
    return float(data.oMf[model.getFrameId(frame)].translation[2])


class StateMap:
    """Pinocchio (q, v) of a free-flyer model from MuJoCo's (qpos, qvel), and back."""

    def __init__(self, pin_model, mj_model):
        qi, vi, qm, vm = [], [], [], []
        for j in range(2, pin_model.njoints):
            jm = mj_model.joint(pin_model.names[j])
            qi.append(pin_model.joints[j].idx_q)
            vi.append(pin_model.joints[j].idx_v)
            qm.append(int(jm.qposadr[0]))
            vm.append(int(jm.dofadr[0]))
        self.pin_q, self.pin_v = np.array(qi), np.array(vi)
        self.mj_q, self.mj_v = np.array(qm), np.array(vm)
        self.nq, self.nv = pin_model.nq, pin_model.nv
        self.act = np.array([mj_model.actuator(pin_model.names[j]).id for j in range(2, pin_model.njoints)])

    def to_pin(self, qpos: Array, qvel: Array, R: Array) -> tuple[Array, Array]:
        """(q, v) from MuJoCo's state; ``R`` is the base's world rotation."""
        q, v = np.empty(self.nq), np.empty(self.nv)
        q[:3], q[3:6], q[6] = qpos[:3], qpos[4:7], qpos[3]
        v[:3], v[3:6] = R.T @ qvel[:3], qvel[3:6]
        q[self.pin_q], v[self.pin_v] = qpos[self.mj_q], qvel[self.mj_v]
        return q, v

    def acceleration_to_pin(self, qacc: Array, qvel: Array, R: Array) -> Array:
        """Pinocchio's acceleration (the rate of its velocity, base frame) from MuJoCo's:
        d/dt (R^T v_world) = R^T a_world - omega x v_local.
        """
        a = np.empty(self.nv)
        w, v = qvel[3:6], R.T @ qvel[:3]
        a[:3] = R.T @ qacc[:3] - (w[1] * v[2] - w[2] * v[1], w[2] * v[0] - w[0] * v[2], w[0] * v[1] - w[1] * v[0])
        a[3:6] = qacc[3:6]
        a[self.pin_v] = qacc[self.mj_v]
        return a

    def to_mujoco(self, q: Array, qpos: Array) -> None:
        """Write configuration ``q`` into ``qpos``."""
        qpos[:3], qpos[3], qpos[4:7] = q[:3], q[6], q[3:6]
        qpos[self.mj_q] = q[self.pin_q]


class FloatingContactPlant:
    """MuJoCo with a floating-base biped's soles in contact with a floor of friction ``friction``.

    Args:
        friction: The floor's friction coefficient (the law's double-support QP assumes the same).
        settle: Before the walk the robot stands this long [s] in its initial posture
            (both soles, reference held); the log begins after it.
        kp, kv: Computed torque's gains [1/s^2, 1/s] (the law ``"ct"``; ``"wbc"`` has its own,
            :class:`~biped_pin.control.task_qp.TaskWeights`).
        push: (start [s], end [s], force [N]): a world force on the base body over that
            interval of the walk's time.
        substeps: MuJoCo steps per control period (its step is ``dt / substeps``).
        k_dcm: The law ``"wbc"``'s DCM gain [1/s] (:class:`~biped_pin.control.balance.BalancedWholeBody`;
            0: no balance feedback).
        solref, solimp: MuJoCo's contact parameters of the soles and the floor.
        engine: ``"auto"``, ``"compiled"`` or ``"python"``: the law ``"wbc"`` in the compiled loop
            (:mod:`biped_pin.sim.native_contact`, the default where it is installed) or the
            Python reference; ``"ct"`` runs in Python.
    """

    bases = ("floating",)
    contact = True
    name = "contact-3d"

    def __init__(self, friction: float = 1.0, settle: float = 0.5, kp: float = 400.0, kv: float = 40.0,
                 push: tuple[float, float, tuple[float, float, float]] | None = None, substeps: int = SUBSTEPS,
                 solref: tuple[float, float] = CONTACT_SOLREF, solimp: tuple[float, ...] = CONTACT_SOLIMP,
                 k_dcm: float = 3.0, engine: str = "auto"):
        if not (isinstance(friction, (int, float)) and np.isfinite(friction) and friction > 0):
            raise InvalidParameter(f"friction = {friction!r}, expected a finite number > 0")
        for name, value, top in (("settle", settle, MAX_SETTLE), ("kp", kp, np.inf), ("kv", kv, np.inf)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (0 <= value <= top) \
                    or not math.isfinite(value):
                unit = "s" if name == "settle" else ("1/s^2" if name == "kp" else "1/s")
                upper = f" and <= {MAX_SETTLE:g}" if name == "settle" else ""
                raise InvalidParameter(f"{name} = {value!r} {unit}, expected a finite number >= 0{upper}")
        self.friction, self.settle, self.kp, self.kv = float(friction), float(settle), float(kp), float(kv)
        self.push = check_push(push)
        if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 1000:
            raise InvalidParameter(f"substeps = {substeps!r}, expected a whole number from 1 to 1000")
        self.substeps = substeps
        self.solref, self.solimp = contact_parameters(solref, solimp)
        if isinstance(k_dcm, bool) or not isinstance(k_dcm, (int, float)) or not (math.isfinite(k_dcm) and k_dcm >= 0):
            raise InvalidParameter(f"k_dcm = {k_dcm!r} 1/s, expected a finite number >= 0")
        self.k_dcm = float(k_dcm)
        from biped_pin.sim.native_contact import ENGINES

        if engine not in ENGINES:
            raise InvalidParameter(f"engine = {engine!r}, expected one of {ENGINES} for the MuJoCo contact plant")
        self.engine = engine

    def build(self, biped, dt: float):
        """The MuJoCo model and data of ``biped`` at control period ``dt`` [s]."""
        try:
            import mujoco
        except ImportError as exc:
            raise ModelLoadError("MuJoCo is not installed (pip install 'biped-pin[contact]')") from exc
        from biped_pin.robot.erd import foot_spheres

        m = biped.model
        boxes: list[tuple[str, str, float, float]] = []  # (geom, frame, length [m], width [m])
        spheres = []
        for leg in ("right", "left"):
            frame = biped.sole_frame(leg)
            if biped.spec.contact == "spheres":
                fid = m.getFrameId(frame)
                foot = m.frames[fid].parentFrame
                centres, radius = foot_spheres(biped.robot, foot)
                to_sole = m.frames[fid].placement.inverse() * m.frames[foot].placement
                spheres.append((f"{leg}_sole", frame, [to_sole.act(c) for c in centres], radius))
            else:
                length, width = (float(v) for v in np.ptp(biped.support_polygon(leg), axis=0))
                boxes.append((f"{leg}_sole", frame, length, width))
        xml = mjcf(m, boxes, "3d", self.friction, dt / self.substeps, m.armature, np.zeros(m.nv), spheres,
                   solref=self.solref, solimp=self.solimp)
        model = mujoco.MjModel.from_xml_string(xml)
        return model, mujoco.MjData(model)

    def run(self, biped, phases: Sequence[PlannedPhase], controller, motors, dt: float,
            progress: Progress = None) -> PlantRun:
        """Track the planned motion with MuJoCo's contacts in the loop; the joint torques
        saturate at the model's ``effortLimit``. The run ends at the first of MuJoCo's
        warnings (the run's ``failure``; before the walk if it came while standing).
        """
        if controller not in FLOATING_LAWS:
            raise InvalidParameter(f"controller = {controller!r}: a floating-base robot in {self.name} is tracked "
                                   f"by one of {list(FLOATING_LAWS)}")
        if motors is not None:
            raise InvalidParameter(f"{biped.name}: no motor model (its robot files have no electrical constants)")
        with Watch() as watch:
            return self._run(biped, phases, dt, progress, watch, FLOATING_LAWS[controller])

    def _run(self, biped, phases: Sequence[PlannedPhase], dt: float, progress: Progress, watch: Watch,
             law_name: str) -> PlantRun:
        import mujoco

        from biped_pin.control.whole_body import ContactConsistentCT, PlanReference
        from biped_pin.sim.contact_forces import sole_wrenches

        model, data = self.build(biped, dt)
        pm = biped.model
        smap = StateMap(pm, model)
        effort = np.asarray(pm.effortLimit[6:], dtype=float)  # [N m] the joints' torque limits
        plan_time = np.concatenate([ph.start + ph.reference.time for ph in phases])
        plan = PlanReference(pm, plan_time, np.concatenate([ph.reference.q for ph in phases]),
                             np.concatenate([ph.reference.qd for ph in phases]),
                             np.concatenate([ph.reference.qdd for ph in phases]))
        if law_name == "wbc":
            from biped_pin.control.balance import BalancedWholeBody

            pin_data = pm.createData()
            feet_z = [pin_frame_z(pm, pin_data, plan.q[0], biped.sole_frame(s)) for s in ("right", "left")]
            height = float(phases[0].cog_ref[0, 2] - np.mean(feet_z))
            law: BalancedWholeBody | ContactConsistentCT = BalancedWholeBody(biped, pm, height, self.k_dcm,
                                                                             self.friction)
        else:
            law = ContactConsistentCT(biped, pm, self.kp, self.kv, "qp", self.friction)
        which = np.concatenate([np.full(ph.reference.time.size, i) for i, ph in enumerate(phases)])
        phase_end = [ph.start for ph in phases[1:]] + [float(plan_time[-1])]
        sides = [("right", "left") if ph.phase == "ds" else (ph.phase[3:],) for ph in phases]
        other = {"right": "left", "left": "right"}
        lifting = [other[nxt.phase[3:]] if ph.phase == "ds" and nxt.phase.startswith("ss-") else None
                   for ph, nxt in zip(phases, [*phases[1:], phases[-1]])]  # the sole that leaves at a DS's end
        smap.to_mujoco(plan.q[0], data.qpos)
        feet = [{model.geom(g).id for g in range(model.ngeom) if model.geom(g).name.startswith(f"{leg}_sole")}
                for leg in ("right", "left")]
        zero = np.zeros(pm.nv)
        base = model.body("base").id
        times = np.arange(plan_time[0], plan_time[-1] - dt / 2, dt)
        n = times.size
        Q, V, Qr = np.empty((n, pm.nq)), np.empty((n, pm.nv)), np.empty((n, pm.nq))
        A = np.empty((n, pm.nv))
        tau, step = np.empty((n, pm.nv - 6)), np.empty(n, dtype=np.int64)
        sole_f, sole_cop, zmp = np.zeros((n, 2, 3)), np.full((n, 2, 3), np.nan), np.zeros((n, 3))
        period_f, period_cop = np.zeros((n, 2, 3)), np.full((n, 2, 3), np.nan)  # over each control period
        hold = (plan.q[0], zero, zero)
        mujoco.mj_forward(model, data)
        q, v = smap.to_pin(data.qpos, data.qvel, data.xmat[base].reshape(3, 3))
        ctrl = np.zeros(model.nu)
        ctrl[smap.act] = np.clip(law.torque(q, v, *hold, ("right", "left")), -effort, effort)
        press_to_floor(model, data, 2, 2, ctrl)
        start = sole_wrenches(model, data, feet)  # the loaded start's wrenches
        if self.resolve_engine(law_name) == "compiled":
            k, failure, out = self._compiled(pm, model, data, law, times, plan, which, phases, phase_end, sides,
                                             lifting, smap, feet, base, dt, progress, watch)
            if failure is None or k > 0:
                Q, V, A, Qr, tau, step, sole_f, sole_cop, zmp, period_f, period_cop = out
        else:
            failure = self._stand(model, data, smap, law, hold, effort, watch, feet, base, dt)
            k = -1 if failure is not None else 0
        if failure is not None and k <= 0:  # failed while standing: the log holds the start, the verdict when
            Q[0], V[0], Qr[0], A[0], tau[0], step[0] = plan.q[0], zero, plan.q[0], np.nan, ctrl[smap.act], 0
            sole_f[0], sole_cop[0], zmp[0] = start
            times[0], k = -self.settle, 1
        elif k == 0:  # the Python loop
            k = n
            for j, t in enumerate(times):
                i = plan.index(t)
                step[j] = which[i]
                ref = plan.at(t)
                Q[j], V[j] = smap.to_pin(data.qpos, data.qvel, data.xmat[base].reshape(3, 3))
                Qr[j] = ref[0]
                sole_f[j], sole_cop[j], zmp[j] = sole_wrenches(model, data, feet)
                if self.push is not None:
                    on = self.push[0] <= t < self.push[1]
                    data.xfrc_applied[base, :3] = self.push[2] if on else 0.0
                if not isinstance(law, ContactConsistentCT):  # wbc: for the step adjuster and the force ramps
                    law.clock = (t, phases[which[i]].start, phase_end[which[i]])  # now, the phase's start, end [s]
                    law.lifting = lifting[which[i]]
                tau[j], bad, (period_f[j], period_cop[j]) = self._control(
                    model, data, smap, law, ref, sides[which[i]], Q[j], V[j], effort, watch, self.substeps, feet)
                A[j] = smap.acceleration_to_pin(data.qacc, data.qvel, data.xmat[base].reshape(3, 3))
                if bad is not None:  # the run ends at MuJoCo's first warning
                    A[j] = np.nan
                    failure, k = (t + bad[0] * dt / self.substeps, bad[1]), j + 1
                    break
                if progress is not None and (j + 1 == n or which[plan.index(times[j + 1])] != which[i]):
                    progress(int(which[i]) + 1, len(phases))
        ground = sole_f[:k].sum(axis=1)
        nan = np.full((k, pm.nv - 6), np.nan)
        return PlantRun(time=times[:k], step_index=step[:k], q=Q[:k], qd=V[:k], qdd=A[:k], q_ref=Qr[:k], tau=tau[:k],
                        voltage=nan, current=nan.copy(), ground_force=ground, sole_force=sole_f[:k],
                        sole_cop=sole_cop[:k], zmp=zmp[:k], lifted=ground[:, 2] <= 0.0,
                        period_sole_force=period_f[:k], period_sole_cop=period_cop[:k],
                        base_placement=np.repeat(np.eye(4)[None], k, axis=0), mirrored=np.zeros(k, dtype=bool),
                        failure=failure)

    def resolve_engine(self, law: str) -> str:
        """The loop that runs law ``law`` (``"wbc"`` or ``"ct"``): ``"compiled"`` or ``"python"``."""
        from biped_pin.sim.native_contact import resolve

        return resolve(self.engine, law)

    def _compiled(self, pm, model, data, law, times: Array, plan, which, phases, phase_end, sides, lifting,
                  smap: StateMap, feet, base: int, dt: float, progress: Progress, watch: Watch):
        """The stand and walk in the compiled loop: (samples logged, failure, the log's arrays);
        0 samples and a failure when it failed while standing.
        """
        import mujoco

        from biped_pin.sim import native_contact
        from biped_pin.sim.mujoco_watch import STANDING_FORCE

        weight = float(mujoco.mj_getTotalmass(model) * np.linalg.norm(model.opt.gravity))
        k, kind, tick, done, force, _, *out = native_contact.run(
            pm, model, data, law, times, plan, which, np.array([ph.start for ph in phases]), np.array(phase_end),
            sides, lifting, smap, feet, base, self.substeps, int(round(self.settle / dt)), STANDING_FORCE * weight,
            self.push, progress)
        what = watch.check(data) or "a non-finite acceleration"
        if kind == 1:
            return 0, (-self.settle + tick * dt + done * dt / self.substeps, f"while standing before the walk: {what}"), out
        if kind == 2:
            trouble = standing_trouble(force, (0, 1), weight)
            return 0, (-self.settle + (tick + 1) * dt, f"while standing before the walk: {trouble}"), out
        return k, ((float(times[tick]) + done * dt / self.substeps, what) if kind == 3 else None), out

    def _stand(self, model, data, smap: StateMap, law, hold, effort: Array, watch: Watch, feet, base: int,
               dt: float) -> tuple[float, str] | None:
        """Stand ``settle`` seconds on both soles, reference held; a failure (time [s] before
        the walk, what) if MuJoCo warned, a sole lifted or the ground's force blew up.
        """
        import mujoco

        from biped_pin.sim.contact_forces import sole_wrenches

        weight = float(mujoco.mj_getTotalmass(model) * np.linalg.norm(model.opt.gravity))
        for s in range(int(round(self.settle / dt))):
            q, v = smap.to_pin(data.qpos, data.qvel, data.xmat[base].reshape(3, 3))
            bad = self._control(model, data, smap, law, hold, ("right", "left"), q, v, effort, watch, self.substeps)[1]
            if bad is not None:
                return -self.settle + s * dt + bad[0] * dt / self.substeps, f"while standing before the walk: {bad[1]}"
            trouble = standing_trouble(sole_wrenches(model, data, feet)[0], (0, 1), weight)
            if trouble is not None:
                return -self.settle + (s + 1) * dt, f"while standing before the walk: {trouble}"
        return None

    @staticmethod
    def _control(model, data, smap: StateMap, law, ref, sides, q: Array, v: Array, effort: Array,
                 watch: Watch, substeps: int, feet=None) -> tuple[Array, tuple[int, str] | None, tuple[Array, Array]]:
        """One control period: the law at the current state, saturated at the joints' effort
        limits [N m], then ``substeps`` MuJoCo steps. Returns the torque applied, at the first
        MuJoCo warning (substeps done, what it warned), and the soles' wrenches over the
        period (:class:`~biped_pin.sim.contact_forces.PeriodWrench`; with ``feet``, the soles'
        geoms, else not read: zero forces, NaN CoPs).
        """
        import mujoco

        from biped_pin.sim.contact_forces import PeriodWrench, sole_wrenches

        tau = np.clip(law.torque(q, v, *ref, sides), -effort, effort)
        data.ctrl[smap.act] = tau
        counted = data.warning.number
        period = PeriodWrench()
        for j in range(substeps):
            mujoco.mj_step(model, data)
            if feet is not None:
                F, cop, _ = sole_wrenches(model, data, feet)
                period.add(F, cop)
            if counted.any() or not np.isfinite(data.qacc).all():
                return tau, (j + 1, watch.check(data) or "a non-finite acceleration"), period.mean()
        return tau, None, period.mean()


__all__ = ["MAX_SETTLE", "SUBSTEPS", "FloatingContactPlant", "StateMap"]
