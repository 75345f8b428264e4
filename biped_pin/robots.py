"""Beyond the thesis robot: bipeds from example-robot-data or any URDF.

A :class:`BipedSpec` describes what the gait study needs of a robot: its sole
frames, the sole's size (for the ZMP limits), its hip joints and its nominal
standing posture. :func:`load_biped` loads one from the registry; the thesis
robot is an entry like the others.

The single-support model of a floating-base robot is its floating-base model
with the stance sole held fixed, the thesis's own assumption (section 2.1: the
stance foot neither rotates nor slides). The references are solved by
:func:`solve_numeric_ik`, damped least squares on frame and centre-of-mass
tasks with the joint limits, where no closed form exists.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import InvalidInput, ModelLoadError, UnreachableTarget

Array = NDArray[np.float64]
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class BipedSpec:
    """What the gait study needs to know of a biped.

    Attributes:
        name: Registry name (``"talos_legs"``).
        source: Where the model comes from.
        right_sole: Frame of the right sole (its origin on the sole plane).
        left_sole: Frame of the left sole.
        foot_length: Sole length along x, about the sole frame [m].
        foot_width: Sole width along y [m].
        right_hip: The first joint of the right leg (for the leg length).
        floating: True for a floating-base model (the stance sole is then held by the IK).
        walkable: Whether biped-pin's single-support walk applies; if not, ``why``.
        why: The reason when ``walkable`` is False.
        foot_note: Where the sole size comes from.
    """

    name: str
    source: str
    right_sole: str
    left_sole: str
    foot_length: float
    foot_width: float
    right_hip: str
    floating: bool = True
    walkable: bool = True
    why: str = ""
    foot_note: str = ""


def _erd(name: str) -> Callable[[], pin.RobotWrapper]:
    def load() -> pin.RobotWrapper:
        try:
            import example_robot_data
        except ImportError as exc:
            raise ModelLoadError("example-robot-data-loaders is not installed (pip install 'biped-pin[robots]')") from exc
        import contextlib
        import io

        with contextlib.redirect_stdout(io.StringIO()):
            return example_robot_data.load(name)

    return load


def _thesis() -> pin.RobotWrapper:
    from biped_pin.model import load_robot

    return load_robot()


def _foot_spheres(robot: pin.RobotWrapper, parent_frame: int) -> tuple[Array, float]:
    """Centres (K, 3) in the parent frame and the largest radius [m] of the collision
    spheres attached to a foot frame.
    """
    spheres = [o for o in robot.collision_model.geometryObjects
               if o.parentFrame == parent_frame and type(o.geometry).__name__ == "Sphere"]
    if not spheres:
        raise ModelLoadError(f"no contact spheres under frame {robot.model.frames[parent_frame].name!r} to place a sole")
    return np.array([o.placement.translation for o in spheres]), max(float(o.geometry.radius) for o in spheres)


def _g1_with_soles() -> pin.RobotWrapper:
    """G1 with sole frames added under its ankle-roll links, at the plane of the
    lowest of the four contact spheres its collision model puts there.
    """
    robot = _erd("g1")()
    m = robot.model
    for side in ("left", "right"):
        parent = m.getFrameId(f"{side}_ankle_roll_link")
        pts, radius = _foot_spheres(robot, parent)
        centre = np.array([pts[:, 0].mean(), pts[:, 1].mean(), pts[:, 2].min() - radius])
        f = m.frames[parent]
        placement = f.placement * pin.SE3(np.eye(3), centre)
        m.addFrame(pin.Frame(f"{side}_sole", f.parentJoint, parent, placement, pin.FrameType.OP_FRAME))
    robot.data = m.createData()
    robot.visual_data = pin.GeometryData(robot.visual_model)
    robot.collision_data = pin.GeometryData(robot.collision_model)
    return robot


REGISTRY: dict[str, tuple[BipedSpec, Callable[[], pin.RobotWrapper]]] = {
    "thesis": (BipedSpec("thesis", "this package, Table 2.1", "stance_sole", "swing_sole", 0.34, 0.10,
                         "stance_hip", floating=False,
                         foot_note="chosen in planners.gait.FOOT_LENGTH (the thesis gives none)"), _thesis),
    "talos_legs": (BipedSpec("talos_legs", "example-robot-data", "right_sole_link", "left_sole_link", 0.20, 0.13,
                             "leg_right_1_joint",
                             foot_note="the contact rectangle of TSID's Talos examples (0.1 m ahead and behind "
                                       "the sole frame, 0.065 m to each side)"), _erd("talos_legs")),
    "g1": (BipedSpec("g1", "example-robot-data", "right_sole", "left_sole", 0.0, 0.0, "right_hip_pitch_joint",
                     foot_note="from the four contact spheres of each foot's collision model"), _g1_with_soles),
    "bolt": (BipedSpec("bolt", "example-robot-data", "FR_FOOT", "FL_FOOT", 0.0, 0.0, "FR_HAA", walkable=False,
                       why="point feet without ankle joints: it cannot hold a ZMP in single support (the thesis's "
                           "stance foot neither rotates nor slides), so the walk does not apply"), _erd("bolt")),
}


@dataclass
class Biped:
    """A loaded biped: the Pinocchio robot, its spec, and its standing posture ``q0``."""

    robot: pin.RobotWrapper
    spec: BipedSpec
    q0: Array = field(default_factory=lambda: np.zeros(0))

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(i.mass for i in self.robot.model.inertias))


def _sole_size_from_spheres(robot: pin.RobotWrapper, frame: str) -> tuple[float, float]:
    m = robot.model
    fid = m.getFrameId(frame)
    pts, r = _foot_spheres(robot, m.frames[fid].parentFrame)
    return float(np.ptp(pts[:, 0]) + 2 * r), float(np.ptp(pts[:, 1]) + 2 * r)


def list_robots() -> list[BipedSpec]:
    """The registry's entries."""
    return [spec for spec, _ in REGISTRY.values()]


