"""World poses of the robot's drawn parts and the markers, frame by frame.

Pure geometry from a :class:`~biped_pin.gait.engine.WalkLog`: no meshcat here, so the
frames are testable without a browser.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.gait.log import WalkLog
from biped_pin.kinematics.change_of_base import Stance

Array = NDArray[np.float64]
_CYLINDER_TO_Y = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])  # R_x(pi/2)


def physical_name(geometry_name: str, stance_leg: str) -> str:
    """The physical part a model geometry draws: ``stance_shin_0`` is
    ``right_shin_0`` with the right leg in support, ``left_shin_0`` otherwise.
    """
    far = "left" if stance_leg == "right" else "right"
    if geometry_name.startswith("stance_"):
        return f"{stance_leg}_{geometry_name[len('stance_'):]}"
    if geometry_name.startswith("swing_"):
        return f"{far}_{geometry_name[len('swing_'):]}"
    return geometry_name


@dataclass(frozen=True)
class Part:
    """One drawn part: its shape and colour."""

    name: str
    shape: str  # "box" or "cylinder"
    size: tuple[float, ...]  # box (x, y, z) or cylinder (radius, length) [m]
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class Frames:
    """Everything a replay needs.

    Attributes:
        time: Frame times [s], (F,).
        parts: The drawn parts.
        poses: part name -> (F, 4, 4) world transforms (meshcat's cylinder axis is y).
        markers: marker name -> (F, 3) world positions: torso point, CoM, ZMP.
        footprints: (S, 4, 4) world poses of every stance sole.
        foot_size: The sole's (length, width) [m], for drawing the footprints.
    """

    time: Array
    parts: list[Part]
    poses: dict[str, Array]
    markers: dict[str, Array]
    footprints: Array
    foot_size: tuple[float, float]


def failure_marker(log: WalkLog, idx: NDArray[np.int64]) -> Array:
    """The failing moment marked: from the verdict's time on, a marker over the ZMP
    at that moment, 0.3 m up; before it, out of sight below the floor [m], (F, 3).
    """
    k = int(np.searchsorted(log.time, log.verdict_time - 1e-12))
    k = min(k, log.time.size - 1)
    at = log.zmp[k] + np.array([0.0, 0.0, 0.3])
    out = np.tile(np.array([0.0, 0.0, -10.0]), (len(idx), 1))
    out[log.time[idx] >= log.time[k]] = at
    return out


def walk_frames(robot: pin.RobotWrapper, log: WalkLog, fps: float = 30.0) -> Frames:
    """Sample a walk at ``fps`` frames per second [1/s] and compute every pose."""
    t = log.time
    n_frames = int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
    times = t[0] + np.arange(n_frames) / fps
    idx = np.minimum(np.searchsorted(t, times - 1e-12), t.size - 1)
    gm = robot.visual_model
    gdata = pin.GeometryData(gm)
    data = robot.model.createData()
    parts: dict[str, Part] = {}
    poses: dict[str, list[Array]] = {}
    for k in idx:
        stance = Stance(pin.SE3(log.base_placement[k]), "left" if log.mirrored[k] else "right")
        pin.updateGeometryPlacements(robot.model, data, gm, gdata, log.q[k])
        for g, oMg in zip(gm.geometryObjects, gdata.oMg):
            name = physical_name(g.name, stance.leg)
            T = np.eye(4)
            T[:3, :3] = stance.rotation_to_world(oMg.rotation)
            T[:3, 3] = stance.to_world(oMg.translation)
            geo = g.geometry
            size: tuple[float, ...]
            if type(geo).__name__ == "Cylinder":
                T = T @ _CYLINDER_TO_Y
                shape, size = "cylinder", (float(geo.radius), 2.0 * float(geo.halfLength))
            else:
                shape, size = "box", tuple(float(v) for v in 2.0 * np.asarray(geo.halfSide))
            r, gg, b, a = (float(c) for c in g.meshColor)
            parts.setdefault(name, Part(name, shape, size, (r, gg, b, a)))
            poses.setdefault(name, []).append(T)
    steps = np.unique(log.step_index)
    foot = np.array([log.base_placement[np.argmax(log.step_index == s)] for s in steps])
    markers = {
        "torso_point": log.landmark("torso_point")[idx],
        "com": log.com[idx],
        "zmp": log.zmp[idx],
    }
    if not log.walks:
        markers["failure"] = failure_marker(log, idx)
    from biped_pin.robot.params import THESIS_PARAMS

    p = getattr(robot, "params", None) or THESIS_PARAMS
    return Frames(time=times - t[0], parts=list(parts.values()), poses={k: np.array(v) for k, v in poses.items()},
                  markers=markers, footprints=foot, foot_size=(p.foot_length, p.foot_width))
