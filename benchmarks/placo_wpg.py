"""PlaCo's WalkPatternGenerator beside our ZMP-constrained LIPM QP, on the same footsteps.

    python benchmarks/placo_wpg.py [--case FILE] [--repeat N]

PlaCo's walk pattern generator (``placo.WalkPatternGenerator.plan``: its LIPM problem over
the whole walk, then its swing feet) is run in PlaCo's own environment (``.venv-placo``,
see benchmarks/placo_compare.py) on the footsteps of the case, with its own parameters
where the case sets none: single supports of ``ss`` s cut into ``ss / dt`` steps, double
supports of ``ds`` s, the first and the last of ``first_ds`` s (PlaCo has one duration for
both), its rectangle feet of the sole's length and width, its ZMP margin set to ours.
``plan`` needs a ``HumanoidRobot`` only to exist: a URDF of three links named as PlaCo
expects (``trunk``, ``left_foot``, ``right_foot``). Ours plans the same supports (the last
double support as long as the first) with :func:`biped_pin.planners.lipm_mpc.plan_lipm`.

Printed per QP step: each one's time to its plan (medians of ``repeat``; PlaCo on its own
clock from its footsteps, ``make_supports`` included; ours from the supports), the ratio,
the CoM and ZMP differences, and each plan's smallest ZMP margin in our support polygons,
sampled every 10 ms halfway between the supports' boundaries. PlaCo's ZMP reference in a double
support is the middle of the feet, ours moves from one foot to the other, so the plans are
not the same problem: the differences say by how much they disagree, not which is right.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import time

import numpy as np
from placo_compare import margins, placo_python, read_case

WPG_SCRIPT = r"""
import json, sys, time
import numpy as np
import placo

spec = json.load(sys.stdin)
urdf = ('<robot name="feet"><link name="trunk"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" '
        'ixz="0" iyz="0"/></inertial></link><link name="left_foot"/><link name="right_foot"/>'
        '<joint name="l" type="fixed"><parent link="trunk"/><child link="left_foot"/></joint>'
        '<joint name="r" type="fixed"><parent link="trunk"/><child link="right_foot"/></joint></robot>')
robot = placo.HumanoidRobot("", 0, urdf)
p = placo.HumanoidParameters()
p.single_support_duration = spec["ss"]
p.single_support_timesteps = spec["ss_steps"]
p.double_support_ratio = spec["ds"] / spec["ss"]
p.startend_double_support_ratio = spec["first_ds"] / spec["ss"]
p.walk_com_height = spec["height"]
p.zmp_margin = spec["margin"]
p.foot_length, p.foot_width = spec["foot"]
p.foot_zmp_target_x = p.foot_zmp_target_y = 0.0
wpg = placo.WalkPatternGenerator(robot, p)
side = {"left": placo.HumanoidRobot_Side.left, "right": placo.HumanoidRobot_Side.right}
out = {"seconds": []}
for _ in range(spec["repeat"]):
    t0 = time.perf_counter()
    footsteps = []
    for f in spec["footsteps"]:
        fs = placo.Footstep(p.foot_width, p.foot_length)
        fs.side = side[f["side"]]
        T = np.eye(4)
        c, s = np.cos(f["yaw"]), np.sin(f["yaw"])
        T[:2, :2] = [[c, -s], [s, c]]
        T[0, 3], T[1, 3] = f["x"], f["y"]
        fs.frame = T
        footsteps.append(fs)
    supports = placo.FootstepsPlanner.make_supports(footsteps, 0.0, True, True, True)
    traj = wpg.plan(supports, np.array(spec["com"]), 0.0)
    out["seconds"].append(time.perf_counter() - t0)
