"""The viewer's small interface, a no-op backend for tests, and meshcat's."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from pathlib import Path
from typing import Protocol

import numpy as np

from biped_pin.errors import BipedError
from biped_pin.io import write_text
from biped_pin.viewer.frames import Frames

MARKER_RGBA = {"torso_point": (0.1, 0.3, 0.9, 1.0), "com": (0.1, 0.7, 0.2, 1.0), "zmp": (0.9, 0.1, 0.1, 1.0),
               "failure": (1.0, 0.0, 1.0, 1.0)}  # magenta: the moment the verdict failed
FOOTPRINT_RGBA = (0.55, 0.55, 0.6, 0.6)


class ViewerError(BipedError, RuntimeError):
    """The viewer could not start, draw or write."""


def _rgb_int(rgba) -> int:
    r, g, b = (int(round(255 * c)) for c in rgba[:3])
    return (r << 16) + (g << 8) + b


class Backend(Protocol):
    """What a playback needs from a 3D backend."""

    def set_object(self, path: str, shape: str, size: tuple[float, ...], rgba) -> None: ...
    def set_transform(self, path: str, T: np.ndarray) -> None: ...
    def set_animation(self, frames: Frames, fps: float) -> None: ...
    def set_camera(self, target: tuple[float, float, float], position: tuple[float, float, float]) -> None: ...


class NullBackend:
    """Records the calls and draws nothing (tests that need no browser)."""

    def __init__(self) -> None:
        self.objects: dict[str, tuple] = {}
        self.transforms: dict[str, np.ndarray] = {}
        self.animation: tuple[Frames, float] | None = None

    def set_object(self, path, shape, size, rgba) -> None:
        self.objects[path] = (shape, size, rgba)

    def set_transform(self, path, T) -> None:
        self.transforms[path] = np.asarray(T)

    def set_animation(self, frames, fps) -> None:
        self.animation = (frames, fps)

    def set_camera(self, target, position) -> None:
        self.camera = (target, position)


class MeshcatBackend:
    """meshcat-python's Visualizer with its own server process on 127.0.0.1.

    The server takes the first free web port from 7000 up (meshcat's rule);
    :meth:`close` ends the server process, and so does leaving a ``with`` block.
    """

    def __init__(self, host: str = "127.0.0.1") -> None:
        try:
            import meshcat
            import meshcat.geometry as mg
            import meshcat.transformations as mt  # noqa: F401
        except ImportError as exc:  # pragma: no cover - meshcat is a dependency
            raise ViewerError(f"meshcat is not installed ({exc})") from exc
        self._mg = mg
        self._proc = subprocess.Popen([sys.executable, "-u", "-m", "biped_pin.viewer.server", "--host", host],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            zmq_line = self._proc.stdout.readline().strip() if self._proc.stdout else ""
            web_line = self._proc.stdout.readline().strip() if self._proc.stdout else ""
            if not (zmq_line.startswith("zmq_url=") and web_line.startswith("web_url=")):
                err = self._proc.stderr.read() if self._proc.poll() is not None and self._proc.stderr else ""
                raise ViewerError(f"could not start the meshcat server on {host}: "
                                  f"{(err.strip().splitlines() or ['no address printed'])[-1]}")
            self._web_url = web_line.split("=", 1)[1]
            with contextlib.redirect_stdout(io.StringIO()):
                self.vis = meshcat.Visualizer(zmq_url=zmq_line.split("=", 1)[1])
        except BaseException:
            self._stop()
            raise

    def _stop(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait(timeout=10)
        for stream in (self._proc.stdout, self._proc.stderr):
            if stream is not None:
                stream.close()

    @property
    def url(self) -> str:
        """The page's address, ``http://127.0.0.1:<port>/static/``."""
        return self._web_url

    def set_object(self, path, shape, size, rgba) -> None:
        mg = self._mg
        geom = mg.Box(list(size)) if shape == "box" else mg.Cylinder(size[1], size[0])
        mat = mg.MeshLambertMaterial(color=_rgb_int(rgba), opacity=float(rgba[3]), transparent=rgba[3] < 1.0)
        self.vis[path].set_object(geom, mat)

    def set_transform(self, path, T) -> None:
        self.vis[path].set_transform(np.asarray(T, dtype=float))

    def set_animation(self, frames: Frames, fps: float) -> None:
        from meshcat.animation import Animation

        anim = Animation(default_framerate=fps)
        for i in range(frames.time.size):
            with anim.at_frame(self.vis, i) as frame:
                for name, poses in frames.poses.items():
                    frame[f"robot/{name}"].set_transform(poses[i])
                for name, pos in frames.markers.items():
                    T = np.eye(4)
                    T[:3, 3] = pos[i]
                    frame[f"markers/{name}"].set_transform(T)
        self.vis.set_animation(anim, play=False, repetitions=1)

    def set_camera(self, target, position) -> None:
        """Aim the default camera at ``target`` from ``position`` (world, z up) [m]."""
        T = np.eye(4)
        T[:3, 3] = target
        self.vis["/Cameras/default"].set_transform(T)
        rel = np.asarray(position, dtype=float) - np.asarray(target, dtype=float)
        # The camera's "rotated" frame is three.js's y-up frame: (x, z, -y) of the world.
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [rel[0], rel[2], -rel[1]])

    def static_html(self) -> str:
        """The whole scene and animation as one self-contained HTML page."""
        return str(self.vis.static_html())

    def close(self) -> None:
        """Stop the server process (idempotent)."""
        with contextlib.suppress(Exception):
            self.vis.window.zmq_socket.close(linger=0)
        self._stop()

    def __enter__(self) -> MeshcatBackend:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def draw(backend, frames: Frames, fps: float) -> None:
    """Put the robot, the markers and the footprints in the scene, and the animation."""
    for part in frames.parts:
        backend.set_object(f"robot/{part.name}", part.shape, part.size, part.rgba)
        backend.set_transform(f"robot/{part.name}", frames.poses[part.name][0])
    for name, pos in frames.markers.items():
        size = (0.03, 0.002) if name == "zmp" else (0.022, 0.022, 0.022)
        shape = "cylinder" if name == "zmp" else "box"
        backend.set_object(f"markers/{name}", shape, size, MARKER_RGBA[name])
        T = np.eye(4)
        T[:3, 3] = pos[0]
        backend.set_transform(f"markers/{name}", T)
    for i, P in enumerate(frames.footprints):
        backend.set_object(f"footprints/step_{i}", "box", (*frames.foot_size, 0.002), FOOTPRINT_RGBA)
        backend.set_transform(f"footprints/step_{i}", P)
    mid = 0.5 * (frames.markers["torso_point"][0] + frames.markers["torso_point"][-1])
    backend.set_camera(target=(float(mid[0]), float(mid[1]), 0.4), position=(float(mid[0]) + 0.4, float(mid[1]) - 1.7, 0.8))
    backend.set_animation(frames, fps)


def write_whole(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    return write_text(path, text)