def load_biped(name: str) -> Biped:
    """Load a registered biped.

    Raises:
        ModelLoadError: An unknown name, or a model that does not load.
    """
    if name not in REGISTRY:
        raise ModelLoadError(f"unknown robot {name!r}; expected one of {sorted(REGISTRY)}")
    spec, loader = REGISTRY[name]
    robot = loader()
    m = robot.model
    for frame in (spec.right_sole, spec.left_sole):
        if not m.existFrame(frame):
            raise ModelLoadError(f"{name}: no frame {frame!r}")
    if name == "g1":
        length, width = _sole_size_from_spheres(robot, spec.right_sole)
        from dataclasses import replace

        spec = replace(spec, foot_length=length, foot_width=width)
    q0 = np.array(robot.q0, dtype=float) if getattr(robot, "q0", None) is not None else pin.neutral(m)
    q0 = _apply_standing(robot, name, q0)
    if spec.floating:
        q0 = _stand(robot, spec, q0)
    return Biped(robot, spec, q0)


def _stand(robot: pin.RobotWrapper, spec: BipedSpec, q: Array) -> Array:
    """The posture q with its base moved so that the right sole lies on the floor at
    the origin, flat (z = 0, no roll or pitch).
    """
    m, d = robot.model, robot.data
    pin.framesForwardKinematics(m, d, q)
    sole = d.oMf[m.getFrameId(spec.right_sole)]
    # Base placement that puts the sole at the origin with the sole's yaw kept.
    yaw = math.atan2(sole.rotation[1, 0], sole.rotation[0, 0])
    target = pin.SE3(pin.utils.rotate("z", yaw), np.zeros(3))
    base = pin.XYZQUATToSE3(q[:7])
    new_base = target * sole.inverse() * base
    out = q.copy()
    out[:7] = pin.SE3ToXYZQUAT(new_base)
    return out


@dataclass(frozen=True)
class Task:
    """One IK task: a frame's placement components, or the centre of mass.

    Attributes:
        kind: ``"frame"`` or ``"com"``.
        target: The goal: an SE3 for a frame, a 3-vector [m] for the CoM.
        frame: The frame's name (frame tasks).
        mask: Which of (x, y, z, rx, ry, rz) count (frame) or (x, y, z) (CoM).
        name: Shown in errors.
        weight: Row weight in the least squares; a large one makes a task all
            but a constraint (the stance sole).
    """

    kind: str
    target: object
    frame: str = ""
    mask: tuple[bool, ...] = (True,) * 6
    name: str = ""
    weight: float = 1.0


