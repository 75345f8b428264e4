"""The plants that hold the soles: welded to the floor, held by contact constraints, or by a perfect tracking.

- :class:`WeldedPlant` (``"welded"``): the thesis's model, the stance sole
  welded to the floor; ABA + motors (4.14) + RK4 in each single support, the
  change of base (2.39)-(2.40) between them (section 4.2).
- :class:`ConstrainedPlant` (``"constrained"``): a floating-base robot, its
  soles held by 6D contact constraints (Pinocchio's constrained dynamics).
- :class:`IdealPlant` (``"ideal"``): perfect tracking of a floating-base plan,
  the ZMP the motion demands (inverse dynamics).

Each is a :class:`~biped_pin.sim.plant.Plant`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.control.base import Controller
from biped_pin.errors import InvalidParameter
from biped_pin.kinematics.change_of_base import RIGHT_STANCE_AT_ORIGIN, swap_support, swapped_velocity
from biped_pin.sim.motor import MotorBank
from biped_pin.sim.plant import PlannedPhase, PlantRun, Progress
from biped_pin.sim.welded import simulate_step


class WeldedPlant:
    """The stance sole welded to the floor, the thesis's plant (see the module docstring)."""

    name = "welded"
    bases = ("welded",)

    def __init__(self, engine: str = "auto"):
        """``engine``: ``"auto"``, ``"compiled"`` or ``"python"`` (:func:`biped_pin.sim.welded.simulate`)."""
        from biped_pin.sim.native import ENGINES

        if engine not in ENGINES:
            raise InvalidParameter(f"engine = {engine!r}, expected one of {ENGINES}")
        self.engine = engine

    def run(self, biped, phases: Sequence[PlannedPhase], controller: Controller | str,
            motors: MotorBank | None, dt: float, progress: Progress = None) -> PlantRun:
        """Simulate each phase from where the last one ended, re-basing where the stance leg
        changes. In a double support (the thesis robot's ``ds_duration``) the next stance is
        welded and the other sole rests on the floor on its joints' torques alone: this
        plant cannot share the load between the feet (a contact plant does).
        """
        if isinstance(controller, str):
            raise InvalidParameter("the welded plant takes a Controller; the engine resolves names")
        stance = RIGHT_STANCE_AT_ORIGIN
        q, qd = biped.q0.copy(), np.zeros(7)
        parts: list[dict[str, NDArray]] = []
        for i, ph in enumerate(phases):
            log = simulate_step(biped, ph.reference, controller, motors, q0=q, qd0=qd, engine=self.engine)
            sl = slice(1, None) if i > 0 else slice(None)  # a phase's first sample repeats the last one's time
            n = log.time[sl].size
            T = stance.placement.homogeneous
            zmp_model = np.column_stack([log.zmp[sl], np.zeros(n)])
            R = stance.placement.rotation @ (np.diag([1.0, -1.0, 1.0]) if stance.mirrored else np.eye(3))
            force = log.ground_force[sl] @ R.T
            soles = np.zeros((n, 2, 3))
            soles[:, 1 if stance.mirrored else 0] = force  # the welded stance sole carries it all
            zmp_world = stance.to_world(zmp_model)
            cop = np.full((n, 2, 3), np.nan)
            cop[:, 1 if stance.mirrored else 0] = np.where(log.lifted[sl, None], np.nan, zmp_world)
            parts.append(dict(
                time=log.time[sl] + ph.start, step_index=np.full(n, i), q=log.q[sl], qd=log.qd[sl], qdd=log.qdd[sl],
                q_ref=log.q_d[sl], tau=log.tau[sl], voltage=log.voltage[sl], current=log.current[sl],
                ground_force=force, sole_force=soles, sole_cop=cop, zmp=zmp_world, lifted=log.lifted[sl],
                base_placement=np.repeat(T[None], n, axis=0), mirrored=np.full(n, stance.mirrored),
            ))
            q, qd = log.q[-1], log.qd[-1]
            if progress is not None:
                progress(i + 1, len(phases))
            if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
                break  # the state diverged: the run ends here, the verdict says so
            if i < len(phases) - 1 and phases[i + 1].frame_leg != ph.frame_leg:
                # Change of base (2.39)-(2.40): the same posture, the other foot as base;
                # every pitch rate read from the other end of the chain.
                q, stance = swap_support(biped, q, stance)
                qd = swapped_velocity(qd)
        return PlantRun(**{k: np.concatenate([p[k] for p in parts]) for k in parts[0]})  # type: ignore[arg-type]


