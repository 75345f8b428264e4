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

from biped_pin.control.base import Controller
from biped_pin.errors import InvalidParameter, ModelLoadError
from biped_pin.sim.contact_forces import sole_wrenches
from biped_pin.sim.motor import MotorBank
from biped_pin.sim.mujoco_model import mjcf
from biped_pin.sim.plant import PlannedPhase, PlantRun, Progress

Array = NDArray[np.float64]
SUBSTEPS = 4  # MuJoCo steps per control period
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
    """

    bases = ("welded",)
    contact = True

    def __init__(self, mode: str = "planar", friction: float = 1.0, settle: float = 0.5,
                 touching: tuple[str, ...] = ("right", "left"),
                 push: tuple[float, float, tuple[float, float, float]] | None = None,
                 distribution: str = "right"):
        if mode not in ("planar", "3d"):
            raise InvalidParameter(f"mode = {mode!r}, expected 'planar' or '3d'")
        if not (isinstance(friction, (int, float)) and np.isfinite(friction) and friction > 0):
            raise InvalidParameter(f"friction = {friction!r}, expected a finite number > 0")
        self.mode, self.friction, self.settle = mode, float(friction), float(settle)
        if not set(touching) <= {"right", "left"}:
            raise InvalidParameter(f"touching = {touching!r}, expected 'right' and/or 'left'")
        self.touching = tuple(touching)
        self.push = push
        if distribution not in ("right", "left"):
            raise InvalidParameter(f"distribution = {distribution!r}, expected 'right' or 'left'")
        self.distribution = distribution
        self.name = f"contact-{mode}"

    def build(self, biped, motors: MotorBank, dt: float):
        """The MuJoCo model and data of ``biped`` with these motors, at control period ``dt`` [s]."""
        try:
            import mujoco
        except ImportError as exc:
            raise ModelLoadError("MuJoCo is not installed (pip install 'biped-pin[contact]')") from exc
        gV, gE = motors.linear_coefficients()
        drag = gE + motors.r**2 * motors.fm  # back-EMF and motor friction [N m s/rad]
        soles = [(f"{leg}_sole", biped.sole_frame(leg), *np.ptp(biped.support_polygon(leg), axis=0))
                 for leg in ("right", "left")]
        xml = mjcf(self.body_model(biped), soles, self.mode, self.friction, dt / SUBSTEPS, motors.armature, drag)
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
        """Run the walk: each phase's law on the stance leg's coordinates, MuJoCo in between."""
        import mujoco

        if isinstance(controller, str):
            raise InvalidParameter("the contact plant takes a Controller; the engine resolves names")
        previous = mujoco.get_mju_user_warning()
        # MuJoCo reports an unstable simulation by writing MUJOCO_LOG.TXT into the current
        # folder; the run's own state says it (the verdict: diverged), so nothing is written.
        mujoco.set_mju_user_warning(lambda text: None)
        try:
            return self._run(biped, phases, controller, motors, dt, progress)
        finally:
            mujoco.set_mju_user_warning(previous)

    def _run(self, biped, phases: Sequence[PlannedPhase], controller: Controller,
             motors: MotorBank | None, dt: float, progress: Progress) -> PlantRun:
        import mujoco

        bank = MotorBank() if motors is None else motors
        model, data, gV = self.build(biped, bank, dt)
        nroot = 3 if self.mode == "planar" else 7
        nvroot = 3 if self.mode == "planar" else 6
        if self.mode == "3d":
            data.qpos[3] = 1.0  # the identity quaternion
        data.qpos[nroot:] = biped.q0
        mujoco.mj_forward(model, data)
        site = [model.site(f"{leg}_sole").id for leg in ("right", "left")]
        feet = [{model.geom(f"{leg}_sole").id} for leg in ("right", "left")]
        limited = bool(np.isfinite(bank.v_max).any())
        n = sum(ph.reference.time.size for ph in phases) - (len(phases) - 1)
        out = {k: np.empty((n, 7)) for k in ("q", "qd", "qdd", "q_ref", "voltage")}
        base, sole_f, zmp = np.empty((n, 4, 4)), np.zeros((n, 2, 3)), np.zeros((n, 3))
        sole_cop = np.full((n, 2, 3), np.nan)
        time, which, mirrored = np.empty(n), np.empty(n, dtype=np.int64), np.empty(n, dtype=bool)
        torso = model.body(TORSO_BODY).id if self.push else -1
        self._stand(model, data, controller, bank, gV, biped.q0, nroot, nvroot, dt, limited)
        k = 0
        for i, ph in enumerate(phases):
            left = ph.phase == "ss-left"
            controller.reset()
            ref = ph.reference
            for s in range(0 if i == 0 else 1, ref.time.size):
                qj, vj = data.qpos[nroot:].copy(), data.qvel[nvroot:].copy()
                q, qd = (-qj[::-1], -vj[::-1]) if left else (qj, vj)
                r = ref.at(s)
                tau_cmd = controller.torque(float(ref.time[s]), q, qd, r)
                qdd_exp = controller.expected_acceleration() if controller.compensates_motor_inertia else None
                V = bank.voltage(tau_cmd, qd, qdd_exp)
                V = bank.clip(V) if limited else V
                # The log: the state this sample's law saw, and the ground's wrench on the soles.
                time[k], which[k], mirrored[k] = ph.start + ref.time[s], i, left
                out["q"][k], out["qd"][k], out["q_ref"][k], out["voltage"][k] = q, qd, r.q, V
                j_st = 1 if left else 0
                base[k] = np.eye(4)
                base[k, :3, :3] = data.site_xmat[site[j_st]].reshape(3, 3)
                base[k, :3, 3] = data.site_xpos[site[j_st]]
                sole_f[k], sole_cop[k], zmp[k] = sole_wrenches(model, data, feet)
                ctrl = gV * V
                data.ctrl[:] = -ctrl[::-1] if left else ctrl
                if self.push is not None:
                    on = self.push[0] <= time[k] < self.push[1]
                    data.xfrc_applied[torso, :3] = self.push[2] if on else 0.0
                for _ in range(SUBSTEPS):
                    mujoco.mj_step(model, data)
                qa = data.qacc[nvroot:]
                out["qdd"][k] = -qa[::-1] if left else qa
                k += 1
                if not np.all(np.isfinite(data.qpos)):
                    return self._cut(out, base, sole_f, sole_cop, zmp, time, which, mirrored, k, bank)
            if progress is not None:
                progress(i + 1, len(phases))
        return self._cut(out, base, sole_f, sole_cop, zmp, time, which, mirrored, k, bank)

    def _stand(self, model, data, controller: Controller, bank: MotorBank, gV: Array, q0: Array, nroot: int,
               nvroot: int, dt: float, limited: bool) -> None:
        """Hold the initial posture for ``settle`` seconds (see the class docstring)."""
        import mujoco

        from biped_pin.control.base import JointReference

        controller.reset()
        hold = JointReference(q0.copy(), np.zeros(7), np.zeros(7))
        for s in range(int(round(self.settle / dt))):
            q, qd = data.qpos[nroot:].copy(), data.qvel[nvroot:].copy()
            tau = controller.torque(s * dt, q, qd, hold)
            qdd_exp = controller.expected_acceleration() if controller.compensates_motor_inertia else None
            V = bank.voltage(tau, qd, qdd_exp)
            data.ctrl[:] = gV * (bank.clip(V) if limited else V)
            for _ in range(SUBSTEPS):
                mujoco.mj_step(model, data)

    @staticmethod
    def _cut(out, base, sole_f, sole_cop, zmp, time, which, mirrored, k, bank) -> PlantRun:
        """The run up to sample k (a diverged simulation stops where its state went non-finite)."""
        o = {key: v[:k] for key, v in out.items()}
        tau = bank.joint_torque(o["voltage"], o["qd"], o["qdd"])
        ground = sole_f[:k].sum(axis=1)
        return PlantRun(time=time[:k], step_index=which[:k], q=o["q"], qd=o["qd"], qdd=o["qdd"], q_ref=o["q_ref"], tau=tau,
                        voltage=o["voltage"], current=bank.current(o["voltage"], o["qd"]), ground_force=ground,
                        sole_force=sole_f[:k], sole_cop=sole_cop[:k], zmp=zmp[:k], lifted=ground[:, 2] <= 0.0,
                        base_placement=base[:k],
                        mirrored=mirrored[:k])


__all__ = ["SUBSTEPS", "TORSO_BODY", "ContactPlant"]
