"""The joint-torque regressor of Appendix A, (A.15): H qdd + C qd + g = Y(q, qd, qdd) theta.

theta stacks, per moving body, Pinocchio's ten dynamic parameters about the
body's joint frame (``Inertia.toDynamicParameters``):

    (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz)

[kg, kg m, kg m^2], and Y is ``pinocchio.computeJointTorqueRegressor``. The
thesis's own groupings (section 2.5) are combinations of these:
:data:`THESIS_GROUPS` writes A1, A2, A3 of its h(i, j) entries and the first
moments and inertias its entries use, as vectors over theta.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidInput

Array = NDArray[np.float64]

PARAMETERS = ("m", "mc_x", "mc_y", "mc_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz")
"""Pinocchio's dynamic parameters of one body, in its order."""


def parameters(model: pin.Model) -> Array:
    """theta of the model's moving bodies, (10 (njoints - 1),) [kg, kg m, kg m^2]."""
    return np.concatenate([model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)])


def parameter_names(model: pin.Model) -> list[str]:
    """``joint.parameter`` for each entry of theta (a body is named by its parent joint)."""
    return [f"{model.names[j]}.{p}" for j in range(1, model.njoints) for p in PARAMETERS]


def with_parameters(model: pin.Model, theta: ArrayLike) -> pin.Model:
    """A copy of ``model`` whose bodies have the dynamic parameters ``theta``."""
    th = np.asarray(theta, dtype=float)
    if th.shape != (10 * (model.njoints - 1),) or not np.all(np.isfinite(th)):
        raise InvalidInput(f"theta has shape {th.shape}, expected {10 * (model.njoints - 1)} finite values")
    m = model.copy()
    for k, j in enumerate(range(1, model.njoints)):
        m.inertias[j] = pin.Inertia.FromDynamicParameters(th[10 * k:10 * k + 10])
    return m


def regressor(model: pin.Model, data: pin.Data, q: Array, qd: Array, qdd: Array) -> Array:
    """Y(q, qd, qdd) (nv, 10 (njoints - 1)): Y theta = RNEA(q, qd, qdd) without armature."""
    return np.array(pin.computeJointTorqueRegressor(model, data, q, qd, qdd))


def stacked(model: pin.Model, Q: ArrayLike, QD: ArrayLike, QDD: ArrayLike) -> Array:
    """The regressors of N samples stacked, (N nv, p), sample-major (rows k nv ... k nv + nv - 1)."""
    Q, QD, QDD = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (Q, QD, QDD))
    if not (Q.shape[0] == QD.shape[0] == QDD.shape[0]):
        raise InvalidInput(f"q, qd, qdd have {Q.shape[0]}, {QD.shape[0]}, {QDD.shape[0]} samples, expected the same")
    d = model.createData()
    return np.vstack([regressor(model, d, Q[k], QD[k], QDD[k]) for k in range(Q.shape[0])])


def mixed_regressor(model: pin.Model, data: pin.Data, q: Array, qd: Array, v: Array, a: Array) -> Array:
    """Y with H(q) a + C(q, qd) v + g(q) = Y theta, C the Christoffel-symbol matrix.

    Slotine and Li's law needs C(q, qd) qd_r, not C(q, qd_r) qd_r. With Christoffel
    symbols C(q, u) w is a symmetric bilinear form in (u, w) (it is the bias
    c(q, u) = C(q, u) u of RNEA, polarised), so
    C(q, qd) v = (c(q, qd + v) - c(q, qd - v)) / 4, and the regressor is linear in
    its outputs: four calls of Pinocchio's.
    """
    zero = np.zeros(model.nv)
    Y = regressor(model, data, q, zero, a)  # H a + g
    Yp = regressor(model, data, q, qd + v, zero)
    Ym = regressor(model, data, q, qd - v, zero)  # the gravity terms cancel in the difference
    return Y + (Yp - Ym) / 4.0


def thesis_groups(model: pin.Model) -> dict[str, Array]:
    """Section 2.5's parameter groups of the thesis robot as vectors over theta.

    A1 = m1 lc1 + m7 l1, A2 = m2 lc2 + (m1 + m7) l2, A3 = m7 lc7 (below (2.62)):
    the first moments of the swing shin with the foot about the knee, of the swing
    thigh, shin and foot about the hip, and of the foot about the ankle. In
    Pinocchio's frames (the swing links hang along -z) each is minus the z first
    moment of a body plus the masses below it times the link's length.
    """
    names = parameter_names(model)
    idx = {n: i for i, n in enumerate(names)}
    p = len(names)

    def vec(terms: dict[str, float]) -> Array:
        v = np.zeros(p)
        for n, c in terms.items():
            v[idx[n]] += c
        return v

    l1 = abs(model.jointPlacements[model.getJointId("swing_ankle")].translation[2])  # swing shin [m]
    l2 = abs(model.jointPlacements[model.getJointId("swing_knee")].translation[2])  # swing thigh [m]
    return {
        "A1": vec({"swing_knee.mc_z": -1.0, "swing_ankle.m": l1}),
        "A2": vec({"swing_hip.mc_z": -1.0, "swing_knee.m": l2, "swing_ankle.m": l2}),
        "A3": vec({"swing_ankle.mc_z": -1.0}),
        "m4 l4": vec({"pelvis_torso_roll.mc_z": 1.0}),
    }


__all__ = ["PARAMETERS", "mixed_regressor", "parameter_names", "parameters", "regressor", "stacked",
           "thesis_groups", "with_parameters"]