class ConstrainedPlant:
    """A floating base with its soles held by 6D contact constraints (see the module docstring).

    Args:
        kp, kv: Gains of the contact-consistent computed torque [1/s^2, 1/s].
        rotors: Keep the SRDF's reflected rotor inertias.
        baumgarte: (Kp, Kd) of the contact drift correction [1/s^2, 1/s].
        wrench: The double-support split: ``"qp"`` (feasible wrenches) or ``"lstsq"``.
        friction: The floor's friction coefficient (the QP's pyramid).
        engine: ``"auto"``, ``"compiled"`` or ``"python"``
            (:func:`biped_pin.sim.constrained.simulate_biped`).
    """

    name = "constrained"
    bases = ("floating",)

    def __init__(self, kp: float = 400.0, kv: float = 40.0, rotors: bool = True,
                 baumgarte: tuple[float, float] = (100.0, 20.0), wrench: str = "qp", friction: float = 1.0,
                 engine: str = "auto"):
        from biped_pin.sim.native_constrained import ENGINES

        if engine not in ENGINES:
            raise InvalidParameter(f"engine = {engine!r}, expected one of {ENGINES} for the constrained plant")
        self.kp, self.kv, self.rotors, self.baumgarte = kp, kv, rotors, baumgarte
        self.wrench, self.friction, self.engine = wrench, friction, engine

    def run(self, biped, phases: Sequence[PlannedPhase], controller: Controller | str,
            motors: MotorBank | None, dt: float, progress: Progress = None) -> PlantRun:
        """Track the whole planned motion in closed loop (computed torque made contact-consistent)."""
        from biped_pin.sim.constrained import simulate_biped

        if controller not in ("ct", "computed torque"):
            raise InvalidParameter(f"controller = {controller!r}: the constrained plant runs contact-consistent "
                                   "computed torque only, expected 'ct'")
        if motors is not None:
            raise InvalidParameter(f"{biped.name}: no motor model (its robot files have no electrical constants)")
        plan_time = np.concatenate([ph.start + ph.reference.time for ph in phases])
        plan_q = np.concatenate([ph.reference.q for ph in phases])
        plan_v = np.concatenate([ph.reference.qd for ph in phases])
        plan_a = np.concatenate([ph.reference.qdd for ph in phases])
        which = np.concatenate([np.full(ph.reference.time.size, i) for i, ph in enumerate(phases)])
        sides = [("right", "left") if ph.phase == "ds" else (ph.phase[3:],) for ph in phases]
        sim = simulate_biped(biped, plan_time, plan_q, plan_v, plan_a, [sides[i] for i in which], kp=self.kp,
                             kv=self.kv, dt=dt, rotors=self.rotors, baumgarte=self.baumgarte, wrench=self.wrench,
                             friction=self.friction, engine=self.engine)
        step = float(plan_time[1] - plan_time[0])
        idx = np.minimum(((sim.time - plan_time[0]) / step + 1e-9).astype(int), plan_time.size - 1)
        n = sim.time.size
        nan = np.full(sim.tau.shape, np.nan)
        if progress is not None:
            progress(len(phases), len(phases))
        return PlantRun(
            time=sim.time, step_index=which[idx], q=sim.q, qd=sim.v, qdd=sim.a, q_ref=sim.q_ref, tau=sim.tau,
            voltage=nan, current=nan.copy(), ground_force=sim.force, sole_force=sim.sole_force,
            sole_cop=sim.sole_cop, zmp=np.column_stack([sim.zmp, np.zeros(n)]), lifted=sim.force[:, 2] <= 0.0,
            base_placement=np.repeat(np.eye(4)[None], n, axis=0), mirrored=np.zeros(n, dtype=bool),
        )


