"""The whole-body QP with DCM feedback (controller "wbc") on MuJoCo's floor: docs/control.md's tables.

    python benchmarks/balance.py [--quick]

For Talos's legs and G1, 8 steps at each robot's wbc gait (default_gait(robot, "wbc")):
the walk (its pace, ZMP margin, largest torque and speed against their limits, wall
time) under wbc, under wbc without its balance feedback (k_dcm = 0, unpushed) and, at the
same gait and planner, under computed torque; a lateral
push of 0.1 s mid single support that changes the CoM's velocity by 0.2 m/s, towards
the swing foot's side and towards the stance foot's outside, with k_dcm = 3 and 0; and
(without --quick) the largest such push by bisection to 2 N. Prints Markdown tables and
the machine.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from biped_pin import default_gait, largest_push, load_robot, walk
from biped_pin.control.task_qp import COP_MARGIN

# 0.25 s into a single support [s]: the fourth (left sole) and the third (right sole)
MID_SS = {"talos_legs": {"left": 3.15, "right": 2.35}, "g1": {"left": 2.55, "right": 1.95}}


def pace(log) -> str:
    done, travel, walked = log.covered()
    return f"{done} | {travel:.2f} m in {walked:.2f} s ({travel / walked:.3f} m/s)"


def ds_cop_past_margin(log, b) -> str:
    """Double-support samples where a sole's own CoP (MuJoCo's contact forces) is more than
    1 mm past the QP's margin, and (in brackets) those with that sole carrying more than a
    tenth of the weight: "right + left (loaded)"."""
    ds, counts, loaded = log.phase == "ds", [], 0
    for j, side in enumerate(("right", "left")):
        R, p = log.sole_placement[ds, j, :3, :3], log.sole_placement[ds, j, :3, 3]
        f = np.einsum("nji,nj->ni", R, log.sole_force[ds, j])
        cop = np.einsum("nji,nj->ni", R, log.sole_cop[ds, j] - p)  # NaN where the sole does not press
        P = b.support_polygon(side)
        x0, x1, y0, y1 = P[:, 0].min(), P[:, 0].max(), P[:, 1].min(), P[:, 1].max()
        mx, my = min(COP_MARGIN, (x1 - x0) / 4), min(COP_MARGIN, (y1 - y0) / 4)
        inside = np.minimum.reduce([cop[:, 0] - x0 - mx, x1 - mx - cop[:, 0], cop[:, 1] - y0 - my, y1 - my - cop[:, 1]])
        past = inside < -1e-3
        counts.append(int(past.sum()))
        loaded += int(np.sum(past & (f[:, 2] > 0.1 * b.mass * 9.81)))
    return f"{counts[0]} + {counts[1]} of {int(ds.sum())} ({loaded})"


def ds_rows_missed(log, b) -> str:
    """The QP's sole rows against the floor in double support, as tests/test_balance.py and
    docs/control.md count them: the samples or periods where a sole's tangential force is
    outside the QP's pyramid or its CoP past 0.9 of the QP's margin, "missed / counted",
    instantaneously at 10-30 % of the weight, and over the control period at 10-15 % and at
    15 % or more (empty where the plant keeps no period wrench)."""
    ds, weight = log.phase == "ds", b.mass * 9.81
    out = []
    for F, C, lo, hi in ((log.sole_force, log.sole_cop, 0.1, 0.3), (log.period_sole_force, log.period_sole_cop, 0.1, 0.15),
                         (log.period_sole_force, log.period_sole_cop, 0.15, np.inf)):
        missed = counted = 0
        for j, side in enumerate(("right", "left")):
            R, p = log.sole_placement[ds, j, :3, :3], log.sole_placement[ds, j, :3, 3]
            f = np.einsum("nji,nj->ni", R, F[ds, j])
            on = (f[:, 2] >= lo * weight) & (f[:, 2] < hi * weight)  # False where NaN
            cop = np.einsum("nji,nj->ni", R[on], C[ds, j][on] - p[on])
            f = f[on]
            P = b.support_polygon(side)
            x0, x1, y0, y1 = P[:, 0].min(), P[:, 0].max(), P[:, 1].min(), P[:, 1].max()
            mx, my = min(COP_MARGIN, (x1 - x0) / 4), min(COP_MARGIN, (y1 - y0) / 4)
            bad = (np.maximum(np.abs(f[:, 0]), np.abs(f[:, 1])) > f[:, 2] / np.sqrt(2.0)) \
                | (cop[:, 0] < x0 + 0.9 * mx) | (cop[:, 0] > x1 - 0.9 * mx) \
                | (cop[:, 1] < y0 + 0.9 * my) | (cop[:, 1] > y1 - 0.9 * my)
            missed, counted = missed + int(bad.sum()), counted + int(on.sum())
        out.append(f"{missed} / {counted}" if counted else "")
    return " | ".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="no bisection for the largest push")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {platform.processor() or platform.platform()}, "
          f"Python {platform.python_version()}\n")
    print("| robot | law | verdict | steps | walked | min ZMP margin [mm] | max torque / limit | max speed / limit "
          "| wall [s] | DS CoP past the margin | DS rows missed, 10-30 % | over the period, 10-15 % "
          "| over the period, >= 15 % |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in MID_SS:
        b = load_robot(name)
        g = default_gait(b, "wbc")
        for law, k_dcm in (("wbc", None), ("wbc", 0.0), ("ct", None)):
            t0 = time.perf_counter()
            log = walk(b, 8, g, controller=law, plant="contact-3d", planner="mpc", k_dcm=k_dcm)
            took = time.perf_counter() - t0
            tau = np.max(np.abs(log.tau) / b.model.effortLimit[6:]) if len(log.time) else float("nan")
            speed = np.max(np.abs(log.qd[:, 6:]) / b.model.velocityLimit[6:])
            label = law if k_dcm is None else f"{law}, k_dcm = 0"
            print(f"| {name} | {label} | {log.verdict_line()} | {pace(log)} | {log.zmp_margin.min() * 1e3:.1f} | "
                  f"{tau:.3f} | {speed:.3f} | {took:.1f} | {ds_cop_past_margin(log, b)} | {ds_rows_missed(log, b)} |",
                  flush=True)
    print("\n| robot | push (0.2 m/s, 0.1 s) | at [s] | k_dcm = 3 | k_dcm = 0 |")
    print("|---|---|---|---|---|")
    for name, mids in MID_SS.items():
        b = load_robot(name)
        force = 0.2 * b.mass / 0.1  # [N]
        for stance, t in mids.items():
            for towards, sign in (("swing side", 1.0), ("stance side", -1.0)):
                fy = sign * force * (1.0 if stance == "right" else -1.0)  # +y is the right sole's swing side
                push = (t, t + 0.1, (0.0, fy, 0.0))
                cells = [walk(b, 8, controller="wbc", push=push, k_dcm=k).verdict_line() for k in (3.0, 0.0)]
                print(f"| {name} | {fy:+.1f} N on the {stance} sole, towards its {towards} | {t} | {cells[0]} | "
                      f"{cells[1]} |", flush=True)
    if args.quick:
        return
    print("\n| robot | push on the right sole, 0.1 s | survives [N] | Delta v [m/s] | fails [N] | first failure "
          "| walks | wall [s] |")
    print("|---|---|---|---|---|---|---|---|")
    for name, mids in MID_SS.items():
        b = load_robot(name)
        for towards, y in (("towards the swing side (+y)", 1.0), ("towards the stance side (-y)", -1.0)):
            t0 = time.perf_counter()
            lim = largest_push(b, (0.0, y, 0.0), start=mids["right"], n_steps=8, controller="wbc", resolution=2.0,
                               first=16.0)
            print(f"| {name} | {towards} | {lim.survived:g} | {lim.impulse / b.mass:.3f} | {lim.failed:g} | "
                  f"{lim.failure or '-'} | {len(lim.tried)} | {time.perf_counter() - t0:.0f} |", flush=True)


if __name__ == "__main__":
    main()
