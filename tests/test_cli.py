"""The biped-pin command line: verbs, outputs, errors, interruption."""

import os
import signal
import subprocess
import time

import numpy as np
import pytest

from biped_pin import urdf_string
from tests.helpers import CLI, eventually
from tests.helpers import run_cli as run


@pytest.mark.parametrize("verb", ["walk", "view", "figures", "urdf", "errata", "summary"])
def test_help_on_every_verb(verb):
    out = run(verb, "--help")
    assert out.returncode == 0 and "usage: biped-pin" in out.stdout


def test_walk_writes_every_output(tmp_path):
    out = run("walk", "--steps", "1", "--controller", "pdg", "--judge", "sagittal", "--out", str(tmp_path / "log"))
    assert out.returncode == 0, out.stderr
    assert sorted(p.name for p in (tmp_path / "log").iterdir()) == [".biped-pin-walk-outputs", "walk.npz"]
    assert "replay" not in out.stdout  # the log alone by default; the rest on request
    out = run("walk", "--steps", "1", "--controller", "pdg", "--judge", "sagittal", "--all", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "verdict: walks"
    names = sorted(p.name for p in tmp_path.iterdir() if p.name != "log")
    assert names == [".biped-pin-walk-outputs", "replay.html", "walk.csv", "walk.npz", "walk_cog_zmp.png", "walk_joints.png",
                     "walk_margins.png", "walk_reaction_torque.png"]
    assert "walked 1 of 1 steps: its CoM moved 0.15 m" in out.stdout and "replay.html" in out.stdout
    from biped_pin import WalkLog

    log = WalkLog.load(tmp_path / "walk.npz")
    assert log.controller == "PD + gravity" and log.time[-1] == pytest.approx(4.0)


@pytest.mark.parametrize("args, name", [
    (["walk", "--steps", "0"], "--steps"),
    (["walk", "--steps", "two"], "--steps"),
    (["walk", "--controller", "lqr"], "--controller"),
    (["walk", "--dt", "-1"], "--dt"),
    (["walk", "--dt", "0.003"], "--dt"),
    (["walk", "--distance", "0.05"], "--distance"),
    (["walk", "--stride", "nan"], "--stride"),
    (["urdf", "x.urdf", "--torso-mass", "0"], "--torso-mass"),
    (["fly"], "fly"),
])
def test_bad_arguments_exit_2_with_one_line(args, name, tmp_path):
    out = run(*args, cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("biped-pin: error: ") and name in lines[0], out.stderr
    assert list(tmp_path.iterdir()) == []


def test_unreachable_gait_exits_1_with_one_line(tmp_path):
    out = run("walk", "--steps", "1", "--stride", "0.9", "--out", str(tmp_path / "o"))
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "reach" in lines[0]
    assert not (tmp_path / "o").exists()  # the folder the failed run made is gone


@pytest.mark.parametrize("sig, code, twice", [(signal.SIGINT, 130, False), (signal.SIGTERM, 143, False),
                                             (signal.SIGINT, 130, True), (signal.SIGTERM, 143, True),
                                             (signal.SIGHUP, 129, False), (signal.SIGQUIT, 131, False)])
def test_interrupted_walk_leaves_no_partial_output(tmp_path, sig, code, twice):
    """One signal, or two at once: exit 130 or 143, one line, and nothing left in the folder
    (a 4-step walk on MuJoCo's floor: seconds, far longer than the signal takes to come)."""
    proc = subprocess.Popen([*CLI, "walk", "--steps", "4", "--plant", "contact-planar", "--out", str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for _ in range(60000):  # the signal comes once the walk has begun (its staging folder exists)
        if any(p.name.startswith(".staging-") for p in tmp_path.iterdir()) or proc.poll() is not None:
            break
        time.sleep(0.001)
    assert proc.poll() is None, "the walk ended before it could be interrupted"
    proc.send_signal(sig)
    if twice:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert len(err.strip().splitlines()) == 1 and "no partial output" in err
    assert list(tmp_path.iterdir()) == []


def test_urdf_verb(tmp_path):
    assert run("urdf", str(tmp_path / "a.urdf")).returncode == 0
    assert (tmp_path / "a.urdf").read_text() == urdf_string()
    assert run("urdf", str(tmp_path / "b.urdf"), "--torso-mass", "9.5").returncode == 0
    from biped_pin import load_robot

    r = load_robot(tmp_path / "b.urdf")
    assert sum(i.mass for i in r.model.inertias) == pytest.approx(16.5 + 1.5)


def test_errata_verb():
    out = run("errata")
    assert out.returncode == 0 and "h(1,2)" in out.stdout and "c_211" in out.stdout


def test_a_walk_that_tips_exits_1_with_its_verdict_and_keeps_its_log(tmp_path):
    """Judged in the sole's polygon, the thesis robot tips sideways at once (its CoM
    between the feet in single support): the log is written, the verdict says so."""
    out = run("walk", "--steps", "1", "--out", str(tmp_path))
    assert out.returncode == 1
    assert out.stdout.strip().splitlines()[-1].startswith("verdict: tips (right sole, inner edge")
    from biped_pin import WalkLog

    log = WalkLog.load(tmp_path / "walk.npz")
    assert log.verdict == "tips" and log.verdict_time == 0.0 and "inner edge" in log.verdict_detail


@pytest.mark.parametrize("dt", ["0.005", "0.05"])
def test_a_diverging_walk_is_reported_diverged(tmp_path, dt):
    """--dt 0.005 or 0.05: the digital law at 200 or 20 Hz cannot hold the chain; the
    tracking error runs away (at 20 Hz the ground force passes 10 times the weight in
    the first period): diverged, never a blame on the caller's input; the summary line
    counts the steps completed, none."""
    out = run("walk", "--steps", "1", "--dt", dt, "--judge", "sagittal", "--out", str(tmp_path))
    assert out.returncode == 1, out.stderr
    assert out.stdout.strip().splitlines()[-1].startswith("verdict: diverged (")
    assert "walked 0 of 1 steps until its verdict" in out.stdout
    assert "non-finite" not in out.stderr


def test_view_serves_a_saved_log_and_closes(tmp_path):
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path)).returncode == 0
    out = run("view", str(tmp_path / "walk.npz"), "--seconds", "1")
    assert out.returncode == 0, out.stderr
    assert "http://127.0.0.1:" in out.stdout and "server closed" in out.stdout


def test_view_of_a_missing_log_is_one_line(tmp_path):
    out = run("view", str(tmp_path / "none.npz"))
    assert out.returncode == 1 and len(out.stderr.strip().splitlines()) == 1


def test_figures_verb(tmp_path):
    out = run("figures", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    names = {p.name for p in tmp_path.iterdir() if not p.name.startswith(".")}
    promised = {f"fig_3_{i}.png" for i in (5, 6, 7, 9)} | {f"fig_4_{i}.png" for i in range(4, 12)} | {"tracking.md"}
    assert promised <= names, promised - names  # what the help and the README list
    assert "3.5-3.7, 3.9 and 4.4-4.11" in " ".join(run("--help").stdout.split())
    assert np.all([p.stat().st_size > 0 for p in tmp_path.iterdir()])


def test_robots_verb():
    out = run("robots")
    assert out.returncode == 0
    assert "talos_legs" in out.stdout and "point feet" in out.stdout


def test_walk_another_robot_writes_the_same_outputs_and_view_plays_them(tmp_path):
    out = run("walk", "--robot", "talos_legs", "--steps", "1", "--all", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != ".biped-pin-walk-outputs") == [
        "replay.html", "walk.csv", "walk.npz", "walk_cog_zmp.png", "walk_joints.png", "walk_margins.png"]
    assert "talos_legs walked 1 of 1 steps" in out.stdout and "in the support polygon" in out.stdout
    from biped_pin import WalkLog

    log = WalkLog.load(tmp_path / "walk.npz")
    # a floating robot's default: the whole-body QP on MuJoCo's floor
    assert log.robot == "talos_legs" and log.plant == "contact-3d" and log.q.shape[1] == 19
    assert log.controller == "whole-body QP + DCM"
    served = run("view", str(tmp_path / "walk.npz"), "--seconds", "1")
    assert served.returncode == 0, served.stderr
    assert "http://127.0.0.1:" in served.stdout


@pytest.mark.parametrize("robot, words", [("bolt", "point feet"), ("atlas", "unknown robot")])
def test_walk_robot_that_cannot_is_refused_clearly(tmp_path, robot, words):
    out = run("walk", "--robot", robot, "--out", str(tmp_path / "o"))
    assert out.returncode == 2 and words in out.stderr and len(out.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_stops_the_view_server(tmp_path, sig, code):
    """SIGTERM exits 143 and Ctrl-C 130 (as every verb), the server stopped with it."""
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path)).returncode == 0
    proc = subprocess.Popen([*CLI, "view", str(tmp_path / "walk.npz")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    first = proc.stdout.readline()
    assert "http://127.0.0.1:" in first
    port = int(first.split("127.0.0.1:")[1].split("/")[0])

    def servers() -> set[int]:  # this view's own server processes (other runs' may be on the machine)
        rows = subprocess.run(["ps", "-eo", "pid,ppid,args"], capture_output=True, text=True).stdout.splitlines()[1:]
        return {int(r.split()[0]) for r in rows if "biped_pin.viewer.server" in r and int(r.split()[1]) == proc.pid}

    mine = servers()
    assert mine, "the view's server process"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == code, err

    def alive(pid: int) -> bool:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return not open(f"/proc/{pid}/stat").read().split(")")[-1].split()[0] == "Z"

    eventually(lambda: not any(alive(p) for p in mine), "the view server gone")
    import socket

    with socket.socket() as s:  # nobody listens on the page's port any more
        assert s.connect_ex(("127.0.0.1", port)) != 0


@pytest.mark.parametrize("target, words", [("afile", "is a file"), ("afile/sub", "lies under the file")])
def test_walk_into_a_bad_output_place_is_one_line_before_any_work(tmp_path, target, words):
    (tmp_path / "afile").write_text("x")
    out = run("walk", "--steps", "1", "--out", str(tmp_path / target))
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
    assert "--out" in out.stderr and words in out.stderr


@pytest.mark.parametrize("args, flag", [
    (["walk", "--steps", "100000000"], "--steps"),
    (["walk", "--steps", "1", "--duration", "100000"], "--duration"),
    (["urdf", "."], "OUTPUT"),
])
def test_sizes_and_places_are_refused_up_front(tmp_path, args, flag):
    out = run(*args, cwd=tmp_path, timeout=60)
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and flag in out.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_failed_walk_leaves_no_folder_and_a_new_run_no_stale_file(tmp_path):
    out = run("walk", "--steps", "1", "--stride", "0.9", "--out", str(tmp_path / "new"))
    assert out.returncode == 1 and not (tmp_path / "new").exists()
    folder = tmp_path / "o"
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--all", "--out", str(folder)).returncode == 0
    assert (folder / "walk_reaction_torque.png").exists()
    (folder / "mine.txt").write_text("not biped-pin's")
    assert run("walk", "--robot", "talos_legs", "--plant", "constrained", "--steps", "1", "--all", "--out",
               str(folder)).returncode == 0
    names = sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))
    # The thesis walk's reaction-torque figure is gone with the thesis run; the user's file stays.
    assert names == ["mine.txt", "replay.html", "walk.csv", "walk.npz", "walk_cog_zmp.png", "walk_joints.png",
                     "walk_margins.png"]


@pytest.mark.parametrize("content", ["empty", "truncated", "inconsistent"])
def test_view_of_a_broken_log_is_one_line(tmp_path, content):
    bad = tmp_path / "bad.npz"
    if content == "empty":
        bad.write_bytes(b"")
    else:
        assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path / "w")).returncode == 0
        data = (tmp_path / "w" / "walk.npz").read_bytes()
        if content == "truncated":
            bad.write_bytes(data[: len(data) // 2])
        else:
            with np.load(tmp_path / "w" / "walk.npz") as z:
                arrays = {k: z[k] for k in z.files}
            arrays["q"] = arrays["q"][:-5]  # fewer rows than samples
            np.savez(bad, **arrays)
    out = run("view", str(bad), "--seconds", "1")
    assert out.returncode == 1 and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "not a" in out.stderr and "Traceback" not in out.stderr


def _wait_until_loading_numpy(pid: int) -> None:
    """Poll until the process has numpy's core library mapped: the command line is then loading
    (biped_pin.console has deferred SIGINT), past the interpreter's own start-up."""
    maps = f"/proc/{pid}/maps"
    for _ in range(6000):
        try:
            with open(maps, encoding="utf-8") as f:
                if "_multiarray_umath" in f.read():
                    return
        except FileNotFoundError:
            break
        time.sleep(0.001)
    pytest.fail("the command line never started loading numpy")


def test_ctrl_c_while_starting_is_no_traceback(tmp_path):
    if not os.path.exists("/proc/self/maps"):
        pytest.skip("needs /proc to see when the command line starts loading")
    proc = subprocess.Popen([*CLI, "walk", "--steps", "1", "--out", str(tmp_path / "o")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    _wait_until_loading_numpy(proc.pid)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip() == "biped-pin: interrupted; no partial output was left"
    assert not (tmp_path / "o").exists()


def test_an_unwritable_output_folder_is_refused_up_front(tmp_path, monkeypatch, capsys):
    """As root every folder is writable, so a real read-only folder cannot be made here;
    the check the command line runs before any work is os.access, refused here."""
    import os

    from biped_pin.cli.common import output_folder

    monkeypatch.setattr(os, "access", lambda path, mode: False)
    with pytest.raises(SystemExit) as info:
        output_folder(str(tmp_path / "out"), "--out")
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "argument --out" in err and "is not writable" in err and len(err.strip().splitlines()) == 1


def test_a_reader_that_goes_away_stops_the_output_quietly():
    """`biped-pin errata | head`: the reader closes the pipe before the command writes.
    The command stops with the shell's code for a closed pipe (141) and says nothing."""
    proc = subprocess.Popen([*CLI, "errata"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # before the command has loaded (about a second), so its first write fails
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 141, err
    assert err == b""


def test_the_installed_version_is_the_packages():
    import importlib.metadata

    import biped_pin

    assert importlib.metadata.version("biped-pin") == biped_pin.__version__


def test_a_verb_never_removes_another_verbs_files_or_its_own_input(tmp_path):
    """walk into D, then identify its log into the same D, then walk again: identify keeps
    the walk's log, CSV, figures and replay (each verb has its own manifest), and the
    second walk keeps identify's table; a file no verb wrote is never touched."""
    from biped_pin import WalkLog

    (tmp_path / "notes.txt").write_text("mine")
    assert run("walk", "--steps", "1", "--controller", "pdg", "--judge", "sagittal", "--out", str(tmp_path)).returncode == 0
    walked = sorted(p.name for p in tmp_path.iterdir())
    out = run("identify", str(tmp_path / "walk.npz"), "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    names = {p.name for p in tmp_path.iterdir()}
    assert set(walked) <= names and {"identification.csv", "identification_torques.png"} <= names
    assert WalkLog.load(tmp_path / "walk.npz").walks
    assert run("walk", "--steps", "1", "--controller", "pdg", "--judge", "sagittal", "--out", str(tmp_path)).returncode == 0
    assert {"identification.csv", "identification_torques.png", "notes.txt"} <= {p.name for p in tmp_path.iterdir()}
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_view_refuses_an_empty_host_warns_off_loopback_and_never_reads_a_logs_robot_as_a_path(tmp_path):
    """--host "" would bind every interface: refused (exit 2, one line); a log whose robot
    field is a path is refused (exit 1, one line) without reading that path; any other address
    than loopback is served with a warning naming it."""
    import numpy as np

    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path)).returncode == 0
    empty = run("view", str(tmp_path / "walk.npz"), "--host", "")
    assert empty.returncode == 2 and "--host" in empty.stderr and len(empty.stderr.strip().splitlines()) == 1
    foreign = run("view", str(tmp_path / "walk.npz"), "--host", "8.8.8.8")  # not this machine's: was 'no available port'
    assert foreign.returncode == 2 and "--host: '8.8.8.8' cannot be listened on here" in foreign.stderr, foreign.stderr
    assert len(foreign.stderr.strip().splitlines()) == 1
    with np.load(tmp_path / "walk.npz") as z:
        fields = dict(z)
    fields["robot"] = np.array("/etc/passwd")
    np.savez(tmp_path / "hostile.npz", **fields)
    hostile = run("view", str(tmp_path / "hostile.npz"), "--seconds", "1")
    assert hostile.returncode == 1 and "not a registry robot" in hostile.stderr, hostile.stderr
    assert len(hostile.stderr.strip().splitlines()) == 1
    exposed = run("view", str(tmp_path / "walk.npz"), "--host", "0.0.0.0", "--seconds", "0.5")
    assert exposed.returncode == 0 and "warning: serving on 0.0.0.0" in exposed.stderr, exposed.stderr


@pytest.mark.parametrize("args, flag", [
    (["--distance", "1e9"], "--distance"),
    (["--robot", "g1", "--planner", "mpc", "--to", "1e9,0,0"], "--to"),
    (["--robot", "g1", "--planner", "mpc", "--to", "nan,0,0"], "--to"),
    (["--robot", "g1", "--planner", "mpc", "--to", "1e300,0,0"], "--to"),
])
def test_unbounded_walks_are_refused_before_any_work(tmp_path, args, flag):
    """A distance or a target converted to steps is held to --max-steps before anything is
    built for it (no state machine or footsteps of billions of steps): exit 2, one line."""
    out = run("walk", *args, "--out", str(tmp_path / "o"), timeout=60)
    assert out.returncode == 2 and flag in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert len(out.stderr) < 300, out.stderr  # 1e300 m was a 300-digit step count
    assert not (tmp_path / "o").exists()



@pytest.mark.parametrize("args, flag", [
    (["--robot", "talos_legs", "--controller", "pd"], "--controller"),
    (["--robot", "talos_legs", "--plant", "contact-planar"], "--plant"),
    (["--robot", "g1", "--plant", "welded"], "--plant"),
    (["--planner", "preview"], "--planner"),  # the thesis robot's steps must end at rest
    (["--k-dcm", "1"], "--k-dcm"),  # the thesis robot has no DCM gain
    (["--robot", "talos_legs", "--plant", "ideal", "--k-dcm", "2"], "--k-dcm"),
    (["--robot", "g1", "--side-steps", "0.08", "--distance", "1"], "--distance"),  # the footsteps set the length
    (["--robot", "g1", "--to", "0.4,0.2,0.5", "--steps", "3"], "--steps"),
])
def test_a_law_or_plant_the_robot_cannot_take_is_a_usage_error(tmp_path, args, flag):
    out = run("walk", *args, "--out", str(tmp_path / "o"), timeout=60)
    assert out.returncode == 2 and f"argument {flag}" in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGHUP])
def test_view_killed_leaves_no_server_behind(tmp_path, sig):
    """kill -9 (or a hang-up) of `biped-pin view`: its meshcat server notices its parent is
    gone and ends too, instead of listening on as an orphan."""
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path)).returncode == 0
    proc = subprocess.Popen([*CLI, "view", str(tmp_path / "walk.npz")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert "http://127.0.0.1:" in proc.stdout.readline()

    def servers() -> list[str]:
        out = subprocess.run(["ps", "--ppid", str(proc.pid), "-o", "pid="], capture_output=True, text=True).stdout
        return out.split()

    children = eventually(servers, "the view's server process")
    os.kill(proc.pid, sig)
    proc.communicate(timeout=30)

    def gone() -> bool:
        return all(not os.path.exists(f"/proc/{pid}") or "zombie" in open(f"/proc/{pid}/status").read().lower()
                   for pid in children)

    eventually(gone, "the orphaned server ended", timeout=30)


def _dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def test_a_signal_inside_the_commit_leaves_every_file_or_none(tmp_path, monkeypatch):
    """A Ctrl-C delivered while the outputs move into place (injected at the first move) is
    held until the commit is whole: every file is there, then the interrupt arrives."""
    from pathlib import Path

    from biped_pin.cli.common import Staging

    stage = Staging(tmp_path / "out", "walk")
    for name in ("a.npz", "b.csv", "c.png"):
        (stage.dir / name).write_text(name)
    real = Path.replace
    sent = []

    def replace(self, target):
        if not sent:
            sent.append(True)
            os.kill(os.getpid(), signal.SIGINT)
        return real(self, target)

    monkeypatch.setattr(Path, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        with stage:
            pass
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [".biped-pin-walk-outputs", "a.npz", "b.csv", "c.png"]


def test_a_signal_as_the_outputs_move_into_place_says_they_are_whole(tmp_path, monkeypatch, capsys):
    """Found by a probe: a Ctrl-C that came while the walk's outputs were moved into place
    was held until they were all there, and then the CLI said 'no partial output was left'.
    It exits 130 and names the folder where they are, whole."""
    from pathlib import Path

    from biped_pin.cli import main

    real = Path.replace
    sent = []

    def replace(self, target):
        if not sent and ".staging-" in str(self):
            sent.append(True)
            os.kill(os.getpid(), signal.SIGINT)
        return real(self, target)

    monkeypatch.setattr(Path, "replace", replace)
    out = tmp_path / "o"
    assert main(["walk", "--steps", "1", "--judge", "sagittal", "--csv", "--out", str(out)]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"biped-pin: interrupted; the signal came as its outputs were moved into place: they are whole in "
                   f"{out}"], err
    assert sorted(p.name for p in out.iterdir()) == [".biped-pin-walk-outputs", "walk.csv", "walk.npz"]


@pytest.mark.parametrize("where", ["after the staging is made", "inside its making"])
def test_a_signal_before_the_staging_block_leaves_nothing(tmp_path, monkeypatch, capsys, where):
    """SIGTERM between a verb's Staging and its with block (or while the Staging is being
    made), twice: exit 143, one line, and neither the staging folder nor the lock is left
    (CI caught a double SIGTERM leaving both while saying 'no partial output was left')."""
    import biped_pin.cli.common as common
    from biped_pin.cli import main

    def terminate_twice() -> None:
        os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGTERM)

    if where == "after the staging is made":
        real_enter = common.Staging.__enter__

        def enter(self):  # the signal comes as the with block is entered, before its body
            terminate_twice()
            return real_enter(self)

        monkeypatch.setattr(common.Staging, "__enter__", enter)
    else:
        real_take = common.Staging._take_lock

        def take_lock(self):
            real_take(self)
            terminate_twice()

        monkeypatch.setattr(common.Staging, "_take_lock", take_lock)
    out = tmp_path / "o"
    assert main(["walk", "--steps", "1", "--judge", "sagittal", "--out", str(out)]) == 143
    assert capsys.readouterr().err.strip().splitlines() == ["biped-pin: terminated; no partial output was left"]
    assert not out.exists() and common.OPEN_STAGINGS == set()


def test_a_full_disk_names_the_output_it_could_not_write(tmp_path, monkeypatch, capsys):
    """'No space left on device' raised by a writer names no file: the CLI's one line names
    the output folder, and the folder is left as it was (the staged files removed)."""
    import errno

    import biped_pin.viewer
    from biped_pin.cli import main

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(biped_pin.viewer, "export_replay", full)  # the last write inside the staging block
    out = tmp_path / "o"
    assert main(["walk", "--steps", "1", "--judge", "sagittal", "--all", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"biped-pin: error: {os.strerror(errno.ENOSPC)}: {out}"], err
    assert not out.exists()


def test_a_full_disk_names_the_output_not_the_staging_folder(tmp_path, monkeypatch, capsys):
    """A writer that names the file it failed on names a staged path that is gone when
    the one line is printed: the line names the output it would have become."""
    import errno

    import biped_pin.viewer
    from biped_pin.cli import main

    def full(robot, log, path, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(biped_pin.viewer, "export_replay", full)
    out = tmp_path / "o"
    assert main(["walk", "--steps", "1", "--judge", "sagittal", "--all", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"biped-pin: error: {os.strerror(errno.ENOSPC)}: {out / 'replay.html'}"], err


def test_a_killed_runs_leftovers_are_cleared_and_a_second_run_at_once_is_refused(tmp_path):
    """A staging folder and a lock left by a run killed with kill -9 (a pid that no longer
    exists) are removed by the next run; a run that finds a live run writing into the same
    folder is refused in one line before any work (exit 1), and the first run's files stand."""
    out = tmp_path / "o"
    out.mkdir()
    dead = _dead_pid()
    (out / f".staging-{dead}-x1").mkdir()
    (out / f".staging-{dead}-x1" / "walk.csv").write_text("partial")
    (out / ".biped-pin.lock").write_text(f"{dead}\n")
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(out)).returncode == 0
    names = sorted(p.name for p in out.iterdir())
    assert not [n for n in names if n.startswith((".staging", ".biped-pin.lock"))], names
    first = subprocess.Popen([*CLI, "walk", "--steps", "8", "--judge", "sagittal", "--all", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    eventually(lambda: (out / ".biped-pin.lock").exists(), "the first run holds the folder")
    second = run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(out))
    assert second.returncode == 1 and "another biped-pin run" in second.stderr, second.stderr
    assert len(second.stderr.strip().splitlines()) == 1
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    assert not (out / ".biped-pin.lock").exists()


@pytest.mark.parametrize("field, value", [
    ("q", "1-D"), ("q", "strings"), ("robot", "g1"), ("time", "reversed"), ("time", "nan"),
    ("verdict_time", "a string"), ("verdict_time", "an array"),
])
def test_view_of_a_malformed_log_is_one_line(tmp_path, field, value):
    """A log changed by hand (or by another program) is refused in one line naming what is
    wrong, exit 1, never a traceback from inside numpy or meshcat."""
    import numpy as np

    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path)).returncode == 0
    with np.load(tmp_path / "walk.npz") as z:
        f = dict(z)
    f[field] = {"1-D": f["q"][:, 0], "strings": f["q"].astype(str), "g1": np.array("g1"),
                "reversed": f["time"][::-1].copy(), "nan": np.where(np.arange(f["time"].size) == 5, np.nan, f["time"]),
                "a string": np.array("soon"), "an array": np.arange(3.0)}[value]
    np.savez(tmp_path / "bad.npz", **f)
    out = run("view", str(tmp_path / "bad.npz"), "--seconds", "0.5")
    assert out.returncode == 1 and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "Traceback" not in out.stderr and "bad.npz" in out.stderr


@pytest.mark.parametrize("dt", ["2", "1e-9"])
def test_a_control_period_out_of_range_names_dt(tmp_path, dt):
    out = run("walk", "--dt", dt, "--out", str(tmp_path / "o"))
    assert out.returncode == 2 and "argument --dt" in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("change", ["nan mass", "negative mass", "not UTF-8", "not XML"])
def test_a_broken_urdf_is_one_line_before_pinocchio_reads_it(tmp_path, change):
    """A mass of NaN or -5 kg, bytes that are not UTF-8, text that is not XML: refused in
    one line naming the file (and the link), exit 1; urdfdom prints nothing."""
    import re

    text = urdf_string()
    first_mass = re.search(r'<mass value="([^"]+)"', text).group(1)
    broken = {"nan mass": text.replace(f'<mass value="{first_mass}"', '<mass value="nan"', 1).encode(),
              "negative mass": text.replace(f'<mass value="{first_mass}"', '<mass value="-5"', 1).encode(),
              "not UTF-8": text.encode("utf-8").replace(b"<robot", b"<robot \xff\xfe", 1),
              "not XML": b"<robot><link"}[change]
    path = tmp_path / "bad.urdf"
    path.write_bytes(broken)
    out = run("summary", "--urdf", str(path))
    assert out.returncode == 1 and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "bad.urdf" in out.stderr


def test_a_dangling_symlink_as_out_is_named(tmp_path):
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    out = run("walk", "--steps", "1", "--out", str(tmp_path / "link"))
    assert out.returncode == 2 and "symbolic link to nothing" in out.stderr and len(out.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("args, flag", [
    (["walk", "--distance", "1e308"], "--distance"),
    (["walk", "--robot", "talos_legs", "--planner", "mpc", "--side-steps", "nan"], "--side-steps"),
    (["walk", "--robot", "talos_legs", "--planner", "mpc", "--side-steps", "1e300"], "--side-steps"),
    (["walk", "--steps", "10000000", "--max-steps", "10000000"], "--steps"),
    (["walk", "--steps", "100000", "--max-steps", "100000"], "--steps/--duration/--dt"),
    (["walk", "--out", ""], "--out"),
])
def test_runaway_or_empty_flags_are_one_line_before_any_work(tmp_path, args, flag):
    """Found by a hostile probe: an OverflowError traceback (1e308 m), exit 1 without the
    flag (a NaN side step), 19 s and 1.75 GB before a refusal that blamed --duration (1e7
    steps), and an empty --out written into the current folder."""
    out = [] if "--out" in args else ["--out", str(tmp_path / "o")]
    r = subprocess.run([*CLI, *args, *out], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 2 and flag in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert list(tmp_path.iterdir()) == []


def test_loopback_addresses_are_told_apart_from_exposure():
    from biped_pin.cli.walk import is_loopback

    assert all(is_loopback(h) for h in ("127.0.0.1", "127.0.0.2", "localhost", "::ffff:127.0.0.1", "0x7f000001"))
    assert not any(is_loopback(h) for h in ("0.0.0.0", "8.8.8.8", "::"))


def _good_log(tmp_path):
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path / "w")).returncode == 0
    with np.load(tmp_path / "w" / "walk.npz") as z:
        return dict(z)


@pytest.mark.parametrize("change, words", [
    (lambda f: f.update(base_placement=np.full_like(f["base_placement"], np.nan)), "not finite"),
    (lambda f: f.update(q=f["q"] + 0j), "expected real numbers"),
    (lambda f: f.update(time=f["time"] * 1e5), "more than a replay's 30000"),
    (lambda f: f.update(time=f["time"] * 1e12), "more than a replay's 30000"),
])
def test_view_refuses_logs_it_cannot_draw_in_one_line(tmp_path, change, words):
    """A NaN pose was a LinAlgError, complex q a Pinocchio ArgumentError, a log stretched
    to 1e12 times its length an 873 TiB allocation (1e5: a hang): each is one line, exit 1."""
    fields = _good_log(tmp_path)
    change(fields)
    np.savez(tmp_path / "bad.npz", **fields)
    r = run("view", str(tmp_path / "bad.npz"), "--seconds", "0.1")
    assert r.returncode == 1 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_a_text_file_is_not_a_walk_log_and_whole_numbers_are_numbers(tmp_path):
    (tmp_path / "notes.npz").write_text("my notes\n")
    r = run("view", str(tmp_path / "notes.npz"))
    assert r.returncode == 1 and "not a .npz archive" in r.stderr, r.stderr
    fields = _good_log(tmp_path)
    fields["q"] = np.round(fields["q"] * 1000).astype(np.int64)  # milliradians, stored as integers
    np.savez(tmp_path / "ints.npz", **fields)
    from biped_pin.gait.log import WalkLog

    assert WalkLog.load(tmp_path / "ints.npz").q.dtype == np.float64


def test_identify_refuses_an_out_that_would_overwrite_its_input(tmp_path):
    """A log named identification.csv in the --out folder was overwritten by the table."""
    import shutil

    _good_log(tmp_path)
    target = tmp_path / "E"
    target.mkdir()
    shutil.copy(tmp_path / "w" / "walk.npz", target / "identification.csv")
    before = (target / "identification.csv").read_bytes()
    r = run("identify", str(target / "identification.csv"), "--out", str(target))
    assert r.returncode == 2 and "would overwrite" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    (tmp_path / "link.npz").symlink_to(target / "identification.csv")  # the same input through a link
    r = run("identify", str(tmp_path / "link.npz"), "--out", str(target))
    assert r.returncode == 2 and "would overwrite" in r.stderr, r.stderr
    assert (target / "identification.csv").read_bytes() == before


def test_identify_refuses_a_log_that_does_not_move(tmp_path):
    """A log whose joints never move (here q stored as whole numbers, all 0) was a
    LinAlgError traceback: its regressor is singular."""
    fields = _good_log(tmp_path)
    fields["q"] = np.zeros_like(fields["q"], dtype=np.int64)
    np.savez(tmp_path / "still.npz", **fields)
    r = run("identify", str(tmp_path / "still.npz"), "--out", str(tmp_path / "i"))
    assert r.returncode == 1 and "does not determine" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "i").exists()


@pytest.mark.parametrize("edit, words", [
    (lambda t: t.replace('ixx="0.002"', 'ixx="-1"', 1), "not positive semi-definite"),
    (lambda t: t.replace('ixy="0"', 'ixy="100"', 1), "not positive semi-definite"),
    (lambda t: t.replace('<mass value="0.25"/>', '<mass value="1e308"/>', 1), "at most 1e+06"),
    (lambda t: t.replace('ixx="0.002"', 'ixx="1e308"', 1), "of at most 1e+06 [kg m^2]"),
])
def test_summary_refuses_a_urdf_no_body_could_have(tmp_path, edit, words):
    assert run("urdf", str(tmp_path / "a.urdf")).returncode == 0
    text = (tmp_path / "a.urdf").read_text()
    bad = edit(text)
    assert bad != text
    (tmp_path / "b.urdf").write_text(bad)
    r = run("summary", "--urdf", str(tmp_path / "b.urdf"))
    assert r.returncode == 1 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_view_for_a_very_long_time_sleeps_in_chunks(tmp_path):
    """--seconds 1e308 was an OverflowError in time.sleep once the server had started."""
    _good_log(tmp_path)
    proc = subprocess.Popen([*CLI, "view", str(tmp_path / "w" / "walk.npz"), "--seconds", "1e308"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = proc.stdout.readline()
    assert "live playback" in first, first
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err, err


def test_the_summary_prints_margins_without_minus_zero_and_says_when_there_is_no_zmp():
    from biped_pin.cli.walk import mm

    assert mm(-1e-5) == "0.0 mm" and mm(-0.0) == "0.0 mm" and mm(0.0274) == "27.4 mm" and mm(-0.0016) == "-1.6 mm"
    assert mm(float("-inf")).startswith("none (no ZMP")


@pytest.mark.parametrize("args, words", [
    (["walk", "--steps", "1", "--plant", "contact-planar", "--push", "-1,0.1,10,0,0"], "push from -1.0 s"),
    (["identify", "x.npz", "--noise", "-1e-4,0.05"], "--noise"),
])
def test_a_negative_value_is_judged_by_its_option_not_read_as_an_option(tmp_path, args, words):
    """argparse reads "-1,0.1,..." as an option ("expected one argument"); the option's own
    check names what is wrong with it."""
    out = run(*args, cwd=tmp_path)
    assert out.returncode == 2 and words in out.stderr and "expected one argument" not in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_a_run_removes_only_the_last_run_s_outputs_as_it_left_them(tmp_path):
    """Found by a probe: a walk with fewer outputs removed the last run's walk.csv even
    after the user had written their own notes into it. A stale output goes only if it is
    still as the last run left it (its size and time in the manifest); a changed one stays."""
    out = tmp_path / "o"
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--csv", "--replay", "--out", str(out)).returncode == 0
    (out / "walk.csv").write_text("my notes\n")
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(out)).returncode == 0
    assert (out / "walk.csv").read_text() == "my notes\n"  # the user's now: kept
    assert not (out / "replay.html").exists()  # the last run's, unchanged: removed with it
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["walk.csv", "walk.npz"]


def test_a_file_the_walk_did_not_write_is_not_replaced(tmp_path):
    """Found by a probe: --replay replaced a user's own replay.html without a word. A file
    the walk is about to write that is not as its last run left it is refused, in one line,
    before any work; the walk's own last outputs are replaced as before."""
    out = tmp_path / "o"
    out.mkdir()
    (out / "replay.html").write_text("mine")
    r = run("walk", "--steps", "1", "--judge", "sagittal", "--replay", "--out", str(out))
    assert r.returncode == 2 and "replay.html" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert (out / "replay.html").read_text() == "mine" and not (out / "walk.npz").exists()
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(out)).returncode == 0  # not a name it writes
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(out)).returncode == 0  # its own: replaced


def test_figures_and_identify_do_not_replace_a_file_they_did_not_write(tmp_path):
    """As walk: a file of a name the verb writes, not as its last run left it, is refused in
    one line before any work, and stays."""
    from biped_pin.cli.info import FIGURE_OUTPUTS

    assert {"fig_4_5.png", "tracking.md"} <= FIGURE_OUTPUTS
    figs = tmp_path / "figs"
    figs.mkdir()
    (figs / "tracking.md").write_text("my table")
    r = run("figures", "--out", str(figs))
    assert r.returncode == 2 and "tracking.md" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert sorted(p.name for p in figs.iterdir()) == ["tracking.md"] and (figs / "tracking.md").read_text() == "my table"
    assert run("walk", "--steps", "1", "--judge", "sagittal", "--out", str(tmp_path / "w")).returncode == 0
    ident = tmp_path / "ident"
    ident.mkdir()
    (ident / "identification.csv").write_text("mine")
    r = run("identify", str(tmp_path / "w" / "walk.npz"), "--out", str(ident))
    assert r.returncode == 2 and "identification.csv" in r.stderr, r.stderr
    assert (ident / "identification.csv").read_text() == "mine"
