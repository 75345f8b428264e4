"""The largest push each robot and law survives, side by side (docs/contact.md's push table).

    python benchmarks/push_limits.py [--quick]

A push of 0.1 s from t = 1 s of the walk (mid single support) on the base (the thesis
robot's torso), by bisection to 1 N (:func:`biped_pin.largest_push`); the thesis robot
on its 2-step walk in ``contact-planar``, judged sagittally; Talos's legs and G1 on a
1-step walk in ``contact-3d``. Prints a Markdown table and the machine.
"""

from __future__ import annotations

import argparse
import platform
import time

from biped_pin import Criteria, largest_push, load_robot

DIRECTIONS = {"forward": (1.0, 0.0, 0.0), "backward": (-1.0, 0.0, 0.0), "to the left": (0.0, 1.0, 0.0)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the thesis robot's computed torque only")
    args = ap.parse_args()
    cases = [("thesis", law, n) for law in (("ct",) if args.quick else ("ct", "pdg", "pd", "pid")) for n in (2,)]
    if not args.quick:
        cases += [("talos_legs", "ct", 1), ("g1", "ct", 1)]
    print(f"machine: {platform.machine()}, {platform.processor() or platform.platform()}, "
          f"Python {platform.python_version()}")
    print("| robot | law | plant | direction | survives [N] | fails [N] | impulse survived [N s] | first failure "
          "| walks | time [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, law, n in cases:
        robot = load_robot(name)
        planar = robot.base == "welded"
        crit = Criteria(plane="sagittal") if planar else None
        for label, d in DIRECTIONS.items():
            if planar and d[1] != 0:
                continue  # the planar plant holds the robot in the sagittal plane
            t0 = time.perf_counter()
            lim = largest_push(robot, d, n_steps=n, controller=law, criteria=crit)
            took = time.perf_counter() - t0
            print(f"| {name} | {law} | {'contact-planar' if planar else 'contact-3d'} | {label} | {lim.survived:g} | "
                  f"{lim.failed:g} | {lim.impulse:.3g} | {lim.failure or '-'} | {len(lim.tried)} | {took:.0f} |",
                  flush=True)


if __name__ == "__main__":
    main()
