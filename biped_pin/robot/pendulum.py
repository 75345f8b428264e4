"""A robot's spring-foot pendulum (section 3.3), the model its CoG planner walks on:
its CoM height over the stance sole, its mass, its foot's pitch inertia.
"""

from __future__ import annotations

import pinocchio as pin

from biped_pin.robot.interface import Biped


def com_height(b: Biped) -> float:
    """Height of the whole-body centre of mass above the right sole at ``q0`` [m]."""
    m, d = b.robot.model, b.robot.data
    pin.framesForwardKinematics(m, d, b.q0)
    c = pin.centerOfMass(m, d, b.q0)
    if not b.spec.floating:  # the fixed stance foot is left out by Pinocchio; add it
        from biped_pin.kinematics.forward import com_position

        c = com_position(b.robot, b.q0)
    return float(c[2] - d.oMf[m.getFrameId(b.spec.right_sole)].translation[2])


THESIS_STIFFNESS_RATIO = 1500.0 / (16.5 * 9.8 * 0.75)
"""Kr / (M g l) of Table 3.1 (12.4): the foot spring relative to the pendulum's
toppling stiffness. :func:`derived_pendulum` keeps it unless told otherwise."""


def derived_pendulum(b: Biped, stiffness_ratio: float = THESIS_STIFFNESS_RATIO, gravity: float = 9.8):
    """The spring-foot pendulum of section 3.3 for this robot: M its total mass,
    l its CoM height, J2 its foot link's pitch inertia, Kr = ratio M g l.
    """
    from biped_pin.planners import SpringFootPendulum

    m = b.robot.model
    fid = m.getFrameId(b.spec.right_sole)
    foot = m.inertias[m.frames[fid].parentJoint]
    J2 = max(float(foot.inertia[1, 1]), 1e-6)
    l = com_height(b)
    M = b.mass
    return SpringFootPendulum(mass=M, length=l, foot_inertia=J2, spring_stiffness=stiffness_ratio * M * gravity * l,
                              gravity=gravity)


__all__ = ["THESIS_STIFFNESS_RATIO", "com_height", "derived_pendulum"]
