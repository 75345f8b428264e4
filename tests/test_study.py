"""Parameter sweeps: executors agree, failures are rows, a sweep resumes."""

import concurrent.futures as cf
import json
import subprocess
import sys

import numpy as np
import pytest

from biped_pin import InvalidParameter
from biped_pin.study.files import load_space
from biped_pin.study.space import expand
from biped_pin.study.sweep import METRICS, sample_id, sweep
from tests.helpers import require_extension

SPACE = {"stride": [0.2, 0.3], "controller": ["ct", "pd"]}
FIXED = {"n_steps": 1, "judge": "sagittal"}  # the thesis's planar criterion; 3-D below


def _same(a, b):
    cols = [c for c in a.columns if c != "wall_time_s"]
    assert list(a.columns) == list(b.columns)
    assert a[cols].equals(b[cols])


@pytest.fixture(scope="module")
def serial():
    return sweep(SPACE, executor="serial", progress=False, fixed=FIXED)


def test_rows_and_metrics(serial):
    assert len(serial) == 4 and serial.attrs["computed"] == 4
    assert set(METRICS) <= set(serial.columns)
    # PD's swing sole dips 2 mm into the floor at lift-off (docs/contact.md): it scuffs.
    assert list(serial["verdict"]) == ["walks", "scuffs", "walks", "scuffs"]
    assert list(serial["completed"]) == [True, False, True, False]
    # A longer stride walks farther: 1 step advances the CoM by stride / 2 (to the
    # tracking error: sub-millimetre for computed torque). A scuffing row's metrics stop
    # at its scuff, 59-60 ms into the first single support: no step, millimetres of travel.
    for _, row in serial.iterrows():
        if row["completed"]:
            assert row["steps_completed"] == 1
            assert row["distance_m"] == pytest.approx(row["stride"] / 2, abs=1e-3)
        else:
            assert row["steps_completed"] == 0 and row["verdict_time_s"] < 0.1
            assert row["distance_m"] < 0.1 * 0.075  # 0.1 s at most at the gait's 0.075 m/s
    assert (serial["energy_J"] > 0).all()


def test_the_plot_colours_only_the_walks_that_walk(serial, tmp_path):
    """PD's rows scuff: their cells take no colour (NaN) and name the verdict; computed
    torque's cells are the mean of its walking rows, whatever PD's numbers were."""
    from biped_pin.study.files import metric_grid, plot_metric

    xs, ys, values, labels = metric_grid(serial, "peak_torque_Nm", "stride", "controller")
    assert ys == ["ct", "pd"] and xs == [0.2, 0.3]
    assert np.isnan(values[1]).all() and labels == {(1, 0): "scuffs", (1, 1): "scuffs"}
    ct = serial[serial["controller"] == "ct"].sort_values("stride")["peak_torque_Nm"].to_numpy()
    np.testing.assert_array_equal(values[0], ct)
    mixed = serial.assign(controller="any")  # one row per cell walks, one fails
    _, _, v, lab = metric_grid(mixed, "peak_torque_Nm", "stride", "controller")
    assert lab == {(0, 0): "1/2 fail", (0, 1): "1/2 fail"}
    np.testing.assert_array_equal(v[0], ct)
    assert plot_metric(serial, "peak_torque_Nm", "stride", "controller", tmp_path / "p.png").stat().st_size > 0


def test_process_pool_gives_the_same_table(serial):
    with cf.ProcessPoolExecutor(max_workers=2) as ex:
        pool = sweep(SPACE, executor=ex, progress=False, fixed=FIXED)
    _same(serial, pool)


