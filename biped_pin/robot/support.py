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


def hull_margins(points: ArrayLike, zmp: ArrayLike) -> tuple[Array, Array, Array]:
    """(polygon, sagittal, lateral) margins [m] of N points (N, 2) against the convex
    hulls of N point sets (N, K, 2), all at once: :func:`polygon_margin` and
    :func:`directional_margins` of each point against ``convex_hull`` of its set.

    An edge of a planar hull is a pair of the set's points with every other point on
    one side of their line; its outward normal points to the empty side. The pairs are
    tested for all sets in one pass (K (K - 1) / 2 lines), so no hull is built per
    sample. A set that spans no area (all points on one line) gives NaN.
    """
    V, Z = np.asarray(points, dtype=float), np.asarray(zmp, dtype=float)
    if V.ndim != 3 or V.shape[2] != 2 or V.shape[1] < 3 or Z.shape != (V.shape[0], 2):
        raise InvalidInput(f"points have shape {V.shape} and zmp {Z.shape}, expected (N, K >= 3, 2) and (N, 2) [m]")
    i, j = np.triu_indices(V.shape[1], 1)
    E = V[:, j] - V[:, i]  # (N, P, 2) the pairs' directions
    length = np.linalg.norm(E, axis=-1)
    normal = np.stack([E[..., 1], -E[..., 0]], axis=-1) / np.where(length > 0, length, np.inf)[..., None]
    # Signed distances of every point of the set from each pair's line, along its normal.
    d = np.einsum("npc,nqc->npq", normal, V) - np.einsum("npc,npc->np", normal, V[:, i])[..., None]
    scale = max(1.0, float(np.abs(V).max())) if V.size else 1.0
    tol = 1e-12 * scale
    left, right = (d <= tol).all(axis=-1), (d >= -tol).all(axis=-1)  # all points on one side
    edge = (length > tol) & (left | right)
    outward = np.where(right[..., None], -normal, normal)  # toward the side with no points
    dz = -(np.einsum("npc,nc->np", outward, Z) - np.einsum("npc,npc->np", outward, V[:, i]))
    along_x = np.abs(outward[..., 0]) >= np.abs(outward[..., 1])
    big = np.where(edge, dz, np.inf)
    poly = big.min(axis=-1)
    sag = np.where(along_x, big, np.inf).min(axis=-1)
    lat = np.where(~along_x, big, np.inf).min(axis=-1)
    flat = ~(edge & ~(left & right)).any(axis=-1)  # no pair with points strictly on one side: no area
    for arr in (poly, sag, lat):
        arr[flat] = np.nan
    return poly, sag, lat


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


__all__ = ["convex_hull", "directional_margins", "edge_normals", "hull_margins", "place", "polygon_margin", "rectangle",
           "to_sole_frame"]
