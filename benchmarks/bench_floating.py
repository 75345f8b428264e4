"""A floating-base walk end to end: Talos's legs, 4 steps, in the constrained plant.

Run from the project folder: .venv/bin/python benchmarks/bench_floating.py

Prints, in one run: the walk end to end (plan with its numerical IK, the closed loop,
the log and its verdict) with the compiled constrained loop and with the Python
reference loop; the closed loop alone, both ways, on the same plan; the plan alone;
and the same planned walk in the MuJoCo contact plant (``contact-3d``), a physics
engine's own stepping of the same law from Python. Medians; ratios in the same run.
"""

from __future__ import annotations

import platform
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from biped_pin import load_robot, walk  # noqa: E402
from biped_pin.gait.engine import plan  # noqa: E402
from biped_pin.sim import native_constrained  # noqa: E402
from biped_pin.sim.constrained import simulate_biped  # noqa: E402
from biped_pin.sim.held import ConstrainedPlant  # noqa: E402

N_STEPS = 4


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def main() -> None:
    talos = load_robot("talos_legs")
    compiled = native_constrained.extension() is not None
    phases, _ = plan(talos, N_STEPS, planner="thesis")
    plan_time = np.concatenate([ph.start + ph.reference.time for ph in phases])
    Q, V, A = (np.concatenate([getattr(ph.reference, k) for ph in phases]) for k in ("q", "qd", "qdd"))
    sides = [("right", "left") if ph.phase == "ds" else (ph.phase[3:],) for ph in phases for _ in ph.reference.time]
    simulated = float(plan_time[-1] - plan_time[0])

    rows = []  # (name, median [s])
    if compiled:
        te = median_time(lambda: walk(talos, N_STEPS, plant=ConstrainedPlant(engine="compiled")), 3)
        rows.append((f"walk(talos_legs, {N_STEPS}) end to end, compiled loop", te))
    else:
        te = None
        print("the biped-pin-native extension is not installed: no compiled rows (pip install ./native)")
    tep = median_time(lambda: walk(talos, N_STEPS, plant=ConstrainedPlant(engine="python")), 1)
    rows.append(("the same walk, Python loop (engine='python')", tep))
    tpl = median_time(lambda: plan(talos, N_STEPS, planner="thesis"), 3)
    rows.append(("the plan alone (numerical IK of every sample)", tpl))
    tc = None
    if compiled:
        tc = median_time(lambda: simulate_biped(talos, plan_time, Q, V, A, sides, engine="compiled"), 3)
        rows.append(("constrained loop alone, compiled", tc))
    tp = median_time(lambda: simulate_biped(talos, plan_time, Q, V, A, sides, engine="python"), 1)
    rows.append(("constrained loop alone, Python reference", tp))
    tm = None
    try:
        import mujoco  # noqa: F401

        tm = median_time(lambda: walk(talos, N_STEPS, controller="ct", plant="contact-3d"), 1)
        rows.append(("the same walk in the MuJoCo contact plant (contact-3d), end to end", tm))
    except ImportError:
        print("mujoco is not installed: no contact-plant row")
    print(f"machine: {platform.machine()} {platform.processor() or ''}, CPython {platform.python_version()}, "
          f"pinocchio {pin.__version__}, compiled loop {'yes' if compiled else 'no'}; {simulated:.2f} s simulated "
          f"at 1 kHz")
    for name, t in rows:
        print(f"{name:<70}: median {t * 1e3:9.1f} ms  ({t / simulated * 1e3:7.2f} ms per simulated s)")
    if tc is not None and te is not None:
        print(f"Python loop / compiled loop: {tp / tc:.1f}x; end to end, Python / compiled: {tep / te:.1f}x")
    if tm is not None and te is not None:
        print(f"end to end, compiled constrained plant / MuJoCo contact plant: {te / tm:.3f}")


if __name__ == "__main__":
    main()
