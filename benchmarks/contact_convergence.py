"""The contact plants' convergence in MuJoCo's step: the default walks at 1, 2, 4, 8 and 16
MuJoCo steps per 1 ms control period (1 ms down to 62.5 us), each compared with the next finer.

    python benchmarks/contact_convergence.py [--quick]

Prints, per walk and step: the verdict, the largest joint tracking error, and the largest
joint difference to the walk at half the step [mrad] (over the samples both walks have).
docs/contact.md holds the table; tests/test_contact_convergence.py holds the default's tolerance.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from biped_pin import load_robot, walk
from biped_pin.gait.verdict import Criteria
from biped_pin.sim.contact import ContactPlant
from biped_pin.sim.contact_floating import FloatingContactPlant


def cases(quick: bool):
    thesis = load_robot()
    yield "thesis, ct, contact-planar, 4 steps", thesis, 4, "ct", lambda s: ContactPlant("planar", substeps=s)
    yield "thesis, pdg, contact-planar, 4 steps", thesis, 4, "pdg", lambda s: ContactPlant("planar", substeps=s)
    if not quick:
        talos = load_robot("talos_legs")
        yield "talos_legs, ct, contact-3d, 2 steps", talos, 2, "ct", lambda s: FloatingContactPlant(substeps=s)


def joints(log):
    nu = log.tau.shape[1]
    return log.q[:, -nu:]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the thesis robot only")
    args = ap.parse_args()
    steps = (1, 2, 4, 8, 16)
    print("| walk | MuJoCo step [us] | verdict | max tracking error [mrad] | max joint difference to half the step "
          "[mrad] | wall [s] |")
    print("|---|---|---|---|---|---|")
    for name, robot, n, law, plant in cases(args.quick):
        logs = {}
        walls = {}
        for s in steps:
            t0 = time.perf_counter()
            logs[s] = walk(robot, n, controller=law, plant=plant(s), criteria=Criteria(plane="sagittal"))
            walls[s] = time.perf_counter() - t0
        for s in steps:
            log = logs[s]
            err = np.nanmax(np.abs(log.tracking_error())) * 1e3
            if 2 * s in logs:
                fine = logs[2 * s]
                k = min(log.time.size, fine.time.size)
                diff = f"{np.nanmax(np.abs(joints(log)[:k] - joints(fine)[:k])) * 1e3:.3f}"
            else:
                diff = "-"
            print(f"| {name} | {1000.0 / s:.1f} | {log.verdict_line()} | {err:.2f} | {diff} | {walls[s]:.1f} |",
                  flush=True)


if __name__ == "__main__":
    main()