def test_dask_local_cluster_gives_the_same_table(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        table = sweep(SPACE, executor=client.get_executor(), progress=False, fixed=FIXED)
    _same(serial, table)


def test_failing_samples_are_rows_with_reasons():
    table = sweep([{"stride": 0.9}, {"stride": 0.3, "omega": 1.0, "controller": "pd"}, {"stride": 0.3}],
                  executor="serial", progress=False, fixed=FIXED)
    assert list(table["completed"]) == [False, False, True]
    assert "reach" in table["reason"][0] and table["verdict"][0] == "unreachable"
    assert table["verdict"][1] in ("tips", "diverged", "scuffs") and table["reason"][1].startswith(table["verdict"][1])
    assert table["reason"][2] == "" and table["verdict"][2] == "walks"


def test_judged_in_3d_the_thesis_walk_tips_sideways():
    """Laterally the thesis robot's ZMP is off its sole in single support (docs/errata.md):
    judged in the sole's polygon, the row says so, with the sole and the edge."""
    table = sweep([{"stride": 0.3}], executor="serial", progress=False, fixed={"n_steps": 1})
    assert table["verdict"][0] == "tips" and not table["completed"][0]
    assert "right sole, inner edge" in table["reason"][0] and table["verdict_time_s"][0] == 0.0


class _Interrupting(cf.Executor):
    """Runs samples in this process and stops the sweep after ``limit`` results."""

    def __init__(self, limit):
        self.limit, self.ran = limit, 0

    def submit(self, fn, *args, **kwargs):
        fut = cf.Future()
        if self.ran >= self.limit:
            fut.set_exception(KeyboardInterrupt())
        else:
            self.ran += 1
            fut.set_result(fn(*args, **kwargs))
        return fut


def test_an_interrupted_sweep_resumes_without_recomputing(tmp_path, serial):
    store = tmp_path / "store.jsonl"
    with pytest.raises(KeyboardInterrupt):
        sweep(SPACE, executor=_Interrupting(2), progress=False, store=store, fixed=FIXED)
    rows = [json.loads(line) for line in store.read_text().splitlines()]
    assert len(rows) == 2
    store.write_text(store.read_text() + '{"sample_id": "cut mid-li')  # a line the interruption cut
    resumed = sweep(SPACE, executor="serial", progress=False, store=store, fixed=FIXED)
    assert resumed.attrs["computed"] == 2
    _same(serial, resumed)
    again = sweep(SPACE, executor="serial", progress=False, store=store, fixed=FIXED)
    assert again.attrs["computed"] == 0
    # Rows of other code (another version, an edit), or with no row in them, are recomputed, not trusted.
    lines = store.read_text().splitlines()
    other = [json.dumps({**json.loads(x), "_code": "another"}) for x in lines if x.startswith("{") and "_code" in x]
    store.write_text("\n".join(other + ['{}', '[1, 2]', '"x"', '{"sample_id": "bare"}']) + "\n")
    redone = sweep(SPACE, executor="serial", progress=False, store=store, fixed=FIXED)
    assert redone.attrs["computed"] == 4
    _same(serial, redone)


@pytest.mark.parametrize("space, words", [
    ({"stride": []}, "empty range"),
    ({"strid": [0.3]}, "unknown parameter"),
    ({"stride": [-0.3]}, "stride"),
    ({"controller": ["lqr"]}, "controller"),
    ({"stride": 0.3}, "must list its values"),
    # what walk() refuses for the sample's robot, found by a probe to reach the table as "refused" rows
    ({"robot": ["talos_legs"], "controller": ["pd"]}, "laws are"),
    ({"robot": ["talos_legs"], "plant": ["welded"]}, "welded bases"),
    ({"robot": ["g1"], "plant": ["contact-planar"]}, "sagittal plane"),
    ({"robot": ["g1"], "duration": [0.555]}, "duration = 0.555 s is not a whole number"),
    ({"planner": ["preview"]}, "end at rest"),
    ({"plant": ["constrained"]}, "floating bases"),
])
def test_bad_space_is_refused_before_any_work(space, words):
    with pytest.raises(InvalidParameter, match=words):
        sweep(space, executor=_Interrupting(0), progress=False)


def test_sample_id_is_stable():
    a = expand({"stride": [0.3]}, FIXED)[0]
    assert sample_id(a) == sample_id(dict(reversed(list(a.items()))))


def test_toml_space_and_cli(tmp_path):
    space = tmp_path / "space.toml"
    space.write_text('[grid]\nstride = [0.2, 0.3]\napex_height = [0.03, 0.04]\n[fixed]\nn_steps = 1\njudge = "sagittal"\n')
    grid, fixed = load_space(space)
    assert grid == {"stride": [0.2, 0.3], "apex_height": [0.03, 0.04]} and fixed == {"n_steps": 1, "judge": "sagittal"}
    out = tmp_path / "results.csv"
    cmd = [sys.executable, "-m", "biped_pin", "sweep", str(space), "--workers", "2", "--out", str(out),
           "--plot", "energy_J", "--x", "stride", "--y", "apex_height"]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    import pandas as pd

    table = pd.read_csv(out)
    assert len(table) == 4 and table["completed"].all()
    assert (tmp_path / "results.png").stat().st_size > 10_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.csv", "results.png", "space.toml"]


@pytest.mark.parametrize("kind, words", [
    ("binary", "is not UTF-8 text"),
    ("folder", "is not a regular file"),
    ("huge", "more than a space's 1000000"),
    ("device", "is not a regular file"),
])
def test_a_space_that_is_not_a_toml_text_is_one_line(tmp_path, kind, words):
    """A binary space file was a UnicodeDecodeError traceback; a folder or /dev/zero would be
    read (or read for ever): each is one line, exit 2, before any work."""
    space = {"folder": tmp_path, "device": "/dev/zero"}.get(kind, tmp_path / "s.toml")
    if kind == "binary":
        (tmp_path / "s.toml").write_bytes(b"[grid]\nstride = [0.2]\n\xff\xfe\x00")
    elif kind == "huge":
        (tmp_path / "s.toml").write_text("#" * 1_000_001)
    run = subprocess.run([sys.executable, "-m", "biped_pin", "sweep", str(space), "--out", str(tmp_path / "r.csv")],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and words in run.stderr and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert not (tmp_path / "r.csv").exists()


def test_garbled_resume_lines_run_again(tmp_path):
    """Lines of a resume file that are not rows of this code ({}, [1, 2], "x", a bare
    sample id, bytes that are not UTF-8) are not trusted: their samples run again."""
    from biped_pin.study.store import read_store, stored_line

    good = {m: 1.0 for m in METRICS} | {"sample_id": "a"}
    store = tmp_path / "r.jsonl"
    store.write_bytes(b'{}\n[1, 2]\n"x"\n{"sample_id": "b"}\n\xff\xfe\n' + stored_line(good).encode())
    assert list(read_store(store)) == ["a"]


def test_cli_bad_space_exits_with_one_line(tmp_path):
    space = tmp_path / "space.toml"
    space.write_text("[grid]\nwings = [2]\n")
    run = subprocess.run([sys.executable, "-m", "biped_pin", "sweep", str(space), "--out", str(tmp_path / "r.csv")],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and "wings" in run.stderr


@pytest.mark.parametrize("line, words", [
    ("dt = [0.5]", "control period in (0, 0.1]"),
    ("n_steps = [1000]", "from 1 to 200"),
    ("n_steps = [1e20]", "from 1 to 200"),
    ("poles = [[1.0, -2.0, -3.0, -4.0]]", "stable poles"),
    ('robot = ["bolt"]', "cannot walk here"),
    ("duration = [1e5]", "more than 5e+06"),
])
def test_a_sweep_refuses_before_any_walk_what_walk_refuses(tmp_path, line, words):
    """The values walk() refuses are refused by the sweep too, at once and with exit 2 (before,
    they were rows with a reason, and a 1e5 s duration ran out of memory)."""
    space = tmp_path / "space.toml"
    space.write_text(f"[grid]\n{line}\n")
    run = subprocess.run([sys.executable, "-m", "biped_pin", "sweep", str(space), "--out", str(tmp_path / "r.csv")],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and words in run.stderr and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["space.toml"]


def _processes_with(text: str) -> list[str]:
    out = subprocess.run(["ps", "-ewwo", "pid,args"], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if text in line and "ps -ewwo" not in line]


# 16 two-step walks on MuJoCo's floor (each about 2 s of one core, judged sagittally so that
# they run to their end): far longer (about 15 s on two workers) than the tests wait before
# stopping them. (The welded plant's compiled walks would all be over in 2 s.)
SIXTEEN = ('[grid]\nstride = [0.2, 0.22, 0.24, 0.26, 0.28, 0.3, 0.32, 0.34]\ncontroller = ["ct", "pdg"]\n'
           '[fixed]\nn_steps = 2\nplant = "contact-planar"\njudge = "sagittal"\n')


def _wait_for_workers(name: str, timeout: float = 30.0) -> None:
    """Until the sweep and its two pool workers are running (bounded in time)."""
    import time

    deadline = time.time() + timeout
    while len(_processes_with(name)) < 3:
        assert time.time() < deadline, "the sweep's workers did not start"
        time.sleep(0.1)


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM", "SIGKILL"])
def test_a_stopped_pool_sweep_exits_and_leaves_no_worker(tmp_path, how):
    import signal
    import time

    space = tmp_path / f"sixteen-{how}.toml"
    space.write_text(SIXTEEN)
    proc = subprocess.Popen([sys.executable, "-m", "biped_pin", "sweep", str(space), "--workers", "2", "--out",
                             str(tmp_path / "x.parquet")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_workers(str(space))
    proc.send_signal(getattr(signal, how))
    _, err = proc.communicate(timeout=60)  # no hang
    assert proc.returncode == {"SIGINT": 130, "SIGTERM": 143, "SIGKILL": -9}[how], err
    if how != "SIGKILL":
        assert len(err.strip().splitlines()) == 1 and "no table was written" in err and "resume" in err
    deadline = time.time() + 5
    while _processes_with(str(space)) and time.time() < deadline:
        time.sleep(0.2)
    assert _processes_with(str(space)) == []  # no orphan worker
    assert not (tmp_path / "x.parquet").exists()


@pytest.mark.parametrize("text, words", [
    ("grid = 5\n", "expected a [grid] table"),
    ("sample = [1, 2]\n", "expected [[sample]] tables"),
    ("[grid]\nstride = [0.3]\n[fixd]\nn_steps = 1\n", "unknown table"),
    ("n_steps = 1\n[grid]\nstride = [0.3]\n", "unknown table(s) or key(s) ['n_steps']"),
    ("[grid]\n", "is empty"),
    ("[grid]\nstride = [0.3]\n[fixed]\nstride = 0.2\n", "both [grid] and [fixed]"),
])
def test_bad_toml_spaces_are_refused(tmp_path, text, words):
    space = tmp_path / "s.toml"
    space.write_text(text)
    with pytest.raises(InvalidParameter) as info:
        load_space(space)
    assert words in str(info.value)


@pytest.mark.parametrize("extra, flag", [
    (["--plot", "nosuch", "--x", "stride", "--y", "controller"], "--plot"),
    (["--plot", "energy_J", "--x", "stride", "--y", "colour"], "--y"),
    (["--scheduler", "notanaddress"], "--scheduler"),
    (["--out", "."], "--out"),
])
def test_sweep_options_are_checked_before_any_walk(tmp_path, extra, flag):
    space = tmp_path / "s.toml"
    space.write_text('[grid]\nstride = [0.2, 0.3]\ncontroller = ["ct"]\n[fixed]\nn_steps = 1\n')
    args = [sys.executable, "-m", "biped_pin", "sweep", str(space), "--workers", "1"]
    if "--out" not in extra:
        args += ["--out", str(tmp_path / "r.csv")]
    run = subprocess.run(args + extra, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert run.returncode == 2, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and flag in run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_a_huge_grid_is_refused_before_it_is_built(tmp_path):
    space = {k: list(range(10)) for k in "abcdefghi"}  # 1e9 samples
    with pytest.raises(InvalidParameter, match="1e\\+09 samples, more than 100000"):
        expand(space)
    assert len(expand({"stride": [0.2, 0.3]}, max_samples=2)) == 2


def test_a_killed_worker_is_one_line_that_says_how_to_resume(tmp_path):
    import signal
    import time

    space = tmp_path / "sixteen-kill.toml"
    space.write_text(SIXTEEN)
    out = tmp_path / "x.csv"
    proc = subprocess.Popen([sys.executable, "-m", "biped_pin", "sweep", str(space), "--workers", "2", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_workers(str(space))  # a worker's death breaks the pool whether or not it had begun a walk
    children = subprocess.run(["ps", "--ppid", str(proc.pid), "-o", "pid="], capture_output=True, text=True).stdout.split()
    assert children  # the pool's workers
    import os

    os.kill(int(children[0]), signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    assert len(err.strip().splitlines()) == 1 and "worker process died" in err and "resume" in err
    assert (tmp_path / "x.csv.partial.jsonl").exists() and not out.exists()
    deadline = time.time() + 5
    while _processes_with(str(space)) and time.time() < deadline:
        time.sleep(0.2)
    assert _processes_with(str(space)) == []


def test_the_engine_parameter_runs_the_python_reference_with_the_same_rows():
    import numpy as np

    from biped_pin.sim import native

    require_extension(native.extension())  # auto would be the Python loop too: nothing to compare

    space = {"stride": [0.2, 0.3], "controller": ["ct", "pid"]}
    py = sweep(space, executor="serial", progress=False, fixed={"n_steps": 1, "engine": "python"})
    auto = sweep(space, executor="serial", progress=False, fixed={"n_steps": 1, "engine": "auto"})
    assert list(py["verdict"]) == list(auto["verdict"])
    for m in ("min_zmp_margin_m", "peak_torque_Nm", "energy_J", "rms_tracking_error_rad"):
        assert np.allclose(auto[m], py[m], rtol=1e-12, atol=1e-12), m
    with pytest.raises(InvalidParameter, match="engine = 'fast'"):
        sweep(space, executor="serial", progress=False, fixed={"n_steps": 1, "engine": "fast"})


def test_a_floating_robots_sweep_runs_the_engine_it_is_given():
    """The engine parameter reaches the constrained plant: the compiled and the Python
    loops give the same rows; the thesis robot's closed form is refused, row by row."""
    import numpy as np

    pytest.importorskip("example_robot_data")
    from biped_pin.sim import native_constrained

    require_extension(native_constrained.extension())
    space = {"robot": ["talos_legs"], "engine": ["python", "compiled", "closed-form"]}
    rows = sweep(space, executor="serial", progress=False, fixed={"n_steps": 1, "plant": "constrained"}
                 ).set_index("engine")
    assert rows.loc["python", "verdict"] == rows.loc["compiled", "verdict"] == "walks"
    for m in ("min_zmp_margin_m", "peak_torque_Nm", "rms_tracking_error_rad", "distance_m"):
        assert np.isclose(rows.loc["compiled", m], rows.loc["python", m], rtol=1e-12, atol=1e-12), m
    assert rows.loc["closed-form", "verdict"] == "refused"
    assert "closed-form" in rows.loc["closed-form", "reason"]


def test_more_workers_than_walks_or_cores_are_not_started(tmp_path):
    """--workers 64 for 3 walks starts no more processes than the walks (and at most two per
    core), and says so on one line."""
    space = tmp_path / "s.toml"
    space.write_text('[grid]\nstride = [0.2, 0.25, 0.3]\n[fixed]\nn_steps = 1\njudge = "sagittal"\n')
    run = subprocess.run([sys.executable, "-m", "biped_pin", "sweep", str(space), "--workers", "64", "--out",
                          str(tmp_path / "r.csv")], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "--workers 64: 3 local worker(s)" in run.stderr or "--workers 64: 2 local worker(s)" in run.stderr \
        or "local worker(s), at most 2 per core (1)" in run.stderr, run.stderr


@pytest.mark.parametrize("delay", [0.0, 0.05, 0.3])
def test_a_repeated_ctrl_c_ends_the_sweep_at_once_with_one_line(tmp_path, delay):
    """Two SIGINTs, the second `delay` seconds after the first (while the first is being
    handled): the sweep ends within seconds with exit 130 and one line, no traceback, and
    its workers are gone (they are terminated, not waited for)."""
    import signal
    import time

    space = tmp_path / f"sixteen-twice-{delay}.toml"
    space.write_text(SIXTEEN)
    proc = subprocess.Popen([sys.executable, "-m", "biped_pin", "sweep", str(space), "--workers", "2", "--out",
                             str(tmp_path / "x.parquet")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_workers(str(space))
    proc.send_signal(signal.SIGINT)
    if delay:
        time.sleep(delay)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err and "Exception ignored" not in err, err
    from tests.helpers import eventually

    eventually(lambda: _processes_with(str(space)) == [], "no worker left", timeout=10)


def test_an_interrupted_sweep_keeps_what_finished_and_says_how_many(tmp_path):
    """Ctrl-C once some walks have finished: the line says how many the resume file keeps,
    and it keeps exactly those (the walks in flight are dropped, not claimed)."""
    import json as _json
    import re
    import signal

    from tests.helpers import eventually

    space = tmp_path / "sixteen-kept.toml"
    space.write_text(SIXTEEN)
    store = tmp_path / "x.parquet.partial.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "biped_pin", "sweep", str(space), "--workers", "2", "--out",
                             str(tmp_path / "x.parquet")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    eventually(lambda: store.exists() and store.read_text().count("\n") >= 1, "a walk finished", timeout=120)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    said = re.search(r"the (\d+) walks finished so far are kept", err)
    assert said, err
    rows = [_json.loads(line) for line in store.read_text().splitlines() if line.strip()]
    assert int(said.group(1)) == len(rows) >= 1


def test_a_store_that_is_the_table_or_not_a_resume_file_is_refused(tmp_path):
    """--store equal to --out would lose the resume file to the table; a --store holding
    anything but a sweep's rows is not appended to: both exit 2 before any walk."""
    space = tmp_path / "s.toml"
    space.write_text('[grid]\nstride = [0.2]\n[fixed]\nn_steps = 1\n')
    mine = tmp_path / "notes.txt"
    mine.write_text("my notes\n")
    for store, out in ((tmp_path / "r.csv", tmp_path / "r.csv"), (mine, tmp_path / "r.csv")):
        run = subprocess.run([sys.executable, "-m", "biped_pin", "sweep", str(space), "--store", str(store), "--out",
                              str(out)], capture_output=True, text=True, timeout=60)
        assert run.returncode == 2 and "--store" in run.stderr and len(run.stderr.strip().splitlines()) == 1
    assert mine.read_text() == "my notes\n" and not (tmp_path / "r.csv").exists()


def _sweep(tmp_path, *args, timeout=300):
    return subprocess.run([sys.executable, "-m", "biped_pin", "sweep", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=tmp_path)


@pytest.mark.parametrize("text, extra, words", [
    ("[grid]\nstride = " + "[" * 5000 + "0.2" + "]" * 5000 + "\n", [], "nests its values too deeply"),
    ('[grid]\nstride = [0.2, 0.3]\n[fixed]\nn_steps = 1\n', ["--plot", "energy_J", "--x", "stride", "--y", "stride"],
     "both are 'stride'"),
    ('[grid]\nstride = [0.2, 0.3]\n[fixed]\nn_steps = 1\n', ["--plot", "energy_J", "--x", "omega", "--y", "stride"],
     "'omega' is not set by"),
    ('[grid]\nstride = [0.2, 0.3]\n[fixed]\nn_steps = 1\n', ["--x", "stride", "--y", "n_steps"], "--plot METRIC"),
])
def test_a_space_or_plot_that_cannot_work_is_refused_before_any_walk(tmp_path, text, extra, words):
    """A deeply nested TOML was a RecursionError of 3000 lines; --x equal to --y, or a
    parameter the space does not set, failed only after every walk."""
    (tmp_path / "s.toml").write_text(text)
    r = _sweep(tmp_path, "s.toml", "--out", "r.csv", *extra)
    assert r.returncode == 2 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr[-500:]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_a_stored_row_is_used_only_if_it_is_that_samples(tmp_path):
    """Rows of the resume file whose parameters are not their sample's, or whose metrics
    have the wrong types, are recomputed, not copied into the table."""
    from biped_pin.study.store import stored_line

    space = {"stride": [0.2, 0.3]}
    fixed = {"n_steps": 1, "judge": "sagittal"}
    first = sweep(space, executor="serial", progress=False, fixed=fixed)
    rows = first.to_dict("records")
    forged = dict(rows[0], stride=0.99)  # the right sample id, another stride
    typed = dict(rows[1], completed="yes")
    extra = dict(rows[1], omega=999.0)  # a parameter the space does not set
    store = tmp_path / "r.jsonl"
    store.write_text(stored_line(forged) + stored_line(typed) + stored_line(extra))
    again = sweep(space, executor="serial", progress=False, fixed=fixed, store=store)
    assert again.attrs["computed"] == 2 and "omega" not in again.columns
    assert sorted(again["stride"]) == [0.2, 0.3] and again["completed"].map(type).eq(bool).all()


def test_a_second_sweep_into_the_same_table_is_refused_and_another_spaces_rows_are_kept(tmp_path):
    """Two sweeps into one --out at once: the second is refused in one line (the last one
    used to win silently). A resume file holding another space's finished walks is kept,
    not deleted with this sweep's."""
    import os

    (tmp_path / "s.toml").write_text('[grid]\nstride = [0.2]\n[fixed]\nn_steps = 1\njudge = "sagittal"\n')
    (tmp_path / ".r.csv.biped-pin.lock").write_text(f"{os.getpid()}\n")  # held by a live process (this one)
    r = _sweep(tmp_path, "s.toml", "--out", "r.csv")
    assert r.returncode == 1 and "another biped-pin run" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "r.csv").exists()
    (tmp_path / ".r.csv.biped-pin.lock").unlink()
    other = {m: 1.0 for m in METRICS} | {"sample_id": "0123456789abcdef", "stride": 0.5}
    from biped_pin.study.store import stored_line

    (tmp_path / "r.csv.partial.jsonl").write_text(stored_line(other))
    r = _sweep(tmp_path, "s.toml", "--out", "r.csv")
    assert r.returncode == 0, r.stderr
    assert "kept" in r.stderr and (tmp_path / "r.csv.partial.jsonl").read_text().startswith(stored_line(other))
    assert not (tmp_path / ".r.csv.biped-pin.lock").exists()
