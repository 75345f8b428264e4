"""What a user waits for at the command line: verbs against the API, each in a fresh interpreter.

Run: ``.venv/bin/python benchmarks/bench_cli.py [--repeat N]``. Prints the medians of
wall time (imports included) of ``biped-pin --help``, ``errata``, the default walk
(``walk --judge sagittal``: its log) and the same with every output (``--all``: the log,
CSV, figures and replay), of the same walk through the API in a fresh interpreter (the
baseline), and of the walk's outputs one by one from a saved log; the ratios are
against the API walk.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import subprocess
import sys
import tempfile
import time

API_WALK = ("from biped_pin import Criteria, load_robot, walk; "
            "walk(load_robot(), 4, criteria=Criteria(plane='sagittal'))")
OUTPUTS = """
import sys, time
import matplotlib
matplotlib.use("Agg")
from biped_pin import load_robot
from biped_pin.gait.log import WalkLog
from biped_pin.plots.walk import walk_figures
from biped_pin.viewer import export_replay
log, out = WalkLog.load(sys.argv[1]), sys.argv[2]
robot = load_robot()
for name, fn in (("npz", lambda: log.save(out + "/x.npz")), ("csv", lambda: log.save_csv(out + "/x.csv")),
                 ("figures", lambda: walk_figures(log, out)),
                 ("replay", lambda: export_replay(robot, log, out + "/x.html"))):
    t0 = time.perf_counter(); fn(); print(name, time.perf_counter() - t0)
"""


def _wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    py = sys.executable
    cli = [py, "-m", "biped_pin"]
    with tempfile.TemporaryDirectory() as tmp:
        rows = {
            "API walk, fresh interpreter (the baseline)": [py, "-c", API_WALK],
            "biped-pin walk --judge sagittal (the log)": [*cli, "walk", "--judge", "sagittal", "--out", tmp + "/l"],
            "biped-pin walk --judge sagittal --all": [*cli, "walk", "--judge", "sagittal", "--all", "--out", tmp + "/w"],
            "biped-pin errata": [*cli, "errata"],
            "biped-pin --help": [*cli, "--help"],
        }
        medians = {name: statistics.median(_wall(cmd) for _ in range(args.repeat)) for name, cmd in rows.items()}
        parts: dict[str, list[float]] = {}
        for _ in range(args.repeat):
            out = subprocess.run([py, "-c", OUTPUTS, tmp + "/w/walk.npz", tmp], check=True, capture_output=True,
                                 text=True).stdout
            for line in out.splitlines():
                name, value = line.split()
                parts.setdefault(name, []).append(float(value))
    base = medians["API walk, fresh interpreter (the baseline)"]
    print(f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, medians of {args.repeat}")
    print(f"{'what':<52}{'median [s]':>12}{'vs the API walk':>18}")
    for name, value in medians.items():
        print(f"{name:<52}{value:>12.2f}{value / base:>18.2f}")
    for name, values in parts.items():
        print(f"{'  of which, from a saved log: ' + name:<52}{statistics.median(values):>12.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
