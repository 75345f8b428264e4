"""Replay of any Pinocchio robot with its meshes (example-robot-data bipeds).

Pinocchio's MeshcatVisualizer loads the robot's meshes into the scene; for
each animation frame its ``display`` is pointed at meshcat's frame recorder,
so the replay holds every part's placement per frame.
"""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.viewer.backend import FOOTPRINT_RGBA, MARKER_RGBA, MeshcatBackend, write_whole

Array = NDArray[np.float64]


def export_mesh_replay(robot: pin.RobotWrapper, time: Array, q: Array, path: str | os.PathLike[str],
                       markers: dict[str, Array] | None = None, footprints: Array | None = None,
                       foot_size: tuple[float, float] = (0.2, 0.1), fps: float = 30.0) -> Path:
    """Write a self-contained HTML replay of configurations ``q`` (N, nq) at ``time`` [s].

    Args:
        robot: The robot (its visual model's meshes are drawn).
        time: Sample times [s].
        q: Configurations, one row per sample.
        path: The HTML file, written whole or not at all.
        markers: name -> (N, 3) world positions drawn as small boxes (CoM, ZMP).
        footprints: (S, 4, 4) sole placements drawn as flat boxes.
        foot_size: The footprints' (length, width) [m].
        fps: Replay frame rate [1/s].
    """
    with MeshcatBackend() as backend:
        draw_meshes(backend, robot, time, q, markers, footprints, foot_size, fps)
        html = backend.static_html()
    return write_whole(path, html)


def draw_meshes(backend: MeshcatBackend, robot: pin.RobotWrapper, time: Array, q: Array,
                markers: dict[str, Array] | None = None, footprints: Array | None = None,
                foot_size: tuple[float, float] = (0.2, 0.1), fps: float = 30.0) -> None:
    """Load the robot's meshes, markers and footprints into ``backend`` and record the animation."""
    from meshcat.animation import Animation
    from pinocchio.visualize import MeshcatVisualizer

    t = np.asarray(time, dtype=float)
    n_frames = int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
    idx = np.minimum(np.searchsorted(t, t[0] + np.arange(n_frames) / fps - 1e-12), t.size - 1)
    viz = MeshcatVisualizer(robot.model, robot.collision_model, robot.visual_model)
    with contextlib.redirect_stdout(io.StringIO()):
        viz.initViewer(viewer=backend.vis)
        viz.loadViewerModel(rootNodeName="robot")
    viz.display(q[idx[0]])
    for name in markers or {}:
        backend.set_object(f"markers/{name}", "box", (0.03, 0.03, 0.03), MARKER_RGBA.get(name, (0.9, 0.1, 0.1, 1)))
    for i, P in enumerate(np.asarray(footprints) if footprints is not None else []):
        backend.set_object(f"footprints/step_{i}", "box", (*foot_size, 0.002), FOOTPRINT_RGBA)
        backend.set_transform(f"footprints/step_{i}", P)
    anim = Animation(default_framerate=fps)
    live = viz.viewer
    try:
        for i, k in enumerate(idx):
            with anim.at_frame(backend.vis, i) as frame:
                viz.viewer = frame  # display() now records into the frame
                viz.display(q[k])
                for name, pos in (markers or {}).items():
                    T = np.eye(4)
                    T[:3, 3] = pos[k]
                    frame[f"markers/{name}"].set_transform(T)
    finally:
        viz.viewer = live
    mid = np.asarray(q)[len(q) // 2, :3] if robot.model.nq > robot.model.nv else np.zeros(3)
    backend.set_camera(target=(float(mid[0]), float(mid[1]), 0.5),
                       position=(float(mid[0]) + 0.6, float(mid[1]) - 2.4, 1.0))
    backend.vis.set_animation(anim, play=False, repetitions=1)
