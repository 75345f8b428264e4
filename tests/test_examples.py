"""The scripts in examples/ run as a user runs them, and print what they promise."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("script, words", [
    ("thesis_walk.py", ["thesis: 10.0 s, welded plant", "verdict: walks", "minimum sagittal ZMP margin 36.6 mm",
                        "judged in the sole's polygon: tips"]),
    ("talos_walk.py", ["talos_legs: whole-body QP + DCM, contact-3d plant; 4 steps", "verdict: walks",
                       "minimum ZMP margin in the support polygon"]),
    ("small_sweep.py", ["stride", "controller", "completed"]),
])
def test_example_runs(script, words, tmp_path):
    if script == "talos_walk.py":
        pytest.importorskip("example_robot_data")
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, str(EXAMPLES / script)], capture_output=True, text=True, cwd=tmp_path,
                         env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    for w in words:
        assert w in out.stdout, out.stdout
    assert list(tmp_path.iterdir()) == []  # an example writes nothing where it runs
