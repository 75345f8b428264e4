"""Balance-controlled whole-body walking: the DCM stabiliser on a torque-limited QP.

Each control tick, on the measured state (q, v):

1. the plan's references at that time (q_ref, v_ref, a_ref) give, by forward
   kinematics, the planned CoM (position, velocity, acceleration), the swing sole's
   pose, velocity and acceleration, and the base's orientation;
2. the DCM stabiliser (:mod:`biped_pin.control.dcm`) turns the measured CoM's
   error into a commanded CoM acceleration (a ZMP command), and in single support
   the step adjuster (:mod:`biped_pin.control.step_adjust`) moves the swing sole's
   landing by the DCM error the ankle cannot hold (the plan follows at touchdown);
3. the whole-body QP (:mod:`biped_pin.control.task_qp`) finds the accelerations,
   contact wrenches and joint torques that realise it best within the friction
   cones, the soles' CoP rectangles and the joints' effort limits, the swing sole,
   the base and the posture tracking the plan by PD.

A push towards the stance sole's outside moves the DCM where the QP's CoP rectangle
cannot follow and the swing sole is on the other side: past :data:`RECOVERY_ERROR` the
law recovers (the ankle given its sole's width, the CoM task weighed lower against the
momentum, base and posture tasks; the swing sole may land inward up to a clearance from
the stance sole at all times), until a single support starts without the error.

Contact transitions (measured on Talos's double supports, docs/control.md): a sole the
plan has landed but whose lowest corner is still above the floor (:data:`TOUCH_HEIGHT`)
stays a swing sole, sent down at :data:`LANDING_SPEED`, until it touches (for at most
:data:`LATE_LIMIT`); a sole that has just touched, and the sole that leaves at the end of
a double support, carry a normal force the QP bounds by a ramp over :data:`FORCE_RAMP`
(from zero after touchdown, to zero at lift-off), so that no sole is asked for a load the
floor does not give it.

The law has the signature of :class:`~biped_pin.control.whole_body.ContactConsistentCT`
(``torque(q, v, q_ref, v_ref, a_ref, sides)``), so a plant runs either; a plant that
knows the walk's time sets ``clock`` (now, the phase's start and end [s]) before each
call, which the step adjuster, the wait for a late sole and the force ramps need (without
it the footholds are the plan's, a planned sole is on the floor, no force is ramped), and
``lifting``, the sole that leaves the floor at the end of the current double support
(None: neither).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.control.dcm import DcmStabiliser
from biped_pin.control.step_adjust import StepAdjuster, inward_limit
from biped_pin.control.task_qp import LWA, Solution, TaskWeights, WholeBodyQP

Array = NDArray[np.float64]
LANDING_FREEZE = 0.8
"""The landing is recomputed until this fraction of the single support, then held (a
target that still moves as the sole lands would land it moving)."""
TOUCH_HEIGHT = 0.0
"""A sole whose lowest corner is higher than this above the floor [m] is not on it: the
QP gives no wrench to a sole in the air (counted on the floor from its frame within
0.05 mm of it, a landing sole was given one with its CoP at a corner of its rectangle,
turned 0.1-0.45 mrad in the air and landed on an edge; docs/control.md)."""
LANDING_SPEED = 0.005
"""The speed [m/s] at which a sole planned on the floor but still above it is sent down
(at 0.01 m/s a landing sole bounced 0.015 mm off MuJoCo's floor and rocked on its edges;
docs/control.md)."""
LATE_LIMIT = 0.04
"""How long [s] into its double support a landed sole still above the floor is sent down;
after that it is taken as on the floor (waiting on, Talos lost a push of 130 N it then
survived with this limit; measured before the landing changes of 2026-12-24, after which
its largest push that way is 124 N, docs/control.md)."""
FORCE_RAMP = 0.01
"""The time [s] over which a sole's normal force bound rises from zero after it touches
and falls to zero before it lifts."""
RECOVERY_ERROR = 0.01
"""[m] A DCM error towards the stance sole's outside past which the law recovers, until a
single support starts with the lateral error within it (either way; the recovery may so
last several steps, or to the walk's end): the QP lets each CoP to within
:data:`~biped_pin.control.task_qp.RECOVERY_MARGIN` of its sole's sides and weighs the
CoM task by :attr:`~biped_pin.control.task_qp.TaskWeights.com_recovery` (docs/control.md:
without the recovery neither robot survives a 0.2 m/s push that way, which moves the DCM
about 0.05 m, and each of its parts is needed by at least one robot; unpushed, the lateral
error stays within 3 mm)."""


class BalancedWholeBody:
    """The law of the module docstring on one floating-base model.

    Args:
        biped: A floating-base biped. model: the Pinocchio model the law uses.
        height: The stabiliser's pendulum height above the floor [m].
        k_dcm: The DCM error's convergence rate [1/s]. 0 is no balance feedback at all:
            neither the ZMP nor the footholds respond to the DCM's error.
        friction: The floor's friction coefficient the QP assumes.
        weights: The QP's weights and gains.
    """

    name = "whole-body QP + DCM"

    def __init__(self, biped, model: pin.Model, height: float, k_dcm: float = 3.0, friction: float = 1.0,
                 weights: TaskWeights | None = None):
        self.model, self.ref_data = model, model.createData()
        g = float(np.linalg.norm(model.gravity.linear))
        self.stabiliser = DcmStabiliser(height, g, k_dcm)
        self.qp = WholeBodyQP(biped, model, friction, weights=weights)
        self.w = self.qp.w
        self.data = model.createData()
        self.last: Solution | None = None
        # how far the CoP can move from a sole's centre: half its rectangle, less the QP's margin [m]
        room = np.array([min((e[1] - e[0]) / 2 for e in self.qp.extent.values()),
                         min((e[3] - e[2]) / 2 for e in self.qp.extent.values())])
        # how far a swing sole may land inward: the soles' gap in the standing posture, less a clearance [m]
        stand = model.createData()
        pin.framesForwardKinematics(model, stand, biped.q0)
        across = abs(float((stand.oMf[self.qp.fid["left"]].translation - stand.oMf[self.qp.fid["right"]].translation)
                           @ stand.oMi[1].rotation[:, 1]))  # the soles' centres apart along the base's y [m]
        width = max(float(np.ptp(biped.support_polygon(s)[:, 1])) for s in ("right", "left"))
        self.adjuster = StepAdjuster(self.stabiliser.omega, room, inward=inward_limit(across, width)) \
            if k_dcm > 0 else None
        self.recovering = False  # the recovery of RECOVERY_ERROR's docstring
        self._recovery_swing: str | None = None  # the swing sole of the last single-support tick
        self.clock: tuple[float, float, float] | None = None  # (now, phase start, phase end) [s]
        self.lifting: str | None = None  # the sole that leaves at the double support's end
        self._landing: tuple[str, Array] | None = None  # the swing sole and its last adjustment [m]
        self._touched = {"right": -np.inf, "left": -np.inf}  # when each sole on the floor touched it [s]
        self.weight = self.qp.mass * g  # [N]
        self.corners = {s: np.asarray(biped.support_polygon(s), dtype=float) for s in ("right", "left")}  # [m]

    @property
    def failures(self) -> int:
        """Ticks where no torque within the effort limits realised the tasks (clipped instead)."""
        return self.qp.failures

    def torque(self, q: Array, v: Array, q_ref: Array, v_ref: Array, a_ref: Array, sides: Sequence[str]) -> Array:
        """The actuated torques [N m] (nv - 6,) with the soles ``sides`` on the floor."""
        m, dr, d, w = self.model, self.ref_data, self.data, self.w
        c_ref = pin.centerOfMass(m, dr, q_ref, v_ref, a_ref).copy()
        cd_ref, cdd_ref = dr.vcom[0].copy(), dr.acom[0].copy()
        pin.updateFramePlacements(m, dr)
        c = pin.centerOfMass(m, d, q, v).copy()
        cd = d.vcom[0].copy()
        sides, late, fmax = self._contacts(sides)
        free = [s for s in ("right", "left") if s not in sides]
        adj = self.adjuster
        if adj is not None and not free and self._landing is not None:  # touchdown: the plan follows the sole
            adj.touchdown(*self._landing)
            self._landing = None
        if adj is not None:
            c_ref[:2] += adj.offset
        com_acc = self.stabiliser.com_acceleration(c, cd, c_ref, cd_ref, cdd_ref)
        swing = None
        if free:
            fid = self.qp.fid[free[0]]
            swing = {"side": free[0], "pose": dr.oMf[fid].copy(),
                     "velocity": pin.getFrameVelocity(m, dr, fid, LWA).vector.copy(),
                     "acceleration": pin.getFrameClassicalAcceleration(m, dr, fid, LWA).vector.copy()}
            if free[0] in late:  # down onto the floor where it was to land
                swing["velocity"][:], swing["acceleration"][:] = 0.0, 0.0
                swing["velocity"][2] = -LANDING_SPEED
                if adj is not None and self._landing is not None:
                    swing["pose"].translation[:2] += adj.swing_shift(free[0], self._landing[1], 1.0, 1.0)[0]
            elif adj is not None and self.clock is not None:
                now, t0, t1 = self.clock
                s = (now - t0) / (t1 - t0)
                error = self.stabiliser.dcm(c, cd) - self.stabiliser.dcm(c_ref, cd_ref)
                self._recover(free[0], error)
                if self._landing is None or s < LANDING_FREEZE:
                    self._landing = (free[0], adj.landing(error, t1 - now, free[0]))
                shift, rate, acc = adj.swing_shift(free[0], self._landing[1], s, t1 - t0)
                swing["pose"].translation[:2] += shift
                swing["velocity"][:2] += rate
                swing["acceleration"][:2] += acc
        R_ref = pin.Quaternion(q_ref[6], *q_ref[3:6]).normalized().matrix()
        R = pin.Quaternion(q[6], *q[3:6]).normalized().matrix()
        base_acc = R_ref @ a_ref[3:6] + w.kv_base * (R_ref @ v_ref[3:6] - R @ v[3:6]) \
            + w.kp_base * pin.log3(R_ref @ R.T)
        posture = a_ref[6:] + w.kv_posture * (v_ref[6:] - v[6:]) + w.kp_posture * pin.difference(m, q, q_ref)[6:]
        self.last = self.qp.solve(q, v, com_acc, swing, base_acc, posture, sides, fmax, self.recovering)
        return self.last.tau

    def _recover(self, swing: str, error: Array) -> None:
        """Begins or ends the recovery in a single support with sole ``swing`` in the air and
        the DCM's error ``error`` [m] (2,): it begins at an error towards the stance sole's
        outside past :data:`RECOVERY_ERROR` and goes on into the next single support if the
        error is still past it there, either way (the landing that caught it leaves the DCM
        inside the new stance sole).
        """
        large = abs(float(error[1])) > RECOVERY_ERROR
        outside = -1.0 if swing == "left" else 1.0  # the stance sole's outside: the right's is -y
        if swing != self._recovery_swing:  # a new single support
            self.recovering = self.recovering and large
        if error[1] * outside > RECOVERY_ERROR:
            self.recovering = True
        self._recovery_swing = swing

    def _contacts(self, planned: Sequence[str]) -> tuple[list[str], list[str], dict[str, float]]:
        """The soles on the floor this tick, the planned ones still above it, and the
        normal-force bounds [N] of the ramps (``self.data`` holds the measured state's
        joint placements).
        """
        now = None if self.clock is None else self.clock[0]
        on, late, fmax = [], [], {}
        for side in ("right", "left"):
            if side not in planned:
                self._touched[side] = np.inf  # in the air
                continue
            if self._touched[side] == np.inf:  # the plan has landed it: is it on the floor?
                fid = self.qp.fid[side]
                pin.updateFramePlacement(self.model, self.data, fid)
                waited = np.inf if now is None else now - self.clock[1]  # type: ignore[index]  # no clock: no wait
                if self._lowest(side) > TOUCH_HEIGHT and waited < LATE_LIMIT:
                    late.append(side)
                    continue
                self._touched[side] = -np.inf if now is None else now
            on.append(side)
            if now is not None and now - self._touched[side] < FORCE_RAMP:
                fmax[side] = self.weight * max(now - self._touched[side], 0.0) / FORCE_RAMP
        if now is not None and len(on) == 2 and self.lifting in on:
            remaining = self.clock[2] - now  # type: ignore[index]  # [s] to the planned lift-off
            if remaining < FORCE_RAMP:
                fmax[self.lifting] = min(fmax.get(self.lifting, np.inf),
                                         self.weight * max(remaining, 0.0) / FORCE_RAMP)
        return on, late, fmax

    def _lowest(self, side: str) -> float:
        """The height above the floor [m] of sole ``side``'s lowest corner (``self.data``
        holds its frame's placement).
        """
        M = self.data.oMf[self.qp.fid[side]]
        R, z = M.rotation, float(M.translation[2])
        return min(z + R[2, 0] * x + R[2, 1] * y for x, y in self.corners[side])


__all__ = ["FORCE_RAMP", "LANDING_FREEZE", "LANDING_SPEED", "LATE_LIMIT", "RECOVERY_ERROR", "TOUCH_HEIGHT",
           "BalancedWholeBody"]
