"""From a plant's run to the :class:`~biped_pin.gait.log.WalkLog`: world kinematics and support margins.

The same for every plant: the plant says where the base was (and whether the
model is mirrored), this module computes the CoM, the soles, the landmarks, and
the ZMP's margins in the real support polygon (the stance sole's in single
support, the hull of both soles in double support), from the robot interface.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.gait.log import WalkLog
from biped_pin.gait.verdict import Criteria, friction_needed, judge
from biped_pin.kinematics.change_of_base import LANDMARK_NAMES, Stance, landmarks
from biped_pin.kinematics.forward import com_position
from biped_pin.robot.interface import LEGS
from biped_pin.robot.support import convex_hull, directional_margins, place, polygon_margin, to_sole_frame
from biped_pin.sim.plant import PlannedPhase, PlantRun, world_points

Array = NDArray[np.float64]


def _welded_kinematics(robot, run: PlantRun) -> tuple[Array, Array, Array, list[str]]:
    """CoM (N, 3), soles (N, 2, 4, 4), landmarks (N, L, 3) of the thesis robot, world frame."""
    n = run.time.size
    names = list(LANDMARK_NAMES)
    com, soles, lms = np.empty((n, 3)), np.empty((n, 2, 4, 4)), np.empty((n, len(names), 3))
    m, d = robot.model, robot.data
    swing_id = m.getFrameId("swing_sole")
    for k in range(n):
        if not np.all(np.isfinite(run.q[k])):
            com[k], soles[k], lms[k] = np.nan, np.nan, np.nan  # a diverged state has no pose
            continue
        stance = Stance(pin.SE3(run.base_placement[k]), "left" if run.mirrored[k] else "right")
        lm = landmarks(robot, run.q[k], stance)  # runs the forward kinematics
        lms[k] = [lm[name] for name in names]
        sw = d.oMf[swing_id]
        swing = np.eye(4)
        swing[:3, :3] = stance.rotation_to_world(sw.rotation)
        swing[:3, 3] = stance.to_world(sw.translation)
        near, far = (0, 1) if stance.leg == "right" else (1, 0)
        soles[k, near], soles[k, far] = run.base_placement[k], swing
        com[k] = stance.to_world(com_position(robot, run.q[k]))
    return com, soles, lms, names


def _floating_kinematics(biped, run: PlantRun) -> tuple[Array, Array, Array, list[str]]:
    """CoM, soles and landmarks (soles and base) of a floating-base robot, world frame."""
    n = run.time.size
    names = ["right_sole", "left_sole", "base"]
    m = biped.robot.model
    d = m.createData()
    ids = [m.getFrameId(biped.sole_frame(leg)) for leg in LEGS]
    com, soles, lms = np.empty((n, 3)), np.empty((n, 2, 4, 4)), np.empty((n, 3, 3))
    for k in range(n):
        if not np.all(np.isfinite(run.q[k])):
            com[k], soles[k], lms[k] = np.nan, np.nan, np.nan  # a diverged state has no pose
            continue
        com[k] = pin.centerOfMass(m, d, run.q[k])  # runs the forward kinematics
        for j, fid in enumerate(ids):
            soles[k, j] = pin.updateFramePlacement(m, d, fid).homogeneous
        lms[k] = [soles[k, 0, :3, 3], soles[k, 1, :3, 3], run.q[k, :3]]
    return com, soles, lms, names


def support_margins(biped, phase: NDArray[np.str_], zmp: Array, soles: Array, lifted: NDArray[np.bool_],
                    sole_force: Array | None = None) -> tuple[Array, Array, Array]:
    """(polygon, sagittal, lateral) margins of the ZMP [m] per sample; -inf where lifted.

    The support polygon is that of the soles in contact: those whose normal force
    the plant reports positive (``sole_force``), else the phase's (the stance sole
    in single support, both in double support). One sole: in its own frame against
    its polygon. Two: on the floor against the hull of both.
    """
    n = zmp.shape[0]
    out = np.full((3, n), -np.inf)
    polys = {leg: biped.support_polygon(leg) for leg in LEGS}
    for k in range(n):
        ph = str(phase[k])
        legs = list(LEGS) if ph == "ds" else [ph[3:]]
        if sole_force is not None and np.all(np.isfinite(sole_force[k, :, 2])):
            legs = [leg for j, leg in enumerate(LEGS) if sole_force[k, j, 2] > CONTACT_FORCE]
        if not legs or lifted[k] or not np.all(np.isfinite(zmp[k])) or not np.all(np.isfinite(soles[k])):
            continue  # no ZMP exists (or the state diverged): never a good margin
        if len(legs) == 2:
            hull = convex_hull(np.vstack([place(polys[leg], soles[k, j]) for j, leg in enumerate(LEGS)]))
            p = zmp[k, :2]
        else:
            hull = polys[legs[0]]
            p = to_sole_frame(zmp[k], soles[k, LEGS.index(legs[0])])
        out[0, k] = polygon_margin(p, hull)
        out[1, k], out[2, k] = directional_margins(p, hull)
    return out[0], out[1], out[2]


CONTACT_FORCE = 1e-6  # [N] a sole pressing the floor harder than this is in contact


def build_log(biped, phases: Sequence[PlannedPhase], run: PlantRun, controller: str, plant: str,
              transitions: Sequence[tuple[float, int, int]], criteria: Criteria | None = None,
              contact: bool = False) -> WalkLog:
    """The walk's log from the plan and the plant's run, with its verdict."""
    if biped.base == "welded":
        com, soles, lms, names = _welded_kinematics(biped, run)
    else:
        com, soles, lms, names = _floating_kinematics(biped, run)
    idx = run.step_index
    phase = np.array([phases[i].phase for i in idx])
    state = np.array([phases[i].state for i in idx], dtype=np.int64)
    # The planner's point at each sample: interpolated in its phase's own plan times
    # (exact at the plan's samples, which are the welded plant's samples).
    cog_base = np.empty((run.time.size, 3))
    for i, ph in enumerate(phases):
        sel = idx == i
        t = run.time[sel] - ph.start
        cog_base[sel] = np.column_stack([np.interp(t, ph.reference.time, ph.cog_ref[:, j]) for j in range(3)])
    cog_ref = world_points(cog_base, run.base_placement, run.mirrored)
    zm, sm, lm = support_margins(biped, phase, run.zmp, soles, run.lifted, run.sole_force)
    provisional = WalkLog(
        robot=biped.name, controller=controller, plant=plant, time=run.time, q=run.q, qd=run.qd, q_ref=run.q_ref,
        tau=run.tau, voltage=run.voltage, current=run.current, phase=phase, state=state,
        step_index=idx.astype(np.int64), base_placement=run.base_placement, mirrored=run.mirrored,
        sole_placement=soles, ground_force=run.ground_force, sole_force=run.sole_force, zmp=run.zmp,
        zmp_margin=zm, sagittal_margin=sm,
        lateral_margin=lm, lifted=run.lifted, com=com, cog_ref=cog_ref, landmark_names=np.array(names),
        landmarks=lms, transitions=np.array(transitions, dtype=float).reshape(-1, 3),
        friction_needed=friction_needed(phase, run.sole_force, run.ground_force),
        verdict="", verdict_time=float("nan"), verdict_detail="",
    )
    v = judge(provisional, Criteria() if criteria is None else criteria, contact)
    return replace(provisional, verdict=v.kind, verdict_time=v.time, verdict_detail=v.detail)


__all__ = ["CONTACT_FORCE", "build_log", "support_margins"]
