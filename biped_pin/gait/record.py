"""From a plant's run to the :class:`~biped_pin.gait.log.WalkLog`: world kinematics and support margins.

The same for every plant: the plant says where the base was (and whether the
model is mirrored), this module computes the CoM, the soles, the landmarks, and
the ZMP's margins in the real support polygon (the stance sole's in single
support, the hull of both soles in double support), from the robot interface.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import fields, replace

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.gait.log import PER_WALK, WalkLog
from biped_pin.gait.verdict import Criteria, Limits, friction_needed, judge
from biped_pin.kinematics.change_of_base import LANDMARK_NAMES, landmark_layout, model_landmarks, physical_order
from biped_pin.robot.interface import LEGS
from biped_pin.robot.support import directional_margins, hull_margins, polygon_margin
from biped_pin.sim import native
from biped_pin.sim.plant import PlannedPhase, PlantRun, world_points

Array = NDArray[np.float64]


def welded_kinematics(robot, run: PlantRun, compiled: bool | None = None) -> tuple[Array, Array, Array, list[str]]:
    """CoM (N, 3), soles (N, 2, 4, 4), landmarks (N, L, 3) of the thesis robot, world frame:
    the model's points per sample, mapped to the world in one batch (mirrored in left stance).

    ``compiled``: the whole of it in the extension's one pass (True; the same operations in
    the same order), the numpy reference (False), compiled when installed (None).
    """
    if compiled or (compiled is None and native.extension() is not None):
        com, lms, soles = native.welded_kinematics(robot.model, run.q, run.base_placement, run.mirrored,
                                                   landmark_layout(robot))
        return com, soles, lms, list(LANDMARK_NAMES)
    n = run.time.size
    ok = np.isfinite(run.q).all(axis=1)
    pts, rot, com_m = np.full((n, 10, 3), np.nan), np.full((n, 3, 3), np.nan), np.full((n, 3), np.nan)
    fk = native.frame_kinematics if native.extension() is not None else None  # compiled where installed
    pts[ok], rot[ok], com_m[ok] = model_landmarks(robot, run.q[ok], fk)  # a diverged state has no pose
    lms = physical_order(world_points(pts, run.base_placement, run.mirrored), run.mirrored)
    com = world_points(com_m, run.base_placement, run.mirrored)
    flip = np.outer([1.0, -1.0, 1.0], [1.0, -1.0, 1.0])  # M R M with M = diag(1, -1, 1): signs only
    rot_w = np.where(run.mirrored[:, None, None], rot * flip, rot)
    swing = np.repeat(np.eye(4)[None], n, axis=0)
    B = run.base_placement[:, :3, :3]  # B @ rot_w written out: no BLAS, whose kernels round differently by machine
    swing[:, :3, :3] = B[:, :, 0:1] * rot_w[:, 0:1, :] + B[:, :, 1:2] * rot_w[:, 1:2, :] + B[:, :, 2:3] * rot_w[:, 2:3, :]
    swing[:, :3, 3] = world_points(pts[:, 9], run.base_placement, run.mirrored)
    soles = np.empty((n, 2, 4, 4))
    near = np.where(run.mirrored, 1, 0)
    soles[np.arange(n), near] = run.base_placement
    soles[np.arange(n), 1 - near] = swing
    return com, soles, lms, list(LANDMARK_NAMES)


def floating_kinematics(biped, run: PlantRun, compiled: bool | None = None) -> tuple[Array, Array, Array, list[str]]:
    """CoM, soles and landmarks (soles and base) of a floating-base robot, world frame.

    ``compiled``: Pinocchio's calls per sample in the extension's loop (True), in Python
    (False, the reference), or compiled when the extension is installed (None).
    """
    n = run.time.size
    names = ["right_sole", "left_sole", "base"]
    m = biped.robot.model
    ids = [m.getFrameId(biped.sole_frame(leg)) for leg in LEGS]
    if compiled or (compiled is None and native.extension() is not None):  # the same calls, one compiled loop
        com, T = native.frame_kinematics(m, run.q, ids)
        soles = T.reshape(n, 2, 4, 4)
        lms = np.stack([soles[:, 0, :3, 3], soles[:, 1, :3, 3], run.q[:, :3]], axis=1)
        lms[~np.all(np.isfinite(run.q), axis=1)] = np.nan
        return com, soles, lms, names
    d = m.createData()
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
    its polygon (all such samples at once). Two: on the floor against the hull of both.
    """
    n = zmp.shape[0]
    out = np.full((3, n), -np.inf)
    polys = {leg: biped.support_polygon(leg) for leg in LEGS}
    touch = np.zeros((n, 2), dtype=bool)
    touch[:, 0] = (phase == "ds") | (phase == "ss-right")
    touch[:, 1] = (phase == "ds") | (phase == "ss-left")
    if sole_force is not None:
        known = np.isfinite(sole_force[:, :, 2]).all(axis=1)
        touch[known] = sole_force[known, :, 2] > CONTACT_FORCE
    valid = ~np.asarray(lifted, dtype=bool) & np.isfinite(zmp).all(axis=1) & np.isfinite(soles).all(axis=(1, 2, 3))
    for j, leg in enumerate(LEGS):
        sel = valid & touch[:, j] & ~touch[:, 1 - j]
        if sel.any():
            T = soles[sel, j]
            p = np.einsum("ni,nij->nj", zmp[sel] - T[:, :3, 3], T[:, :3, :3])[:, :2]  # in the sole's frame
            out[0, sel] = polygon_margin(p, polys[leg])
            out[1, sel], out[2, sel] = directional_margins(p, polys[leg])
    both = np.flatnonzero(valid & touch.all(axis=1))
    if both.size:  # the hull of both soles, every such sample at once
        corners = np.concatenate([np.einsum("kc,nrc->nkr", polys[leg], soles[both, j, :2, :2]) + soles[both, j, None, :2, 3]
                                  for j, leg in enumerate(LEGS)], axis=1)
        out[0, both], out[1, both], out[2, both] = hull_margins(corners, zmp[both, :2])
    return out[0], out[1], out[2]