def _task_error_and_jacobian(robot: pin.RobotWrapper, q: Array, task: Task) -> tuple[Array, Array]:
    m, d = robot.model, robot.data
    if task.kind == "com":
        c = pin.centerOfMass(m, d, q)
        J = pin.jacobianCenterOfMass(m, d, q)
        err = np.asarray(task.target, dtype=float) - c
        sel = np.array(task.mask[:3], dtype=bool)
        return err[sel], J[sel]
    fid = m.getFrameId(task.frame)
    M = d.oMf[fid]
    T = task.target
    assert isinstance(T, pin.SE3)
    err = np.concatenate([T.translation - M.translation, pin.log3(T.rotation @ M.rotation.T)])
    J = pin.getFrameJacobian(m, d, fid, _LWA)
    sel = np.array(task.mask, dtype=bool)
    return err[sel], J[sel]


def solve_numeric_ik(robot: pin.RobotWrapper, tasks: Sequence[Task], q_init: Array, tol: float = 1e-9,
                     max_iter: int = 200, damping: float = 1e-10) -> tuple[Array, int]:
    """Damped least squares on stacked tasks, the joint limits enforced by projection.

    Each iteration solves dq = J^T (J J^T + damping I)^-1 e over all tasks
    together, integrates q on the model's configuration space, and clips the
    joints to their limits. Stops when every task error is below ``tol``.

    Returns:
        (q, iterations).

    Raises:
        UnreachableTarget: Not converged in ``max_iter`` iterations: names the task
            with the largest remaining error and its size.
    """
    m, d = robot.model, robot.data
    q = np.array(q_init, dtype=float)
    lo, hi = m.lowerPositionLimit, m.upperPositionLimit
    finite = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    if robot.model.nq > robot.model.nv:
        finite[:7] = False  # the free flyer's position and quaternion are not limited
    worst: tuple[float, str] = (math.inf, "")
    for it in range(max_iter):
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        errs, jacs, sizes = [], [], []
        for t in tasks:
            e, J = _task_error_and_jacobian(robot, q, t)
            errs.append(t.weight * e)
            jacs.append(t.weight * J)
            sizes.append((float(np.abs(e).max()) if e.size else 0.0, t.name or t.frame or t.kind))
        worst = max(sizes)
        if worst[0] < tol:
            return q, it
        E, J = np.concatenate(errs), np.vstack(jacs)
        dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(J.shape[0]), E)
        q = pin.integrate(m, q, dq)
        q[finite] = np.clip(q[finite], lo[finite], hi[finite])
    raise UnreachableTarget(
        f"numerical IK did not reach its targets in {max_iter} iterations: task {worst[1]!r} still misses by "
        f"{worst[0]:.3g} (m or rad), expected < {tol:g}; the target is out of reach or against a joint limit"
    )


def single_support_tasks(b: Biped, com: Array, swing_sole: pin.SE3, stance: str = "right",
                         base_rotation: Array | None = None) -> list[Task]:
    """The tasks of single support: stance sole fixed where it is in ``b.q0``
    (flat, at the origin for the right foot), CoM and swing sole on their
    targets, the base upright (floating-base robots).
    """
    if not b.spec.floating:
        raise InvalidInput("the thesis robot has its own tasks (biped_pin.ik); use thesis_tasks")
    m, d = b.robot.model, b.robot.data
    pin.framesForwardKinematics(m, d, b.q0)
    st = b.spec.right_sole if stance == "right" else b.spec.left_sole
    sw = b.spec.left_sole if stance == "right" else b.spec.right_sole
    base_frame = m.frames[2].name if m.frames[1].name == "root_joint" else m.frames[1].name
    R = np.eye(3) if base_rotation is None else base_rotation
    return [
        Task("frame", d.oMf[m.getFrameId(st)].copy(), st, name=f"stance sole {st}", weight=1e3),
        Task("frame", swing_sole, sw, name=f"swing sole {sw}"),
        Task("com", np.asarray(com, dtype=float), name="centre of mass"),
        Task("frame", pin.SE3(R, np.zeros(3)), base_frame, mask=(False, False, False, True, True, True),
             name="base orientation", weight=10.0),
    ]


