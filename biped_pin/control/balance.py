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

The law has the signature of :class:`~biped_pin.control.whole_body.ContactConsistentCT`
(``torque(q, v, q_ref, v_ref, a_ref, sides)``), so a plant runs either; a plant that
knows the walk's time sets ``clock`` (now, the phase's start and end [s]) before each
call, which the step adjuster needs (without it the footholds are the plan's).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.control.dcm import DcmStabiliser
from biped_pin.control.step_adjust import StepAdjuster
from biped_pin.control.task_qp import LWA, Solution, TaskWeights, WholeBodyQP

Array = NDArray[np.float64]
LANDING_FREEZE = 0.8
"""The landing is recomputed until this fraction of the single support, then held (a
target that still moves as the sole lands would land it moving)."""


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
        self.adjuster = StepAdjuster(self.stabiliser.omega, room) if k_dcm > 0 else None
        self.clock: tuple[float, float, float] | None = None  # (now, phase start, phase end) [s]
        self._landing: tuple[str, Array] | None = None  # the swing sole and its last adjustment [m]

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
            if adj is not None and self.clock is not None:
                now, t0, t1 = self.clock
                s = (now - t0) / (t1 - t0)
                if self._landing is None or s < LANDING_FREEZE:
                    error = self.stabiliser.dcm(c, cd) - self.stabiliser.dcm(c_ref, cd_ref)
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
        self.last = self.qp.solve(q, v, com_acc, swing, base_acc, posture, sides)
        return self.last.tau


__all__ = ["LANDING_FREEZE", "BalancedWholeBody"]
