"""Loaders of example-robot-data's bipeds, and the contact points of sphere feet."""

from __future__ import annotations

import contextlib
import io
from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from biped_pin.errors import ModelLoadError

Array = NDArray[np.float64]


def erd_loader(name: str) -> Callable[[], pin.RobotWrapper]:
    """A loader of example-robot-data's robot ``name`` (its start-up chatter silenced)."""

    def load() -> pin.RobotWrapper:
        try:
            import example_robot_data
        except ImportError as exc:
            raise ModelLoadError("example-robot-data-loaders is not installed (pip install 'biped-pin[robots]')") from exc
        with contextlib.redirect_stdout(io.StringIO()):
            return example_robot_data.load(name)

    return load


def foot_spheres(robot: pin.RobotWrapper, parent_frame: int) -> tuple[Array, float]:
    """Centres (K, 3) in the parent frame and the largest radius [m] of the collision
    spheres attached to a foot frame.
    """
    spheres = [o for o in robot.collision_model.geometryObjects
               if o.parentFrame == parent_frame and type(o.geometry).__name__ == "Sphere"]
    if not spheres:
        raise ModelLoadError(f"no contact spheres under frame {robot.model.frames[parent_frame].name!r} to place a sole")
    return np.array([o.placement.translation for o in spheres]), max(float(o.geometry.radius) for o in spheres)


def sphere_contact_points(robot: pin.RobotWrapper, sole_frame: str, q: Array, tol: float = 1e-3) -> Array:
    """The floor contact points (x, y) in the sole frame [m] of the collision spheres
    of the foot that carries ``sole_frame``, at configuration ``q``: the point below
    each sphere's centre, for the spheres whose lowest point lies on the sole plane
    (within ``tol`` [m]); a sphere touches the floor there only.
    """
    m = robot.model
    fid = m.getFrameId(sole_frame)
    parent = m.frames[fid].parentFrame
    data, gdata = m.createData(), pin.GeometryData(robot.collision_model)
    pin.framesForwardKinematics(m, data, q)
    pin.updateGeometryPlacements(m, data, robot.collision_model, gdata)
    sole = data.oMf[fid]
    pts = []
    for k, o in enumerate(robot.collision_model.geometryObjects):
        if o.parentFrame == parent and type(o.geometry).__name__ == "Sphere":
            c = sole.actInv(gdata.oMg[k].translation)
            if abs(c[2] - float(o.geometry.radius)) <= tol:
                pts.append(c[:2])
    if len(pts) < 3:
        raise ModelLoadError(f"{sole_frame}: {len(pts)} collision spheres rest on the sole plane, expected >= 3")
    return np.array(pts)


def g1_with_soles() -> pin.RobotWrapper:
    """G1 with sole frames added under its ankle-roll links, at the plane of the
    lowest of the four contact spheres its collision model puts there.
    """
    robot = erd_loader("g1")()
    m = robot.model
    for side in ("left", "right"):
        parent = m.getFrameId(f"{side}_ankle_roll_link")
        pts, radius = foot_spheres(robot, parent)
        centre = np.array([pts[:, 0].mean(), pts[:, 1].mean(), pts[:, 2].min() - radius])
        f = m.frames[parent]
        placement = f.placement * pin.SE3(np.eye(3), centre)
        m.addFrame(pin.Frame(f"{side}_sole", f.parentJoint, parent, placement, pin.FrameType.OP_FRAME))
    robot.data = m.createData()
    robot.visual_data = pin.GeometryData(robot.visual_model)
    robot.collision_data = pin.GeometryData(robot.collision_model)
    return robot


__all__ = ["erd_loader", "foot_spheres", "g1_with_soles", "sphere_contact_points"]
