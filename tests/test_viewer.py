"""The viewer: frames, the no-op backend, the HTML replay and the live server,
in a real browser (headless Chromium) where one is installed."""

import io
import os
import subprocess

import numpy as np
import pytest

from biped_pin.gait.engine import walk
from biped_pin.viewer import NullBackend, export_replay, serve, walk_frames
from biped_pin.viewer.backend import draw
from biped_pin.viewer.frames import physical_name
from tests.browser import find_browser, start_driver
from tests.helpers import SAGITTAL, eventually

PARTS = {"right_foot_0", "right_foot_1", "right_shin_0", "right_thigh_0", "pelvis_0", "torso_0", "torso_1",
         "left_thigh_0", "left_shin_0", "left_foot_0", "left_foot_1"}


@pytest.fixture(scope="module")
def log(robot):
    return walk(robot, 2, criteria=SAGITTAL)


def meshcat_servers() -> int:
    """The viewer servers this test process started (its descendants: another run on the
    machine, a probe or a second test suite, has servers of its own that are not counted)."""
    out = subprocess.run(["ps", "-eo", "pid=,ppid=,args="], capture_output=True, text=True).stdout
    parent, args = {}, {}
    for line in out.splitlines():
        pid, ppid, *rest = line.split(None, 2)
        parent[int(pid)], args[int(pid)] = int(ppid), rest[0] if rest else ""

    def ours(pid: int) -> bool:
        while pid > 1:
            pid = parent.get(pid, 0)
            if pid == os.getpid():
                return True
        return False

    return sum("biped_pin.viewer.server" in a and ours(pid) for pid, a in args.items())


def test_physical_names():
    assert physical_name("stance_shin_0", "right") == "right_shin_0"
    assert physical_name("swing_shin_0", "right") == "left_shin_0"
    assert physical_name("stance_foot_1", "left") == "left_foot_1"
    assert physical_name("pelvis_0", "left") == "pelvis_0"


def test_frames_follow_the_walk(robot, log):
    fr = walk_frames(robot, log, fps=30)
    assert fr.time.size == int(log.time[-1] * 30) + 1  # 6 s walk: 181 frames
    assert {p.name for p in fr.parts} == PARTS
    # The drawn right sole plate sits on the right sole landmark at every frame.
    idx = np.minimum(np.searchsorted(log.time, fr.time + log.time[0] - 1e-12), log.time.size - 1)
    plate = next(p for p in fr.parts if p.name == "right_foot_0")
    P = fr.poses["right_foot_0"]
    sole = P[:, :3, 3] - P[:, :3, 2] * plate.size[2] / 2  # the plate's bottom face centre
    np.testing.assert_allclose(sole, log.landmark("right_sole")[idx], atol=1e-12)
    # Parts move continuously across the changes of base (no part jumps between legs).
    for name, P in fr.poses.items():
        assert np.abs(np.diff(P[:, :3, 3], axis=0)).max() < 0.05, name
    assert fr.footprints.shape == (3, 4, 4)


def test_null_backend_gets_robot_markers_footprints(robot, log):
    b = NullBackend()
    fr = walk_frames(robot, log)
    draw(b, fr, 30.0)
    assert {f"robot/{p}" for p in PARTS} <= set(b.objects)
    assert {"markers/torso_point", "markers/com", "markers/zmp"} <= set(b.objects)
    assert sum(k.startswith("footprints/") for k in b.objects) == 3
    assert b.animation is not None and b.animation[0].time.size == fr.time.size


@pytest.fixture(scope="module")
def replay(robot, log, tmp_path_factory):
    before = meshcat_servers()
    path = export_replay(robot, log, tmp_path_factory.mktemp("replay") / "replay.html")
    assert meshcat_servers() == before  # the export's server is gone
    return path


def test_replay_is_a_whole_self_contained_page(replay):
    text = replay.read_text(encoding="utf-8")
    assert text.lstrip().lower().startswith("<!doctype html") or text.lstrip().startswith("<html")
    assert "http://" not in text.split("<script")[0]  # no external resources before the scripts
    assert text.rstrip().endswith("</html>")
    assert [p.name for p in replay.parent.iterdir()] == ["replay.html"]


def test_a_failing_walks_replay_ends_at_its_verdict_and_says_it(robot, tmp_path):
    """PD scuffs 59 ms into the thesis walk: its log, and so its replay, ends there; the page
    states the verdict (kind, time, what failed) and what the magenta marker means. A walk
    failing at its first sample still gives a replay (one frame)."""
    from biped_pin.viewer import verdict_overlay

    log = walk(robot, 1, controller="pd", criteria=SAGITTAL)
    assert log.verdict == "scuffs" and log.time[-1] == log.verdict_time < 0.1
    text = export_replay(robot, log, tmp_path / "replay.html").read_text(encoding="utf-8")
    assert verdict_overlay(log) in text and log.verdict_line() in verdict_overlay(log)
    assert "magenta cube marks where and when it failed" in verdict_overlay(log)
    frames = walk_frames(robot, log)
    assert frames.time[-1] <= log.verdict_time and "failure" in frames.markers
    at_once = walk(robot, 1)  # judged in the sole's polygon: tips at t = 0
    assert at_once.time.size == 1
    assert walk_frames(robot, at_once).time.size == 1
    assert "tips (" in export_replay(robot, at_once, tmp_path / "once.html").read_text(encoding="utf-8")


# Locally the browser tests skip when no Chromium is installed; in CI (CI=true) they must run.
needs_browser = pytest.mark.skipif(find_browser() is None and os.environ.get("CI") != "true",
                                   reason="no chromium + chromedriver on this machine")

