"""Walks per second for a 64-sample sweep: 1 process, all cores, a 2-worker Dask LocalCluster.

Run: ``.venv/bin/python benchmarks/bench_sweep.py`` (needs the ``dask`` extra).
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import time

from biped_pin.study.sweep import sweep

SPACE = {"stride": [0.15, 0.2, 0.25, 0.3], "apex_height": [0.02, 0.03, 0.04, 0.05],
         "lateral_shift": [0.03, 0.04], "controller": ["ct", "pdg"]}
FIXED = {"n_steps": 1}  # two single supports, 4 s simulated per walk


def timed(executor) -> tuple[float, object]:
    t0 = time.perf_counter()
    table = sweep(SPACE, executor=executor, progress=False, fixed=FIXED)
    return time.perf_counter() - t0, table


def main() -> None:
    n = 64
    cores = os.cpu_count() or 1
    t1, base = timed("serial")
    with cf.ProcessPoolExecutor(max_workers=cores) as ex:
        tp, pool = timed(ex)
    import distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, \
            distributed.Client(c) as client:
        td, dask_t = timed(client.get_executor())
    cols = [c for c in base.columns if c != "wall_time_s"]
    assert base[cols].equals(pool[cols]) and base[cols].equals(dask_t[cols]), "executors disagree"
    print(f"{n} walks, {cores} cores; identical tables from the three executors")
    for name, t, workers in (("1 process", t1, 1), (f"process pool, {cores} workers", tp, cores),
                             ("Dask LocalCluster, 2 workers", td, 2)):
        rate = n / t
        print(f"{name:<32}: {t:7.2f} s  {rate:6.2f} walks/s  speed-up {t1 / t:5.2f}  efficiency "
              f"{t1 / t / workers * 100:5.1f} %")


if __name__ == "__main__":
    main()
