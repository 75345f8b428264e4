"""The two numerical IK providers on the floating-base robots' walking references:
damped least squares (ours) and pink (a QP per iteration, DAQP), the same tasks,
the same 1e-7 tolerance, warm-started along a single support. One command:

    python benchmarks/bench_numeric_ik.py
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin

from biped_pin import load_robot
from biped_pin.errors import BipedError
from biped_pin.gait.engine import plan
from biped_pin.kinematics.providers import numeric_ik
from biped_pin.kinematics.tasks import Task


def tasks_of(b, q: np.ndarray, stance: str) -> list[Task]:
    m = b.robot.model
    d = m.createData()
    pin.framesForwardKinematics(m, d, q)
    out = [Task("frame", d.oMf[m.getFrameId(b.sole_frame(f))].copy(), b.sole_frame(f), name=f"{f} sole",
                weight=1e3 if f == stance else 1.0) for f in ("right", "left")]
    out.append(Task("com", pin.centerOfMass(m, d, q).copy(), name="centre of mass"))
    out.append(Task("frame", pin.SE3.Identity(), m.frames[2].name, mask=(False,) * 3 + (True,) * 3,
                    name="base orientation", weight=10.0))
    return out


def main() -> None:
    print(f"{'robot':<12}{'provider':<8}{'ms/sample':>10}{'iterations':>12}{'failed':>8}{'max |dq| vs dls':>18}")
    for name in ("talos_legs", "g1"):
        b = load_robot(name)
        phases, _ = plan(b, 1)
        ph = phases[1]  # the first single support
        targets = [tasks_of(b, q, ph.phase[3:]) for q in ph.reference.q[::5]]
        results = {}
        for provider in ("dls", "pink"):
            solve = numeric_ik(provider)
            q, qs, its, failed = ph.reference.q[0].copy(), [], [], 0
            t0 = time.perf_counter()
            for tasks in targets:
                try:
                    q, it = solve(b.robot, tasks, q, tol=1e-7)
                except BipedError:
                    failed += 1
                    it = 0
                qs.append(q.copy())
                its.append(it)
            dt = (time.perf_counter() - t0) / len(targets)
            results[provider] = np.array(qs)
            diff = max(np.abs(pin.difference(b.robot.model, a, c)).max() for a, c in zip(results["dls"], qs))
            print(f"{name:<12}{provider:<8}{dt * 1e3:>10.2f}{np.mean(its):>12.1f}{failed:>8}{diff:>18.2e}")


if __name__ == "__main__":
    main()