def thesis_tasks(cog: Array, torso_pitch: float, foot_xz: Array, foot_pitch: float) -> list[Task]:
    """The thesis robot's 7 task coordinates as generic tasks: torso point (x, y, z),
    torso pitch (the pelvis frame's), swing sole (x, z) and its pitch.
    """
    return [
        Task("frame", pin.SE3(np.eye(3), np.asarray(cog, dtype=float)), "torso_cog",
             mask=(True, True, True, False, False, False), name="torso point"),
        Task("frame", pin.SE3(pin.utils.rotate("y", torso_pitch), np.zeros(3)), "pelvis",
             mask=(False, False, False, False, True, False), name="torso pitch"),
        Task("frame", pin.SE3(pin.utils.rotate("y", foot_pitch), np.array([foot_xz[0], 0.0, foot_xz[1]])),
             "swing_sole", mask=(True, False, True, False, True, False), name="swing sole"),
    ]


STANDING = {
    # Unitree's nominal standing angles for the G1 legs (knees bent; the neutral
    # posture has them straight, a singular start for the IK) [rad].
    "g1": {"left_hip_pitch_joint": -0.1, "left_knee_joint": 0.3, "left_ankle_pitch_joint": -0.2,
           "right_hip_pitch_joint": -0.1, "right_knee_joint": 0.3, "right_ankle_pitch_joint": -0.2},
}


def _apply_standing(robot: pin.RobotWrapper, name: str, q: Array) -> Array:
    q = q.copy()
    for joint, value in STANDING.get(name, {}).items():
        jid = robot.model.getJointId(joint)
        q[robot.model.joints[jid].idx_q] = value
    return q


def com_height(b: Biped) -> float:
    """Height of the whole-body centre of mass above the right sole at ``q0`` [m]."""
    m, d = b.robot.model, b.robot.data
    pin.framesForwardKinematics(m, d, b.q0)
    c = pin.centerOfMass(m, d, b.q0)
    if not b.spec.floating:  # the fixed stance foot is left out by Pinocchio; add it
        from biped_pin.kinematics import com_position

        c = com_position(b.robot, b.q0)
    return float(c[2] - d.oMf[m.getFrameId(b.spec.right_sole)].translation[2])


def leg_length(b: Biped) -> float:
    """Hip joint to sole distance with the leg straight (the neutral posture) [m]."""
    m = b.robot.model
    d = m.createData()
    q = pin.neutral(m)
    pin.framesForwardKinematics(m, d, q)
    hip = d.oMi[m.getJointId(b.spec.right_hip)].translation
    sole = d.oMf[m.getFrameId(b.spec.right_sole)].translation
    return float(np.linalg.norm(hip - sole))


THESIS_STIFFNESS_RATIO = 1500.0 / (16.5 * 9.8 * 0.75)
"""Kr / (M g l) of Table 3.1 (12.4): the foot spring relative to the pendulum's
toppling stiffness. :func:`derived_pendulum` keeps it unless told otherwise."""


def derived_pendulum(b: Biped, stiffness_ratio: float = THESIS_STIFFNESS_RATIO, gravity: float = 9.8):
    """The spring-foot pendulum of section 3.3 for this robot: M its total mass,
    l its CoM height, J2 its foot link's pitch inertia, Kr = ratio M g l.
    """
    from planners import SpringFootPendulum

    m = b.robot.model
    fid = m.getFrameId(b.spec.right_sole)
    foot = m.inertias[m.frames[fid].parentJoint]
    J2 = max(float(foot.inertia[1, 1]), 1e-6)
    l = com_height(b)
    M = b.mass
    return SpringFootPendulum(mass=M, length=l, foot_inertia=J2, spring_stiffness=stiffness_ratio * M * gravity * l,
                              gravity=gravity)