CONTACT_FORCE = 1e-6  # [N] a sole pressing the floor harder than this is in contact


def build_log(biped, phases: Sequence[PlannedPhase], run: PlantRun, controller: str, plant: str,
              transitions: Sequence[tuple[float, int, int]], criteria: Criteria | None = None,
              contact: bool = False, limits: Limits | None = None, end_at_verdict: bool = True) -> WalkLog:
    """The walk's log from the plan and the plant's run, with its verdict.

    The log ends at its verdict: a walk that fails keeps its samples up to the
    failing moment and none after it (what a plant simulated past a failure is not
    the walk), so every figure, metric, table and replay read from it reads only
    the walk. ``limits`` are the actuators' (the verdict ``saturates``).
    ``end_at_verdict=False`` keeps every sample: for a record that is not a walk (the
    robot on a stand, :mod:`biped_pin.ident.excitation`), whose verdict is what a floor would say.
    """
    if biped.base == "welded":
        com, soles, lms, names = welded_kinematics(biped, run)
    else:
        com, soles, lms, names = floating_kinematics(biped, run)
    idx = run.step_index
    phase = np.array([ph.phase for ph in phases])[idx]  # each sample's phase, by its phase's index
    state = np.array([ph.state for ph in phases], dtype=np.int64)[idx]
    # The planner's point at each sample: interpolated in its phase's own plan times
    # (exact at the plan's samples, which are the welded plant's samples).
    cog_base = np.empty((run.time.size, 3))
    for i, ph in enumerate(phases):
        sel = idx == i
        t = run.time[sel] - ph.start
        cog_base[sel] = np.column_stack([np.interp(t, ph.reference.time, ph.cog_ref[:, j]) for j in range(3)])
    cog_ref = world_points(cog_base, run.base_placement, run.mirrored)
    zm, sm, lm = support_margins(biped, phase, run.zmp, soles, run.lifted, run.sole_force)
    unknown = np.full((run.time.size, 2, 3), np.nan)  # a plant that does not step within a period
    provisional = WalkLog(
        robot=biped.name, controller=controller, plant=plant, time=run.time, q=run.q, qd=run.qd, qdd=run.qdd,
        q_ref=run.q_ref,
        tau=run.tau, voltage=run.voltage, current=run.current, phase=phase, state=state,
        step_index=idx.astype(np.int64), base_placement=run.base_placement, mirrored=run.mirrored,
        sole_placement=soles, ground_force=run.ground_force, sole_force=run.sole_force, sole_cop=run.sole_cop, zmp=run.zmp,
        period_sole_force=unknown.copy() if run.period_sole_force is None else run.period_sole_force,
        period_sole_cop=unknown.copy() if run.period_sole_cop is None else run.period_sole_cop,
        zmp_margin=zm, sagittal_margin=sm,
        lateral_margin=lm, lifted=run.lifted, com=com, cog_ref=cog_ref, landmark_names=np.array(names),
        landmarks=lms, transitions=np.array(transitions, dtype=float).reshape(-1, 3),
        friction_needed=friction_needed(phase, run.sole_force, run.ground_force),
        verdict="", verdict_time=float("nan"), verdict_detail="",
    )
    weight = biped.mass * float(np.linalg.norm(biped.robot.model.gravity.linear))
    v = judge(provisional, Criteria() if criteria is None else criteria, contact, weight=weight, limits=limits,
              failure=run.failure, soles=(biped.support_polygon("right"), biped.support_polygon("left")))
    log = replace(provisional, verdict=v.kind, verdict_time=v.time, verdict_detail=v.detail)
    return until(log, v.time) if end_at_verdict else log


def until(log: WalkLog, time: float) -> WalkLog:
    """The log's samples up to ``time`` [s] (all of them for NaN), and the transitions before it."""
    if not np.isfinite(time):
        return log
    n = max(int(np.searchsorted(log.time, time, side="right")), 1)
    per_sample = {f.name: getattr(log, f.name)[:n] for f in fields(log) if f.name not in PER_WALK} \
        if n < log.time.size else {}
    return replace(log, **per_sample, transitions=log.transitions[log.transitions[:, 0] <= time])


__all__ = ["CONTACT_FORCE", "build_log", "floating_kinematics", "support_margins", "until", "welded_kinematics"]