SCENE_JS = """
const root = viewer.scene_tree.find(["meshcat"]);
const kids = (n) => n ? Object.keys(n.children) : [];
const robot = root.children["robot"], markers = root.children["markers"], feet = root.children["footprints"];
const a = viewer.animator;
let frames = 0;
if (a.actions.length) { const c = a.actions[0].getClip(); frames = c.tracks.length ? c.tracks[0].times.length : 0; }
return {top: kids(viewer.scene_tree), robot: kids(robot), markers: kids(markers), feet: kids(feet),
        canvases: document.querySelectorAll("canvas").length, duration: a.duration, actions: a.actions.length,
        frames: frames};
"""


def _script_once_loaded(driver, script, ready):
    """The script's result once ``ready`` says the page has built it; None while it cannot run yet."""
    from selenium.common.exceptions import JavascriptException

    try:
        info = driver.execute_script(script)
    except JavascriptException:  # the scene tree is still being built
        return None
    return info if ready(info) else None


def _check_page(driver, robot_log, fps=30.0):
    info = eventually(lambda: _script_once_loaded(driver, SCENE_JS, lambda i: i["frames"] > 0 and PARTS <= set(i["robot"])),
                      "the page's robot and animation loaded")
    # JavaScript errors only: the live server has no favicon, a 404 the browser logs as "network".
    errors = [e for e in driver.get_log("browser")
              if e["level"] == "SEVERE" and not (e.get("source") == "network" and "favicon.ico" in e["message"])]
    assert errors == [], errors
    assert info["canvases"] >= 1
    assert "meshcat" in info["top"]
    assert PARTS <= set(info["robot"])
    assert {"torso_point", "com", "zmp"} <= set(info["markers"])
    assert len(info["feet"]) == 3
    n_frames = int(robot_log.time[-1] * fps) + 1
    assert info["frames"] == n_frames
    assert info["duration"] == pytest.approx((n_frames - 1) / fps, abs=1e-6)
    # Robot-coloured (orange) pixels where the robot stands: the middle of the view.
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(driver.get_screenshot_as_png())).convert("RGB")).astype(int)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    orange = (r > 170) & (g > 70) & (g < 150) & (b < 70)
    h, w = orange.shape
    centre = orange[h // 5: 4 * h // 5, w // 3: 2 * w // 3].sum()
    assert centre > 500, centre
    assert orange.sum() - centre < centre  # and mostly there, not elsewhere


@needs_browser
def test_replay_in_a_real_browser(replay, log):
    driver = start_driver()
    try:
        driver.get(replay.resolve().as_uri())
        _check_page(driver, log)
        shown = driver.execute_script("return document.getElementById('biped-pin-verdict').innerText")
        assert "verdict walks" in shown, shown
    finally:
        driver.quit()


@needs_browser
def test_live_server_in_a_real_browser(robot, log):
    before = meshcat_servers()
    backend = serve(robot, log)
    try:
        assert backend.url.startswith("http://127.0.0.1:")
        driver = start_driver()
        try:
            driver.get(backend.url)
            _check_page(driver, log)
        finally:
            driver.quit()
    finally:
        backend.close()
    eventually(lambda: meshcat_servers() == before, "the meshcat servers stopped")


def test_two_live_servers_take_different_ports(robot, log):
    before = meshcat_servers()
    with serve(robot, log) as a, serve(robot, log) as b:
        assert a.url != b.url  # the second finds the next free port
        assert meshcat_servers() == before + 2
    eventually(lambda: meshcat_servers() == before, "the meshcat servers stopped")


@needs_browser
def test_mesh_replay_of_another_robot_in_a_real_browser(tmp_path):
    pytest.importorskip("example_robot_data")
    from biped_pin import load_robot, walk

    b = load_robot("talos_legs")
    wl = walk(b, 1, plant="ideal")
    path = export_replay(b, wl, tmp_path / "talos.html")
    driver = start_driver()
    try:
        driver.get(path.resolve().as_uri())
        talos_js = """
            const root = viewer.scene_tree.find(["meshcat"]);
            const vis = root.children["robot"].children["visuals"];
            const c = viewer.animator.actions.length ? viewer.animator.actions[0].getClip() : null;
            return {parts: Object.keys(vis.children), frames: c ? c.tracks[0].times.length : 0};"""
        names = {g.name for g in b.robot.visual_model.geometryObjects}
        info = eventually(lambda: _script_once_loaded(driver, talos_js,
                                                      lambda i: i["frames"] > 0 and names <= set(i["parts"])),
                          "the Talos replay loaded")

    finally:
        driver.quit()
    assert names <= set(info["parts"])
    assert info["frames"] == int((wl.time[-1] - wl.time[0]) * 30 + 1e-9) + 1


def _listening_addresses(port: int) -> set[str]:
    """Local addresses (hex, as /proc/net/tcp* writes them) of the sockets listening on ``port``."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            rows = open(table).read().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            local, state = row.split()[1], row.split()[3]
            addr, p = local.rsplit(":", 1)
            if state == "0A" and int(p, 16) == port:
                found.add(addr)
    return found


def test_the_server_listens_on_loopback_only_and_stops():
    import os
    import re

    from biped_pin.viewer.backend import MeshcatBackend

    if not os.path.exists("/proc/net/tcp"):
        pytest.skip("no /proc/net/tcp to read the listening sockets from")
    backend = MeshcatBackend()
    port = int(re.search(r":(\d+)/", backend.url).group(1))
    try:
        assert backend.url.startswith("http://127.0.0.1:")
        # 127.0.0.1 in /proc/net/tcp's little-endian hex; nothing on 0.0.0.0 or [::].
        assert _listening_addresses(port) == {"0100007F"}
    finally:
        backend.close()
    assert _listening_addresses(port) == set()
