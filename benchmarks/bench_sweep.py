"""Walks per second for a 64-sample sweep: the Python loop in 1 process (the baseline), the
compiled loop in 1 process, on all cores, and on a 2-worker Dask LocalCluster.

Run: ``.venv/bin/python benchmarks/bench_sweep.py`` (needs the ``dask`` extra).
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import time

import numpy as np

from biped_pin.study.sweep import sweep

SPACE = {"stride": [0.15, 0.2, 0.25, 0.3], "apex_height": [0.02, 0.03, 0.04, 0.05],
         "lateral_shift": [0.03, 0.04], "controller": ["ct", "pdg"]}
FIXED = {"n_steps": 1}  # two single supports, 4 s simulated per walk


def timed(executor, engine: str = "auto") -> tuple[float, object]:
    t0 = time.perf_counter()
    table = sweep(SPACE, executor=executor, progress=False, fixed={**FIXED, "engine": engine})
    return time.perf_counter() - t0, table


def main() -> None:
    from biped_pin.sim import native

    n = 64
    cores = os.cpu_count() or 1
    print(f"compiled loop installed: {native.extension() is not None}")
    tpy, ref = timed("serial", "python")
    t1, base = timed("serial")
    with cf.ProcessPoolExecutor(max_workers=cores) as ex:
        tp, pool = timed(ex)
    import distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, \
            distributed.Client(c) as client:
        td, dask_t = timed(client.get_executor())
    cols = [c for c in base.columns if c != "wall_time_s"]
    assert base[cols].equals(pool[cols]) and base[cols].equals(dask_t[cols]), "executors disagree"
    metrics = [c for c in cols if c not in ("engine",) and base[c].dtype.kind == "f"]
    assert (base["verdict"] == ref["verdict"]).all(), "the compiled and the Python loop give other verdicts"
    worst = max(float(np.nanmax(np.abs(base[c] - ref[c]) / np.maximum(1.0, np.abs(ref[c])))) for c in metrics)
    print(f"{n} walks, {cores} cores; identical tables from the three executors; the Python loop's table "
          f"agrees to {worst:.1e} (relative) with the same verdicts")
    for name, t, workers in (("Python loop, 1 process (baseline)", tpy, 1), ("compiled, 1 process", t1, 1),
                             (f"compiled, process pool, {cores} workers", tp, cores),
                             ("compiled, Dask LocalCluster, 2 workers", td, 2)):
        rate = n / t
        print(f"{name:<40}: {t:7.2f} s  {rate:6.2f} walks/s  {rate / workers:6.2f} walks/s/core  "
              f"x{(rate / workers) / (n / tpy):5.1f} per core vs the baseline")


if __name__ == "__main__":
    main()
