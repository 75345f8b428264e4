"""Balance-controlled whole-body walking: the DCM stabiliser on a torque-limited QP.

Each control tick, on the measured state (q, v):

1. the plan's references at that time (q_ref, v_ref, a_ref) give, by forward
   kinematics, the planned CoM (position, velocity, acceleration), the swing sole's
   pose, velocity and acceleration, and the base's orientation;
2. the DCM stabiliser (:mod:`biped_pin.control.dcm`) turns the measured CoM's
   error into a commanded CoM acceleration (a ZMP command);
3. the whole-body QP (:mod:`biped_pin.control.task_qp`) finds the accelerations,
   contact wrenches and joint torques that realise it best within the friction
   cones, the soles' CoP rectangles and the joints' effort limits, the swing sole,
   the base and the posture tracking the plan by PD.

The law has the signature of :class:`~biped_pin.control.whole_body.ContactConsistentCT`
(``torque(q, v, q_ref, v_ref, a_ref, sides)``), so a plant runs either.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.control.dcm import DcmStabiliser
from biped_pin.control.task_qp import LWA, Solution, TaskWeights, WholeBodyQP

Array = NDArray[np.float64]


class BalancedWholeBody:
    """The law of the module docstring on one floating-base model.

    Args:
        biped: A floating-base biped. model: the Pinocchio model the law uses.
        height: The stabiliser's pendulum height above the floor [m].
        k_dcm: The DCM error's convergence rate [1/s] (0: no balance feedback).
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
        com_acc = self.stabiliser.com_acceleration(c, cd, c_ref, cd_ref, cdd_ref)
        swing = None
        free = [s for s in ("right", "left") if s not in sides]
        if free:
            fid = self.qp.fid[free[0]]
            swing = {"side": free[0], "pose": dr.oMf[fid].copy(),
                     "velocity": pin.getFrameVelocity(m, dr, fid, LWA).vector.copy(),
                     "acceleration": pin.getFrameClassicalAcceleration(m, dr, fid, LWA).vector.copy()}
        R_ref = pin.Quaternion(q_ref[6], *q_ref[3:6]).normalized().matrix()
        R = pin.Quaternion(q[6], *q[3:6]).normalized().matrix()
        base_acc = R_ref @ a_ref[3:6] + w.kv_base * (R_ref @ v_ref[3:6] - R @ v[3:6]) \
            + w.kp_base * pin.log3(R_ref @ R.T)
        posture = a_ref[6:] + w.kv_posture * (v_ref[6:] - v[6:]) + w.kp_posture * pin.difference(m, q, q_ref)[6:]
        self.last = self.qp.solve(q, v, com_acc, swing, base_acc, posture, sides)
        return self.last.tau


__all__ = ["BalancedWholeBody"]
