"""Browser 3D playback of any robot's walk with meshcat (Fig. 4.14). Nothing below the viewer imports it.

The thesis robot (welded base, a mirrored model in left stance) is drawn part
by part from its physical poses (:mod:`biped_pin.viewer.frames`); a
floating-base robot with its own meshes through Pinocchio's MeshcatVisualizer
(:mod:`biped_pin.viewer.meshes`). Both come from the same
:class:`~biped_pin.gait.log.WalkLog`.
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import numpy as np

from biped_pin.gait.log import WalkLog
from biped_pin.viewer.backend import MeshcatBackend, NullBackend, ViewerError, draw, write_whole
from biped_pin.viewer.frames import Frames, failure_marker, walk_frames
from biped_pin.viewer.meshes import draw_meshes

__all__ = ["Frames", "MeshcatBackend", "NullBackend", "ViewerError", "export_replay", "serve", "verdict_overlay",
           "walk_frames"]

DEFAULT_FPS = 30.0  # [1/s] replay frame rate


MAX_FRAMES = 30_000
"""The most frames a replay draws (about 17 min at 30 frames/s; a 200-step thesis walk is
14,500, Talos's 24,000; 96,000 took two minutes to load)."""


def _check(robot, log: WalkLog, fps: float = DEFAULT_FPS) -> None:
    if log.robot != robot.name:
        raise ViewerError(f"the log is of robot {log.robot!r}, not {robot.name!r}")
    frames = (log.time[-1] - log.time[0]) * fps
    if not frames <= MAX_FRAMES:
        raise ViewerError(f"the log lasts {log.time[-1] - log.time[0]:.3g} s: {frames:.3g} frames at {fps:g} "
                          f"frames/s, more than a replay's {MAX_FRAMES}")


def displayable(log: WalkLog) -> WalkLog:
    """The log as the replay shows it: after a divergence each sample holds the last
    finite pose (a non-finite state cannot be drawn); the failure marker says when.
    """
    ok = np.asarray(np.isfinite(log.q).all(axis=1) & np.isfinite(log.landmarks).all(axis=(1, 2))
                    & np.isfinite(log.zmp).all(axis=1)
                    & np.isfinite(log.base_placement.reshape(log.time.size, -1)).all(axis=1), dtype=bool)
    if ok.all():
        return log
    if not ok[0]:
        raise ViewerError("the log's first sample is not finite: nothing to draw")
    last = np.maximum.accumulate(np.where(ok, np.arange(ok.size), 0))
    fields = ("q", "base_placement", "mirrored", "sole_placement", "zmp", "com", "cog_ref", "landmarks")
    return replace(log, **{f: getattr(log, f)[last] for f in fields})


def _draw(backend, robot, log: WalkLog, fps: float) -> None:
    log = displayable(log)
    if robot.base == "welded":
        draw(backend, walk_frames(robot, log, fps), fps)
        return
    steps = np.unique(log.step_index)
    prints = {tuple(np.round(log.sole_placement[np.argmax(log.step_index == s), j, :2, 3], 6)): log.sole_placement[
        np.argmax(log.step_index == s), j] for s in steps for j in range(2)}
    markers = {"com": log.com, "zmp": log.zmp}
    if not log.walks:
        markers["failure"] = failure_marker(log, np.arange(log.time.size))
    draw_meshes(backend, robot.robot, log.time, log.q, markers=markers,
                footprints=np.array(list(prints.values())), foot_size=(robot.spec.foot_length, robot.spec.foot_width),
                fps=fps)


def export_replay(robot, log: WalkLog, path: str | os.PathLike[str], fps: float = DEFAULT_FPS) -> Path:
    """Write a self-contained HTML replay of ``log`` (play/pause, time slider), whole or not at all."""
    _check(robot, log, fps)
    with MeshcatBackend() as backend:
        _draw(backend, robot, log, fps)
        html = backend.static_html()
    at = html.rfind("</body>")
    html = html[:at] + verdict_overlay(log) + html[at:] if at >= 0 else html + verdict_overlay(log)
    return write_whole(path, html)


def verdict_overlay(log: WalkLog) -> str:
    """The verdict as text over the replay: its kind, time and what failed, and what the
    magenta marker means (the time itself is the animation's, under Open Controls).
    """
    import html

    if log.walks:
        text = f"{log.robot}, {log.plant} plant, {log.controller}: verdict walks ({log.time[-1] - log.time[0]:.2f} s)"
    else:
        text = (f"{log.robot}, {log.plant} plant, {log.controller}: verdict {log.verdict_line()}. "
                f"The magenta cube marks where and when it failed; the log, and this replay, end there.")
    return ('<div id="biped-pin-verdict" style="position:fixed;left:8px;bottom:8px;max-width:60%;padding:6px 10px;'
            'background:rgba(255,255,255,0.85);color:#222;font:13px sans-serif;border-radius:4px;z-index:10">'
            f"{html.escape(text)}</div>")


def serve(robot, log: WalkLog, fps: float = DEFAULT_FPS, host: str = "127.0.0.1") -> MeshcatBackend:
    """Start a live meshcat server with the walk loaded, its page on ``host`` only
    (127.0.0.1: this machine); returns the backend (its ``url``; call ``close()``
    or use it in a ``with`` block).
    """
    _check(robot, log, fps)
    backend = MeshcatBackend(host)
    try:
        _draw(backend, robot, log, fps)
    except BaseException:
        backend.close()
        raise
    return backend