def _reachable(b: Biped, stride: float, height: float) -> bool:
    m, d = b.robot.model, b.robot.data
    pin.framesForwardKinematics(m, d, b.q0)
    s, a = stride / 2, stride / 4
    st = d.oMf[m.getFrameId(b.spec.right_sole)]
    sw0 = d.oMf[m.getFrameId(b.spec.left_sole)]
    q = b.q0
    for sign in (-1.0, 1.0):  # the start and the end of a middle step
        target = pin.SE3(sw0.rotation, np.array([st.translation[0] + sign * s, sw0.translation[1], sw0.translation[2]]))
        com = np.array([st.translation[0] + sign * a, st.translation[1], height])
        try:
            q, _ = solve_numeric_ik(b.robot, single_support_tasks(b, com, target), q, tol=1e-6, max_iter=100)
        except UnreachableTarget:
            return False
    return True


WALKING_DROP = 0.05  # [m] CoM lowered from standing for walking (knees more bent)


def achievable_stride(b: Biped, tol: float = 2e-3) -> float:
    """The longest stride (swing-foot travel) whose middle step's start and end
    are reachable with the CoM over the stance foot, WALKING_DROP below its
    standing height (the thesis robot: at the height of (4.15), torso point
    over the pelvis centre) [m].
    """
    if not b.spec.floating:
        from biped_pin.errors import BipedError
        from biped_pin.ik import solve_ik, task_position

        z = float(task_position(b.robot.q0)[2])

        def ok(stride: float) -> bool:
            s, a = stride / 2, stride / 4
            try:
                solve_ik(np.array([[-a, 0.0835, z], [a, 0.0835, z]]), np.array([[-s, 0.0], [s, 0.0]]))
            except BipedError:
                return False
            return True
    else:
        h = com_height(b) - WALKING_DROP

        def ok(stride: float) -> bool:
            return _reachable(b, stride, h)

    lo, hi = 0.0, 2.0 * leg_length(b)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def compare(names: Sequence[str] = ("thesis", "talos_legs", "g1")) -> list[dict]:
    """The comparison table of section "Beyond the thesis robot": one row per robot."""
    from planners import THESIS_POLES, observer_gains, plan_cog_x, state_feedback_gains

    rows = []
    for name in names:
        b = load_biped(name)
        pend = derived_pendulum(b)
        k = state_feedback_gains(pend, THESIS_POLES)
        a = 0.3 / 4  # the thesis's stride, Table 4.2
        plan = plan_cog_x(pend, k, observer_gains(pend), x0=pend.equilibrium(-a), xf=[a, 0, 0, 0])
        rows.append({
            "robot": name,
            "mass_kg": b.mass,
            "leg_length_m": leg_length(b),
            "com_height_m": com_height(b),
            "natural_frequency_rad_s": math.sqrt(pend.gravity / pend.length),
            "gains_k": tuple(float(v) for v in k),
            "achievable_stride_m": achievable_stride(b),
            "foot_length_m": b.spec.foot_length,
            "pendulum_zmp_margin_m": b.spec.foot_length / 2 - float(np.abs(plan.zmp).max()),
        })
    return rows


def comparison_markdown(rows: Sequence[dict]) -> str:
    """The comparison as a Markdown table."""
    head = ("| robot | mass [kg] | leg [m] | CoM height [m] | sqrt(g/l) [rad/s] | k of (3.29) | "
            "kinematic stride limit [m] | sole [m] | ZMP margin at the thesis's timing [mm] |")
    lines = [head, "|" + "---|" * 9]
    for r in rows:
        k = ", ".join(f"{v:.1f}" for v in r["gains_k"])
        lines.append(f"| {r['robot']} | {r['mass_kg']:.2f} | {r['leg_length_m']:.3f} | {r['com_height_m']:.3f} | "
                     f"{r['natural_frequency_rad_s']:.2f} | {k} | {r['achievable_stride_m']:.3f} | "
                     f"{r['foot_length_m']:.3f} | {r['pendulum_zmp_margin_m'] * 1e3:.1f} |")
    return "\n".join(lines) + "\n"
