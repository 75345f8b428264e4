"""The same robot in MuJoCo: an MJCF written from the Pinocchio model.

Every body, joint placement, axis, mass, CoM and inertia tensor is copied from
the Pinocchio model (so both engines hold exactly the same rigid bodies), the
reflected rotor inertias r^2 Jm become joint ``armature``, the motors' back-EMF
and friction joint ``damping``, and each joint gets a ``motor`` actuator whose
control is the torque r Ka / Ra V the armature voltage commands, (4.14).

The model's base body (the thesis robot's stance foot, Pinocchio's universe
inertia) becomes the MuJoCo tree's root, either free (``mode="3d"``) or held in
the sagittal plane by a slide along x, a slide along z and a hinge about y
(``mode="planar"``). The soles are boxes of the support polygon's extent whose
bottom face is the sole plane, and they touch only the floor.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from biped_pin.errors import InvalidParameter

SOLE_THICKNESS = 0.01  # [m] the contact box under each sole (visual thickness only: its bottom is the sole plane)
CONTACT_SOLREF = (0.004, 1.0)  # MuJoCo contact time constant [s] and damping ratio: a stiff, critically damped floor
CONTACT_SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)
"""MuJoCo's contact impedance (d0, d_width, width [m], midpoint, power), set on purpose
(docs/contact.md, the convergence study): 0.9 at touch rising to 0.95 at 1 mm."""

_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


def _v(x: ArrayLike) -> str:
    return " ".join(f"{float(c):.17g}" for c in np.ravel(x))


def _quat(R: np.ndarray) -> str:
    q = pin.Quaternion(R)  # x, y, z, w
    return _v([q.w, q.x, q.y, q.z])


POINT_MASS_INERTIA = 1e-9  # [kg m^2] added to a point mass (the thesis's torso): MuJoCo needs a positive inertia


def _inertial(I: pin.Inertia) -> str:
    J = I.inertia
    if np.linalg.eigvalsh(J).min() < POINT_MASS_INERTIA:
        J = J + POINT_MASS_INERTIA * np.eye(3)
    return (f'<inertial pos="{_v(I.lever)}" mass="{I.mass:.17g}" '
            f'fullinertia="{_v([J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]])}"/>')


def mjcf(model: pin.Model, soles: Sequence[tuple[str, str, float, float]], mode: str, friction: float,
         timestep: float, armature: ArrayLike, damping: ArrayLike,
         spheres: Sequence[tuple[str, str, ArrayLike, float]] = (),
         solref: Sequence[float] = CONTACT_SOLREF, solimp: Sequence[float] = CONTACT_SOLIMP) -> str:
    """The MJCF text of a Pinocchio model of revolute joints, floating.

    Args:
        model: The Pinocchio model: fixed-base (its universe inertia is the base
            body, the root joints are added) or with a free flyer as its first
            joint (that joint's body is the free root; ``mode`` must be ``"3d"``).
        soles: (name, frame, length, width) of each box sole [m]: a contact box whose
            bottom face is the frame's x-y plane.
        spheres: (name, frame, centres (K, 3) in the frame [m], radius [m]) of each
            sole made of contact spheres (geoms ``name_0`` ... ``name_K-1``); the
            site ``name`` is at the frame.
        mode: ``"planar"`` or ``"3d"``.
        friction: The floor's (sliding) friction coefficient.
        timestep: MuJoCo's integration step [s].
        armature: Reflected rotor inertia per joint [kg m^2] (nv values).
        damping: Viscous damping per joint [N m s/rad] (nv values).
        solref: MuJoCo's contact reference (time constant [s], damping ratio) of the
            soles and the floor.
        solimp: Their contact impedance (d0, d_width, width [m], midpoint, power).
    """
    if mode not in ("planar", "3d"):
        raise InvalidParameter(f"mode = {mode!r}, expected 'planar' or '3d'")
    arm, damp = np.broadcast_to(armature, (model.nv,)), np.broadcast_to(damping, (model.nv,))
    free = model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"
    if free and mode != "3d":
        raise InvalidParameter(f"mode = {mode!r}: a free-flyer model floats in 3d, expected '3d'")
    root = 1 if free else 0
    children: dict[int, list[int]] = {}
    for j in range(root + 1, model.njoints):
        if model.joints[j].shortname() not in _AXES:
            raise InvalidParameter(f"joint {model.names[j]!r} is a {model.joints[j].shortname()}; the MuJoCo plant "
                                   "takes revolute joints about x, y or z")
        children.setdefault(model.parents[j], []).append(j)
    geoms: dict[int, list[str]] = {}
    for name, frame, length, width in soles:
        f = model.frames[model.getFrameId(frame)]
        centre = f.placement.act(np.array([0.0, 0.0, SOLE_THICKNESS / 2]))
        geoms.setdefault(f.parentJoint, []).append(
            f'<geom name="{name}" type="box" size="{_v([length / 2, width / 2, SOLE_THICKNESS / 2])}" '
            f'pos="{_v(centre)}" quat="{_quat(f.placement.rotation)}" contype="2" conaffinity="1" condim="3" '
            f'friction="{friction:.17g} 0.005 0.0001" solref="{_v(solref)}" solimp="{_v(solimp)}"/>'
            f'<site name="{name}" pos="{_v(f.placement.translation)}" quat="{_quat(f.placement.rotation)}"/>')
    for name, frame, centres, radius in spheres:
        f = model.frames[model.getFrameId(frame)]
        parts = [f'<geom name="{name}_{k}" type="sphere" size="{radius:.17g}" pos="{_v(f.placement.act(c))}" '
                 f'contype="2" conaffinity="1" condim="3" friction="{friction:.17g} 0.005 0.0001" '
                 f'solref="{_v(solref)}" solimp="{_v(solimp)}"/>'
                 for k, c in enumerate(np.asarray(centres, dtype=float))]
        parts.append(f'<site name="{name}" pos="{_v(f.placement.translation)}" quat="{_quat(f.placement.rotation)}"/>')
        geoms.setdefault(f.parentJoint, []).append("".join(parts))

    def body(j: int, indent: str) -> str:
        jm = model.joints[j]
        P = model.jointPlacements[j]
        lines = [f'{indent}<body name="{model.names[j]}" pos="{_v(P.translation)}" quat="{_quat(P.rotation)}">',
                 f"{indent}  {_inertial(model.inertias[j])}",
                 f'{indent}  <joint name="{model.names[j]}" type="hinge" axis="{_v(_AXES[jm.shortname()])}" '
                 f'armature="{arm[jm.idx_v]:.17g}" damping="{damp[jm.idx_v]:.17g}" limited="false"/>']
        lines += [f"{indent}  {g}" for g in geoms.get(j, [])]
        for c in children.get(j, []):
            lines.append(body(c, indent + "  "))
        lines.append(f"{indent}</body>")
        return "\n".join(lines)

    if mode == "3d":
        root_joints = '<freejoint name="root"/>'
    else:
        root_joints = ('<joint name="root_x" type="slide" axis="1 0 0" limited="false"/>'
                       '<joint name="root_z" type="slide" axis="0 0 1" limited="false"/>'
                       '<joint name="root_pitch" type="hinge" axis="0 1 0" limited="false"/>')
    inner = "\n".join(body(c, "      ") for c in children.get(root, []))
    actuators = "\n".join(f'    <motor name="{model.names[j]}" joint="{model.names[j]}" gear="1" ctrllimited="false"/>'
                          for j in range(root + 1, model.njoints))
    g = model.gravity.linear
    return f"""<mujoco model="biped-pin">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep:.17g}" gravity="{_v(g)}" integrator="implicitfast" cone="elliptic">
    <flag autoreset="disable"/>
  </option>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1" contype="1" conaffinity="1" condim="3"
          friction="{friction:.17g} 0.005 0.0001" solref="{_v(solref)}" solimp="{_v(solimp)}"/>
    <body name="base">
      {root_joints}
      {_inertial(model.inertias[root])}
      {"".join(geoms.get(root, []))}
{inner}
    </body>
  </worldbody>
  <actuator>
{actuators}
  </actuator>
</mujoco>
"""


__all__ = ["CONTACT_SOLIMP", "CONTACT_SOLREF", "POINT_MASS_INERTIA", "SOLE_THICKNESS", "mjcf"]
