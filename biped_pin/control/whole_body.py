"""Computed torque for a floating-base biped whose feet are held: contact-consistent.

The desired acceleration a* = a_d + Kv (v_d - v) + Kp (q_d - q) (the difference
taken on the configuration space) must satisfy

    M a* + h = S^T tau + J^T lambda

with the soles' Jacobian J (LOCAL at each sole). The actuated torques tau and
the contact wrenches lambda are its solution: the computed-torque law (2.64) for
a robot whose feet are held. In single support the split is unique (least
squares); in double support a QP keeps each sole's wrench unilateral, inside the
friction pyramid and with its CoP in the sole (:mod:`biped_pin.sim.wrench_qp`).

The law sees only its own Pinocchio model: the constrained plant holds the feet
exactly as the law assumes, the MuJoCo contact plant does not.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidParameter
from biped_pin.sim.wrench_qp import closest_split, exact_split, regularisation_weights, sole_constraints

Array = NDArray[np.float64]
COP_MARGIN = 0.01  # [m] how far inside its sole's edges the double-support split keeps each CoP


class PlanReference:
    """A floating-base plan sampled at a constant period, read at any time.

    The plan's velocities and accelerations are interpolated linearly between its
    samples and the configuration on the configuration space: second differences
    of an interpolated q would put all the acceleration at the knots (ten times
    too large, for a tenth of the time).

    Args:
        model: The Pinocchio model. time: the plan's sample times [s] (n,).
        q, v, a: its configurations (n, nq), velocities and accelerations (n, nv).
    """

    def __init__(self, model: pin.Model, time: Array, q: Array, v: Array, a: Array):
        self.model, self.time, self.q, self.v, self.a = model, time, q, v, a
        self.step = float(time[1] - time[0])

    def index(self, t: float) -> int:
        """The plan sample at or before time ``t`` [s]."""
        return min(int((t - self.time[0]) / self.step + 1e-9), self.time.size - 1)

    def at(self, t: float) -> tuple[Array, Array, Array]:
        """(q, v, a) at time ``t`` [s]."""
        i = min(self.index(t), self.time.size - 2)
        s = min(max((t - self.time[i]) / self.step, 0.0), 1.0)
        return (pin.interpolate(self.model, self.q[i], self.q[i + 1], s), (1 - s) * self.v[i] + s * self.v[i + 1],
                (1 - s) * self.a[i] + s * self.a[i + 1])


class ContactConsistentCT:
    """The law on one floating-base model.

    Args:
        biped: A floating-base biped (:class:`~biped_pin.robot.registry.FloatingBiped`).
        model: The Pinocchio model the law uses (the biped's, or a copy with other armature).
        kp: Proportional gain of the error dynamics [1/s^2].
        kv: Derivative gain [1/s].
        wrench: The double-support split: ``"qp"`` or ``"lstsq"`` (minimum norm).
        friction: The floor's friction coefficient the QP's pyramid assumes.
        cop_margin: The double-support QP keeps each sole's CoP this far inside the
            edges of its support rectangle [m]: a CoP on an edge is a foot about to
            tip, which a held foot does not show and a real floor does.
    """

    name = "computed torque"

    def __init__(self, biped, model: pin.Model, kp: float = 400.0, kv: float = 40.0, wrench: str = "qp",
                 friction: float = 1.0, cop_margin: float = COP_MARGIN):
        if wrench not in ("qp", "lstsq"):
            raise InvalidParameter(f"wrench = {wrench!r}, expected 'qp' or 'lstsq'")
        self.model, self.data = model, model.createData()
        self.kp, self.kv, self.wrench = float(kp), float(kv), wrench
        self.fid = {"right": model.getFrameId(biped.spec.right_sole), "left": model.getFrameId(biped.spec.left_sole)}
        self.n_act = model.nv - 6
        self.S_T = np.zeros((model.nv, self.n_act))
        self.S_T[6:] = np.eye(self.n_act)
        extent = []
        for side in ("right", "left"):
            P = biped.support_polygon(side)
            x0, x1, y0, y1 = P[:, 0].min(), P[:, 0].max(), P[:, 1].min(), P[:, 1].max()
            mx, my = min(cop_margin, (x1 - x0) / 4), min(cop_margin, (y1 - y0) / 4)
            extent.append((x0 + mx, x1 - mx, y0 + my, y1 - my))
        self.G_ds, self.h_ds = sole_constraints(extent, friction, self.n_act)
        self.w_ds = regularisation_weights(self.n_act, 2)
        self.fallbacks = 0  # double-support ticks where no split met the constraints (the closest was taken)

    def desired_acceleration(self, q: Array, v: Array, q_ref: Array, v_ref: Array, a_ref: Array) -> Array:
        """a* of the error dynamics [rad/s^2 or m/s^2] (nv,)."""
        return a_ref + self.kv * (v_ref - v) + self.kp * pin.difference(self.model, q, q_ref)

    def torque(self, q: Array, v: Array, q_ref: Array, v_ref: Array, a_ref: Array,
               sides: Sequence[str]) -> Array:
        """The actuated torques [N m] (nv - 6,) with the soles ``sides`` held."""
        m, d = self.model, self.data
        a_star = self.desired_acceleration(q, v, q_ref, v_ref, a_ref)
        pin.computeAllTerms(m, d, q, v)
        J = np.vstack([pin.getFrameJacobian(m, d, self.fid[s], pin.ReferenceFrame.LOCAL) for s in sides])
        Aw, bw = np.hstack([self.S_T, J.T]), d.M @ a_star + d.nle
        x = None
        if self.wrench == "qp" and len(sides) == 2:
            x = exact_split(Aw, bw, self.G_ds, self.h_ds, self.w_ds)
            if x is None:  # no wrench inside the constraints realises a*: the closest that does not break them
                self.fallbacks += 1
                x = closest_split(Aw, bw, self.G_ds, self.h_ds, self.w_ds)
        if x is None:  # single support (a unique split), or DAQP failed
            x = np.linalg.lstsq(Aw, bw, rcond=None)[0]
        return x[:self.n_act]


__all__ = ["COP_MARGIN", "ContactConsistentCT", "PlanReference"]