omega = np.sqrt(9.81 / spec["height"])
out["com"] = [list(traj.get_p_world_CoM(t)[:2]) for t in spec["samples"]]
out["zmp"] = [list(traj.get_p_world_ZMP(t, omega)) for t in spec["samples"]]
out["end"] = traj.t_end
json.dump(out, sys.stdout)
"""


def case_supports(robot: str = "talos_legs", n_steps: int = 4, length: float = 0.2, ss: float = 1.0, ds: float = 0.4,
                  first_ds: float = 2.0):
    """The case's robot, its footsteps (PlaCo's order), our supports with the
    last double support as long as the first, and the LIPM height [m]."""
    import pinocchio as pin

    from biped_pin import load_robot
    from biped_pin.planners.footsteps import Footstep, straight, timeline
    from biped_pin.robot.pendulum import com_height

    b = load_robot(robot)
    d = b.model.createData()
    pin.framesForwardKinematics(b.model, d, b.q0)
    feet = {leg: d.oMf[b.model.getFrameId(b.sole_frame(leg))].translation for leg in ("right", "left")}
    right, left = Footstep("right", *feet["right"][:2]), Footstep("left", *feet["left"][:2])
    steps = straight(right, left, n_steps, length)
    sup = timeline(right, left, steps, ss, ds, b.support_polygon("right"), b.support_polygon("left"),
                   first_ds=first_ds, last_ds=first_ds)
    # PlaCo's order: the standing foot that swings first, then the first stance foot, then the steps
    first = (left, right) if steps[0].side == "left" else (right, left)
    return b, [*first, *steps], sup, com_height(b) - 0.05


def main(argv=None) -> int:
    from biped_pin.planners.lipm_mpc import ZMP_MARGIN, plan_lipm, resample

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", help="a JSON file of case_supports' arguments (robot, n_steps, length, ss, ds, first_ds)")
    ap.add_argument("--repeat", type=int, default=3, help="timing repetitions (medians)")
    args = ap.parse_args(argv)
    case = read_case(args.case, case_supports, ap)
    b, footsteps, sup, h = case_supports(**case)
    P = b.support_polygon("right")
    foot = (float(np.ptp(P[:, 0])), float(np.min(np.abs(P[:, 1])) * 2))  # PlaCo's rectangle: inscribed [m]
    ss, ds, first = case.get("ss", 1.0), case.get("ds", 0.4), case.get("first_ds", 2.0)
    T = sup[-1].end
    t = np.arange(0.005, T, 0.01)  # between the supports' boundaries (whole 10 ms), never on one
    print(f"machine: {platform.machine()}, {platform.processor() or platform.platform()}")
    print(f"case: {b.name}, {case.get('n_steps', 4)} steps of {case.get('length', 0.2)} m, {ss} s single and {ds} s double "
          f"supports, {first} s first and last; CoM at {h:.3f} m; PlaCo's feet {foot[0]:.3f} x {foot[1]:.3f} m\n")
    print("| QP step [ms] | ours [s] | PlaCo WPG [s] | ours / PlaCo | max CoM difference [mm] | max ZMP difference [mm] "
          "| min ZMP margin, ours [mm] | min ZMP margin, PlaCo [mm] |")
    print("|---|---|---|---|---|---|---|---|")
    plan_lipm(sup, h, dt=0.05)  # the solver's first call imports and sets up what later ones reuse
    for dt in (0.05, 0.02, 0.01, 0.005):
        spec = {"ss": ss, "ss_steps": int(round(ss / dt)), "ds": ds, "first_ds": first, "height": h,
                "margin": ZMP_MARGIN, "foot": foot, "repeat": max(1, args.repeat), "samples": t.tolist(),
                "com": [*map(float, sup[0].zmp_from), h],
                "footsteps": [{"side": f.side, "x": f.x, "y": f.y, "yaw": f.yaw} for f in footsteps]}
        r = subprocess.run([str(placo_python()), "-c", WPG_SCRIPT], input=json.dumps(spec), capture_output=True,
                           text=True, check=True)
        pc = json.loads(r.stdout)
        ours = []
        for _ in range(max(1, args.repeat)):
            t0 = time.perf_counter()
            plan = plan_lipm(sup, h, dt=dt)
            ours.append(time.perf_counter() - t0)
        mine = resample(plan, t)
        com, zmp = np.array(pc["com"]), np.array(pc["zmp"])
        to, tp = float(np.median(ours)), float(np.median(pc["seconds"]))
        print(f"| {dt * 1e3:g} | {to:.3f} | {tp:.3f} | {to / tp:.2f} | {np.abs(mine.com[:, :2] - com).max() * 1e3:.1f} | "
              f"{np.abs(mine.zmp[:, :2] - zmp).max() * 1e3:.1f} | {margins(mine.zmp, t, sup).min() * 1e3:.1f} | "
              f"{margins(zmp, t, sup).min() * 1e3:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
