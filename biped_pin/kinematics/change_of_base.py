"""The change of support at the end of a step, (2.39)-(2.40), Fig. 2.8.

The model always has its stance leg at y = 0 and its swing leg at y = +2 l3.
With the right leg in support that is the world's layout (y points left);
with the left leg in support the model is the world's mirror image in y. A
:class:`Stance` records the stance sole's world placement and which physical
leg it is, so that model points map to world points either way.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.checks import vector
from biped_pin.errors import InvalidInput

Array = NDArray[np.float64]
_MIRROR = np.diag([1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Stance:
    """Where the model's base, the stance sole, is in the world.

    Attributes:
        placement: World pose of the stance sole frame (rotation, translation [m]).
        leg: ``"right"`` or ``"left"``: the physical leg in support. With the
            left leg the model is mirrored in y.
    """

    placement: pin.SE3
    leg: str = "right"

    def __post_init__(self) -> None:
        if self.leg not in ("right", "left"):
            raise InvalidInput(f"leg = {self.leg!r}, expected 'right' or 'left'")

    @property
    def mirrored(self) -> bool:
        """True when the model is the world's mirror image (left leg in support)."""
        return self.leg == "left"

    def to_world(self, points: ArrayLike) -> Array:
        """Map model points (..., 3) [m] to world points."""
        P = np.asarray(points, dtype=float)
        if self.mirrored:
            P = P @ _MIRROR
        return P @ self.placement.rotation.T + self.placement.translation

    def rotation_to_world(self, R: ArrayLike) -> Array:
        """Map a model-frame rotation to the world, mirrored as a proper rotation."""
        Rm = np.asarray(R, dtype=float)
        if self.mirrored:
            Rm = _MIRROR @ Rm @ _MIRROR
        return self.placement.rotation @ Rm


RIGHT_STANCE_AT_ORIGIN = Stance(pin.SE3.Identity(), "right")
"""State 1 of Fig. 4.13: the right leg in support at the world origin."""


def swapped_configuration(q: ArrayLike) -> Array:
    """The configuration of the same posture with the other foot as the base.

    With every pitch measured from the same physical link, the new stance
    chain is the old swing chain read backwards: q' = -(q7, q6, q5, q4, q3, q2, q1).
    q4 changes sign because the model is mirrored in y at every swap.
    """
    return -vector(q, "q")[::-1].copy()


def swapped_velocity(qd: ArrayLike) -> Array:
    """The joint rates of the same motion with the other foot as the base, (2.40):
    qd' = -(qd7, ..., qd1), the time derivative of :func:`swapped_configuration`.
    """
    return -vector(qd, "qd")[::-1].copy()


def swap_support(robot: pin.RobotWrapper, q: ArrayLike, stance: Stance) -> tuple[Array, Stance]:
    """Change the base to the swing foot, (2.39)-(2.40).

    Args:
        robot: The model (for the swing sole's placement).
        q: Configuration at the end of the step [rad].
        stance: The current stance.

    Returns:
        (q_new, stance_new): the same physical posture with the other leg as the
        stance leg, and the new stance sole's world placement.
    """
    qv = vector(q, "q")
    fid = robot.model.getFrameId("swing_sole")
    pin.framesForwardKinematics(robot.model, robot.data, qv)
    sole = robot.data.oMf[fid]
    placement = pin.SE3(stance.rotation_to_world(sole.rotation), stance.to_world(sole.translation))
    new_leg = "left" if stance.leg == "right" else "right"
    return swapped_configuration(qv), Stance(placement, new_leg)


LANDMARK_NAMES = ("right_sole", "right_ankle", "right_knee", "right_hip", "pelvis_centre", "torso_point",
                  "left_hip", "left_knee", "left_ankle", "left_sole")
"""Physical landmarks, in a fixed order whichever leg is in support."""


def landmarks(robot: pin.RobotWrapper, q: ArrayLike, stance: Stance) -> dict[str, Array]:
    """World positions [m] of the physical joints, soles and torso point, keyed by
    physical name (``"right_knee"``, ``"left_sole"``, ``"torso_point"``, ...): one sample
    of :func:`model_landmarks`, placed by the stance.
    """
    points = stance.to_world(model_landmarks(robot, vector(q, "q")[None])[0][0])
    if stance.mirrored:
        points = points[_LEFT_STANCE_ORDER]
    return dict(zip(LANDMARK_NAMES, points))


_MODEL_FRAMES = ("stance_sole", "stance_shin", "stance_thigh", "pelvis", None, "torso_cog", "swing_thigh", "swing_shin",
                 "swing_foot", "swing_sole")
_LEFT_STANCE_ORDER = [9, 8, 7, 6, 4, 5, 3, 2, 1, 0]  # model points in LANDMARK_NAMES order, left leg in support


class LandmarkLayout(NamedTuple):
    """Where :func:`model_landmarks` reads its points, for a compiled kernel to do the same.

    Attributes:
        frames: The ten landmark frames' ids (:data:`_MODEL_FRAMES`' order, the pelvis for
            its centre), then the swing sole's.
        centre_index: The point that is the pelvis centre, ``centre`` [m] in its frame's axes.
        base_mass, base_lever: The stance foot's mass [kg] and CoM in its frame [m], which
            Pinocchio's centre of mass leaves out; moving_mass: the other bodies' [kg].
        left_order: The model's points in :data:`LANDMARK_NAMES` order in left stance.
    """

    frames: list[int]
    centre_index: int
    centre: Array
    base_mass: float
    base_lever: Array
    moving_mass: float
    left_order: list[int]