class IdealPlant:
    """Perfect tracking of a floating-base plan: the log is the planned motion, its
    ZMP and ground force what the motion demands of the ground (full floating-base
    inverse dynamics, RNEA). Its joint torques are those the motion needs with the
    stance soles held: the contact-consistent inverse dynamics of
    :class:`~biped_pin.control.whole_body.ContactConsistentCT` at zero error (unique in
    single support; in double support the split of its QP). They are not saturated:
    a plan that needs more than a joint's ``effortLimit`` is judged ``saturates``.

    Args:
        friction: The floor's friction coefficient (the double-support split's pyramid).
    """

    name = "ideal"
    bases = ("floating",)

    def __init__(self, friction: float = 1.0):
        self.friction = friction

    def run(self, biped, phases: Sequence[PlannedPhase], controller: Controller | str,
            motors: MotorBank | None, dt: float, progress: Progress = None) -> PlantRun:
        """The plan itself, at its own sample period."""
        import pinocchio as pin

        time = np.concatenate([ph.start + ph.reference.time for ph in phases])
        Q = np.concatenate([ph.reference.q for ph in phases])
        V = np.concatenate([ph.reference.qd for ph in phases])
        A = np.concatenate([ph.reference.qdd for ph in phases])
        which = np.concatenate([np.full(ph.reference.time.size, i) for i, ph in enumerate(phases)])
        m = biped.robot.model
        d = m.createData()
        n = time.size
        force, zmp = np.empty((n, 3)), np.zeros((n, 3))
        for i in range(n):
            pin.rnea(m, d, Q[i], V[i], A[i])
            # RNEA updates liMi but not oMi; the free flyer hangs from the world: liMi[1] is its placement.
            f = d.liMi[1].act(d.f[1])  # the wrench the world must put on the robot, about the origin
            force[i] = f.linear
            if f.linear[2] > 0:
                zmp[i, :2] = [-f.angular[1] / f.linear[2], f.angular[0] / f.linear[2]]
        from biped_pin.control.whole_body import ContactConsistentCT

        law = ContactConsistentCT(biped, m, friction=self.friction)
        sides = [("right", "left") if ph.phase == "ds" else (ph.phase[3:],) for ph in phases]
        tau = np.array([law.torque(Q[i], V[i], Q[i], V[i], A[i], sides[which[i]]) for i in range(n)])
        nan = np.full((n, m.nv - 6), np.nan)
        soles = np.full((n, 2, 3), np.nan)  # double support: the ground's split is not logged
        cop = np.full((n, 2, 3), np.nan)
        for i, ph in enumerate(phases):
            if ph.phase != "ds":
                sel = which == i
                soles[sel, 0 if ph.phase == "ss-right" else 1] = force[sel]
                soles[sel, 1 if ph.phase == "ss-right" else 0] = 0.0
                cop[sel, 0 if ph.phase == "ss-right" else 1] = np.where((force[sel, 2] > 0)[:, None], zmp[sel], np.nan)
        if progress is not None:
            progress(len(phases), len(phases))
        return PlantRun(time=time, step_index=which, q=Q, qd=V, qdd=A, q_ref=Q.copy(), tau=tau, voltage=nan,
                        current=nan.copy(), ground_force=force, sole_force=soles, sole_cop=cop, zmp=zmp,
                        lifted=force[:, 2] <= 0.0,
                        base_placement=np.repeat(np.eye(4)[None], n, axis=0), mirrored=np.zeros(n, dtype=bool))


__all__ = ["ConstrainedPlant", "IdealPlant", "WeldedPlant"]
