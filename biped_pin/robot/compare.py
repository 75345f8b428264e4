"""The registry's bipeds beside the thesis robot: leg length, kinematic stride
limit and the comparison table (docs/robots.md); the CoM height and the derived
pendulum are :mod:`biped_pin.robot.pendulum`'s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from biped_pin.errors import UnreachableTarget
from biped_pin.kinematics.numeric import solve_numeric_ik
from biped_pin.kinematics.tasks import single_support_tasks
from biped_pin.robot.interface import Biped
from biped_pin.robot.pendulum import com_height, derived_pendulum
from biped_pin.robot.registry import load_robot


def leg_length(b: Biped) -> float:
    """Hip joint to sole distance with the leg straight (the neutral posture) [m]."""
    m = b.robot.model
    d = m.createData()
    q = pin.neutral(m)
    pin.framesForwardKinematics(m, d, q)
    hip = d.oMi[m.getJointId(b.spec.right_hip)].translation
    sole = d.oMf[m.getFrameId(b.spec.right_sole)].translation
    return float(np.linalg.norm(hip - sole))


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
        from biped_pin.kinematics.closed_form import solve_ik, task_position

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
    from biped_pin.planners import THESIS_POLES, observer_gains, plan_cog_x, state_feedback_gains

    rows = []
    for name in names:
        b = load_robot(name)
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


__all__ = ["WALKING_DROP", "achievable_stride", "compare", "comparison_markdown", "leg_length"]
