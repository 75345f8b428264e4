"""Forward kinematics of many configurations at once, in numpy.

For a fixed-base Pinocchio model of revolute joints about x, y or z (the thesis
robot), every joint's world placement over N configurations is a chain of
batched 3x3 products, joint by joint in the tree's order:

    oMi[j] = oMi[parent(j)] * jointPlacement[j] * Rot_axis(q_j)

so the log of a 10,000-sample walk needs seven batched products instead of
10,000 Python calls of Pinocchio's forward kinematics. Pinocchio stays the
reference: the tests compare the two to 1e-12.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]
_AXIS = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


def _rotations(angle: Array, axis: int) -> Array:
    """(N, 3, 3) rotations by ``angle`` [rad] about the coordinate axis ``axis``."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((angle.size, 3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R[:, axis, axis] = 1.0
    R[:, i, i], R[:, i, j], R[:, j, i], R[:, j, j] = c, -s, s, c
    return R


def joint_placements(model: pin.Model, Q: ArrayLike) -> tuple[Array, Array]:
    """World rotations (N, njoints, 3, 3) and translations (N, njoints, 3) of every joint."""
    QQ = np.atleast_2d(np.asarray(Q, dtype=float))
    n = QQ.shape[0]
    R = np.empty((n, model.njoints, 3, 3))
    p = np.empty((n, model.njoints, 3))
    R[:, 0], p[:, 0] = np.eye(3), 0.0
    for j in range(1, model.njoints):
        axis = _AXIS.get(model.joints[j].shortname())
        if axis is None:
            raise InvalidParameter(f"joint {model.names[j]!r} is a {model.joints[j].shortname()}; batched forward "
                                   "kinematics takes revolute joints about x, y or z")
        parent, P = model.parents[j], model.jointPlacements[j]
        Rp = _times_constant(R[:, parent], P.rotation)
        p[:, j] = p[:, parent] + _times_vector(R[:, parent], P.translation)
        _rotate_columns(Rp, QQ[:, model.joints[j].idx_q], axis, R[:, j])
    return R, p


def _times_constant(R: Array, C: Array) -> Array:
    """R @ C for a constant rotation C: a copy when C is exactly the identity (the same
    numbers the product gives: every term but one is an exact zero).
    """
    return R.copy() if np.array_equal(C, np.eye(3)) else R @ C


def _times_vector(R: Array, v: Array) -> Array:
    """R @ v for (N, 3, 3) and a constant (3,), column by column, summed in the product's order."""
    return R[:, :, 0] * v[0] + R[:, :, 1] * v[1] + R[:, :, 2] * v[2]


def _rotate_columns(Rp: Array, angle: Array, axis: int, out: Array) -> None:
    """out = Rp @ Rot_axis(angle), (N, 3, 3), by mixing two columns: the product's own
    non-zero terms, summed in the same order, without a batched 3x3 product.
    """
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out[:, :, axis] = Rp[:, :, axis]
    out[:, :, i] = Rp[:, :, i] * c + Rp[:, :, j] * s
    out[:, :, j] = Rp[:, :, i] * -s + Rp[:, :, j] * c


def frame_placements(model: pin.Model, R: Array, p: Array, frames: list[int]) -> tuple[Array, Array]:
    """World rotations (N, F, 3, 3) and translations (N, F, 3) of the given frame ids."""
    out_R = np.empty((R.shape[0], len(frames), 3, 3))
    out_p = np.empty((R.shape[0], len(frames), 3))
    for k, fid in enumerate(frames):
        f = model.frames[fid]
        Rj, pj = R[:, f.parentJoint], p[:, f.parentJoint]
        out_R[:, k] = Rj if np.array_equal(f.placement.rotation, np.eye(3)) else Rj @ f.placement.rotation
        out_p[:, k] = pj + _times_vector(Rj, f.placement.translation)
    return out_R, out_p


def frame_positions(model: pin.Model, R: Array, p: Array, frames: list[int]) -> Array:
    """World positions (N, F, 3) of the given frame ids (:func:`frame_placements` without
    the rotations).
    """
    out = np.empty((R.shape[0], len(frames), 3))
    for k, fid in enumerate(frames):
        f = model.frames[fid]
        out[:, k] = p[:, f.parentJoint] + _times_vector(R[:, f.parentJoint], f.placement.translation)
    return out


def centre_of_mass(model: pin.Model, R: Array, p: Array) -> Array:
    """The whole-body centre of mass (N, 3) [m] from the joints' placements, the fixed
    base's own body included (Pinocchio's ``centerOfMass`` leaves it out).
    """
    total, acc = 0.0, np.zeros((R.shape[0], 3))
    for j in range(model.njoints):
        inertia = model.inertias[j]
        if inertia.mass == 0.0:
            continue
        acc += inertia.mass * (p[:, j] + _times_vector(R[:, j], inertia.lever))
        total += inertia.mass
    return acc / total


__all__ = ["centre_of_mass", "frame_placements", "joint_placements"]
