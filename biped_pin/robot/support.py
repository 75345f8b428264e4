"""Support polygons: the real contact geometry of a sole, and the ZMP's margin in it.

A sole's support polygon is the convex hull of the points where it can touch
the floor, in the sole frame (x forward, y left, on the sole plane) [m]: the
four corners of a flat rectangular sole, or the ground contact points of a
foot's collision spheres (a sphere touches the floor below its centre only, so
its centre's (x, y), not its rim). In double support the polygon is the hull of
both soles' polygons on the floor. Hulls are scipy's (Qhull).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError

from biped_pin.errors import InvalidInput

Array = NDArray[np.float64]


def rectangle(length: float, width: float, centre: ArrayLike = (0.0, 0.0)) -> Array:
    """The corners (4, 2) of a sole ``length`` x ``width`` [m] about ``centre``, counter-clockwise."""
    c = np.asarray(centre, dtype=float)
    return c + np.array([[length / 2, width / 2], [-length / 2, width / 2],
                         [-length / 2, -width / 2], [length / 2, -width / 2]])


def convex_hull(points: ArrayLike) -> Array:
    """The convex hull's vertices of planar points (K, 2) [m], counter-clockwise.

    Raises:
        InvalidInput: Fewer than three points, non-finite ones, or all on one line.
    """
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 2 or P.shape[0] < 3 or not np.all(np.isfinite(P)):
        raise InvalidInput(f"points have shape {P.shape}, expected (K >= 3, 2) finite values [m]")
    try:
        hull = ConvexHull(P)
    except QhullError as exc:
        raise InvalidInput(f"the {len(P)} contact points span no area (collinear): no support polygon") from exc
    return P[hull.vertices]  # Qhull gives 2-D vertices counter-clockwise


def edge_normals(polygon: ArrayLike) -> tuple[Array, Array]:
    """(start points (K, 2), outward unit normals (K, 2)) of a CCW polygon's edges."""
    V = np.asarray(polygon, dtype=float)
    E = np.roll(V, -1, axis=0) - V
    n = np.column_stack([E[:, 1], -E[:, 0]])
    return V, n / np.linalg.norm(n, axis=1, keepdims=True)


def polygon_margin(points: ArrayLike, polygon: ArrayLike) -> Array:
    """Signed distance [m] from points (..., 2) to the nearest edge line of a convex
    CCW polygon: positive inside, negative outside (by the worst violated edge).
    """
    P = np.asarray(points, dtype=float)
    A, n = edge_normals(polygon)
    d = -np.einsum("...kj,kj->...k", P[..., None, :] - A, n)
    return d.min(axis=-1)


def directional_margins(points: ArrayLike, polygon: ArrayLike) -> tuple[Array, Array]:
    """(sagittal, lateral) margins [m]: the polygon's edges split by their outward
    normal, along x (heel and toe) or along y (inner and outer side), each set's
    signed distance as in :func:`polygon_margin`. For a rectangle about the
    origin these are L/2 - |x| and W/2 - |y|, the thesis's (3.4)-(3.5) and its
    lateral counterpart.
    """
    P = np.asarray(points, dtype=float)
    A, n = edge_normals(polygon)
    d = -np.einsum("...kj,kj->...k", P[..., None, :] - A, n)
    along_x = np.abs(n[:, 0]) >= np.abs(n[:, 1])
    return d[..., along_x].min(axis=-1), d[..., ~along_x].min(axis=-1)


def place(polygon: ArrayLike, placement: ArrayLike) -> Array:
    """A sole polygon (K, 2) in the sole frame mapped to the floor by the sole's
    world pose (4, 4): the corners' (x, y) in the world [m].
    """
    V = np.asarray(polygon, dtype=float)
    T = np.asarray(placement, dtype=float)
    return V @ T[:2, :2].T + T[:2, 3]


def to_sole_frame(points: ArrayLike, placement: ArrayLike) -> Array:
    """World points (..., 3) [m] in a sole's frame, their (x, y) on the sole plane."""
    T = np.asarray(placement, dtype=float)
    P = np.asarray(points, dtype=float)
    return ((P - T[:3, 3]) @ T[:3, :3])[..., :2]


__all__ = ["convex_hull", "directional_margins", "edge_normals", "place", "polygon_margin", "rectangle",
           "to_sole_frame"]
