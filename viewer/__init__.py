"""Browser 3D playback of a walk with meshcat (Fig. 4.14). Nothing below the viewer imports it."""

from __future__ import annotations

import os
from pathlib import Path

import pinocchio as pin

from biped_pin.walk import WalkLog
from viewer.backend import MeshcatBackend, NullBackend, ViewerError, draw, write_whole
from viewer.frames import Frames, walk_frames

__all__ = ["Frames", "MeshcatBackend", "NullBackend", "ViewerError", "export_replay", "serve", "walk_frames"]

DEFAULT_FPS = 30.0  # [1/s] replay frame rate


def export_replay(robot: pin.RobotWrapper, log: WalkLog, path: str | os.PathLike[str], fps: float = DEFAULT_FPS) -> Path:
    """Write a self-contained HTML replay of ``log`` (play/pause, time slider), whole or not at all."""
    frames = walk_frames(robot, log, fps)
    with MeshcatBackend() as backend:
        draw(backend, frames, fps)
        html = backend.static_html()
    return write_whole(path, html)


def serve(robot: pin.RobotWrapper, log: WalkLog, fps: float = DEFAULT_FPS) -> MeshcatBackend:
    """Start a live meshcat server on 127.0.0.1 with the walk loaded; returns the
    backend (its ``url``; call ``close()`` or use it in a ``with`` block).
    """
    backend = MeshcatBackend()
    try:
        draw(backend, walk_frames(robot, log, fps), fps)
    except BaseException:
        backend.close()
        raise
    return backend
