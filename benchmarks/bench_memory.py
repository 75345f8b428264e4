"""Peak memory of a 4-step walk and of a sweep of many walks, each in a fresh process.

Run: ``.venv/bin/python benchmarks/bench_memory.py [--walks 1000]``.

Each case runs in its own interpreter and reports its peak resident set (``ru_maxrss``)
and that of its worker processes, against the same interpreter having only imported
biped-pin and loaded the robot (the baseline): what the walk or the sweep itself adds. A
sweep keeps one row per walk, never a walk's log, so its parent's peak should not grow
with the number of walks (the same sweep at a tenth of the size is the check).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CASE = r"""
import json, resource, sys
import numpy as np
from biped_pin import load_robot, walk
robot = load_robot()
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
what, n = sys.argv[1], int(sys.argv[2])
if what == "walk":
    log = walk(robot, 4)
    size = sum(np.asarray(getattr(log, f)).nbytes for f in log.__dataclass_fields__)
elif what == "sweep":
    import concurrent.futures as cf
    from biped_pin.study.sweep import sweep
    space = {"stride": list(np.linspace(0.15, 0.3, n // 2)), "controller": ["ct", "pdg"]}
    with cf.ProcessPoolExecutor(max_workers=2) as ex:
        table = sweep(space, executor=ex, progress=False, fixed={"n_steps": 1})
    size = int(table.memory_usage(deep=True).sum())
else:
    size = 0
print(json.dumps({"baseline_kb": base, "peak_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                  "children_kb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, "result_bytes": size}))
"""


def run(what: str, n: int = 0) -> dict:
    out = subprocess.run([sys.executable, "-c", CASE, what, str(n)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--walks", type=int, default=1000, help="walks in the large sweep (default 1000)")
    args = ap.parse_args(argv)
    rows = [("4-step walk (its log kept)", run("walk")),
            (f"sweep of {args.walks // 10} 1-step walks, 2 workers", run("sweep", args.walks // 10)),
            (f"sweep of {args.walks} 1-step walks, 2 workers", run("sweep", args.walks))]
    print(f"{'case':<40}{'baseline MB':>12}{'peak MB':>10}{'added MB':>10}{'workers MB':>12}{'result MB':>11}")
    for name, r in rows:
        print(f"{name:<40}{r['baseline_kb'] / 1024:>12.0f}{r['peak_kb'] / 1024:>10.0f}"
              f"{(r['peak_kb'] - r['baseline_kb']) / 1024:>10.0f}{r['children_kb'] / 1024:>12.0f}"
              f"{r['result_bytes'] / 2**20:>11.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