def landmark_layout(robot: pin.RobotWrapper) -> LandmarkLayout:
    """The :class:`LandmarkLayout` of ``robot``'s model."""
    m = robot.model
    ids = [m.getFrameId(f) if f is not None else m.getFrameId("pelvis") for f in _MODEL_FRAMES]
    l3 = robot.params.pelvis.length if robot.params is not None else 0.0835
    base = m.inertias[0]
    return LandmarkLayout([*ids, m.getFrameId("swing_sole")], _MODEL_FRAMES.index(None), np.array([0.0, l3, 0.0]),
                          float(base.mass), np.array(base.lever, dtype=float),
                          sum(m.inertias[j].mass for j in range(1, m.njoints)), list(_LEFT_STANCE_ORDER))


def model_landmarks(robot: pin.RobotWrapper, Q: ArrayLike, placements=None) -> tuple[Array, Array, Array]:
    """The landmarks of :func:`landmarks` for many configurations, in the model's frame
    (the stance sole): points (N, 10, 3) in the order of :data:`_MODEL_FRAMES` (stance
    leg first), the swing sole's rotation (N, 3, 3), and the whole-body CoM (N, 3) [m].

    ``placements``: optionally a function (model, Q, frame ids) -> (CoM of the moving
    bodies (N, 3), the frames' placements (N, F x 16, row-major 4 x 4)), such as the
    compiled :func:`biped_pin.sim.native.frame_kinematics`; by default all samples are
    computed at once in numpy (kinematics/batch.py). The two agree to rounding.
    """
    from biped_pin.kinematics.batch import centre_of_mass, frame_placements, frame_positions, joint_placements

    QQ = np.atleast_2d(np.asarray(Q, dtype=float))
    m = robot.model
    lay = landmark_layout(robot)
    ids, k, centre = lay.frames[:-1], lay.centre_index, lay.centre
    if placements is not None:
        com_moving, T = placements(m, QQ, lay.frames)
        T = T.reshape(QQ.shape[0], len(lay.frames), 4, 4)
        pts, Rp, rot = T[:, :-1, :3, 3].copy(), T[:, k, :3, :3], T[:, -1, :3, :3].copy()
        pts[:, k] += Rp[:, :, 0] * centre[0] + Rp[:, :, 1] * centre[1] + Rp[:, :, 2] * centre[2]
        # Pinocchio's centre of mass leaves out the fixed base's own body (the stance foot).
        moving = lay.moving_mass
        com = (com_moving * moving + lay.base_mass * lay.base_lever) / (moving + lay.base_mass)
        return pts, rot, com
    R, p = joint_placements(m, QQ)  # all samples at once (batched products, kinematics/batch.py)
    pts = frame_positions(m, R, p, ids)
    FR, Fp = frame_placements(m, R, p, [ids[k], m.getFrameId("swing_sole")])
    Rp = FR[:, 0]  # the pelvis centre, between the hips: R c + p written out (no BLAS)
    pts[:, k] = Fp[:, 0] + Rp[:, :, 0] * centre[0] + Rp[:, :, 1] * centre[1] + Rp[:, :, 2] * centre[2]
    rot = FR[:, 1]
    com = centre_of_mass(m, R, p)
    return pts, rot, com


def physical_order(points: Array, mirrored: ArrayLike) -> Array:
    """Model-ordered landmark points (N, 10, 3) reordered as :data:`LANDMARK_NAMES`
    (physical legs), per sample: the left leg in support swaps the legs' roles.
    """
    out = np.asarray(points).copy()
    left = np.asarray(mirrored, dtype=bool)
    out[left] = out[left][:, _LEFT_STANCE_ORDER]
    return out


def com_shift_at_swap(robot: pin.RobotWrapper, q: ArrayLike, stance: Stance) -> tuple[Array, float]:
    """World shift of the whole-body centre of mass caused by a swap [m].

    The thesis's model puts each leg's thigh and shin CoGs at lc from the knee
    and the ankle on the stance leg but at lc from the hip and the knee on the
    swing leg (0r_1, 0r_2 vs 0r_5, 0r_6 of section 2.5), so after a swap the
    same posture has its mass elsewhere.

    Returns:
        (shift, link_shift): the CoM's world displacement (3,), and the distance
        each leg link's own CoG moves along its link, |l - 2 lc| (largest) [m].
    """
    from biped_pin.kinematics.forward import com_position

    qv = vector(q, "q")
    before = stance.to_world(com_position(robot, qv))
    q2, s2 = swap_support(robot, qv, stance)
    after = s2.to_world(com_position(robot, q2))
    p = robot.params
    link_shift = 0.0 if p is None else max(abs(p.shin.length - 2 * p.shin.com), abs(p.thigh.length - 2 * p.thigh.com))
    return after - before, link_shift
