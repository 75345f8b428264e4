"""The contact plants' convergence in MuJoCo's step, and their sensitivity to the floor's
contact parameters: the default walks at 1, 2, 4, 8 and 16 MuJoCo steps per 1 ms control
period (1 ms down to 62.5 us), each compared with the next finer; then at the default
step with a softer and a stiffer floor (solref's time constant) and another impedance
(solimp), each compared with the default.

    python benchmarks/contact_convergence.py [--quick]

Prints, per walk: the verdict, the largest joint tracking error, and the largest joint
difference [mrad] (over the samples both walks have). docs/contact.md holds the tables;
tests/test_verdict_trust.py holds the default step's tolerance.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from biped_pin import load_robot, walk
from biped_pin.gait.verdict import Criteria
from biped_pin.sim.contact import ContactPlant
from biped_pin.sim.contact_floating import FloatingContactPlant
from biped_pin.sim.mujoco_model import CONTACT_SOLIMP, CONTACT_SOLREF


def cases(quick: bool):
    thesis = load_robot()
    yield "thesis, ct, contact-planar, 4 steps", thesis, 4, "ct", lambda **kw: ContactPlant("planar", **kw)
    yield "thesis, pdg, contact-planar, 4 steps", thesis, 4, "pdg", lambda **kw: ContactPlant("planar", **kw)
    if not quick:
        talos = load_robot("talos_legs")
        yield "talos_legs, ct, contact-3d, 2 steps", talos, 2, "ct", lambda **kw: FloatingContactPlant(**kw)


FLOORS = {  # name: (solref, solimp)
    "default": (CONTACT_SOLREF, CONTACT_SOLIMP),
    "softer (solref 8 ms)": ((0.008, 1.0), CONTACT_SOLIMP),
    "stiffer (solref 2 ms)": ((0.002, 1.0), CONTACT_SOLIMP),
    "harder impedance (solimp 0.95-0.99)": (CONTACT_SOLREF, (0.95, 0.99, 0.001, 0.5, 2.0)),
}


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
    floors = []
    for name, robot, n, law, plant in cases(args.quick):
        logs, walls = {}, {}
        for s in steps:
            t0 = time.perf_counter()
            logs[s] = walk(robot, n, controller=law, plant=plant(substeps=s), criteria=Criteria(plane="sagittal"))
            walls[s] = time.perf_counter() - t0
        for s in steps:
            print(f"| {name} | {1000.0 / s:.1f} | {logs[s].verdict_line()} | {error(logs[s]):.2f} | "
                  f"{difference(logs[s], logs[2 * s]) if 2 * s in logs else '-'} | {walls[s]:.1f} |", flush=True)
        for floor, (solref, solimp) in FLOORS.items():
            log = logs[4] if floor == "default" else walk(
                robot, n, controller=law, plant=plant(solref=solref, solimp=solimp), criteria=Criteria(plane="sagittal"))
            floors.append(f"| {name} | {floor} | {log.verdict_line()} | {error(log):.2f} | "
                          f"{difference(log, logs[4]) if floor != 'default' else '-'} |")
    print("\n| walk | floor | verdict | max tracking error [mrad] | max joint difference to the default [mrad] |")
    print("|---|---|---|---|---|")
    print("\n".join(floors))


def error(log) -> float:
    return float(np.nanmax(np.abs(log.tracking_error())) * 1e3)


def difference(a, b) -> str:
    k = min(a.time.size, b.time.size)
    return f"{np.nanmax(np.abs(joints(a)[:k] - joints(b)[:k])) * 1e3:.3f}"


if __name__ == "__main__":
    main()
