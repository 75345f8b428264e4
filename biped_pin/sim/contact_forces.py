"""The ground's wrench on each sole from MuJoCo's contacts: force, centre of pressure, ZMP."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def sole_wrenches(model, data, feet: Sequence[set[int]]) -> tuple[Array, Array, Array]:
    """(force (2, 3) [N], CoP (2, 3) [m], ZMP (3,) [m]) on the floor z = 0, world frame.

    ``feet`` holds, right then left, the ids of each sole's contact geoms. A
    sole's CoP is the point of the floor about which its contact forces have no
    horizontal moment, p = (-M_y / F_z, M_x / F_z) with M about the origin; NaN
    where the sole does not press (F_z <= 0). The ZMP is the same point of the
    total wrench, (0, 0, 0) where the ground would have to pull (the plant then
    marks the sample lifted).
    """
    import mujoco

    force6 = np.zeros(6)
    F, M = np.zeros((2, 3)), np.zeros((2, 3))
    for c in range(data.ncon):
        con = data.contact[c]
        foot = next((j for j, ids in enumerate(feet) if con.geom1 in ids or con.geom2 in ids), None)
        if foot is None:
            continue
        mujoco.mj_contactForce(model, data, c, force6)
        f = con.frame.reshape(3, 3).T @ force6[:3]  # on geom2, world frame
        if con.geom1 in feet[foot]:
            f = -f
        F[foot] += f
        r = con.pos  # the moment about the origin, r x f (np.cross costs ten times more on 3-vectors)
        M[foot] += (r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0])
    cop = np.full((2, 3), np.nan)
    for j in range(2):
        if F[j, 2] > 0:
            cop[j] = [-M[j, 1] / F[j, 2], M[j, 0] / F[j, 2], 0.0]
    Ft, Mt = F.sum(axis=0), M.sum(axis=0)
    zmp = np.array([-Mt[1] / Ft[2], Mt[0] / Ft[2], 0.0]) if Ft[2] > 0 else np.zeros(3)
    return F, cop, zmp


__all__ = ["sole_wrenches"]
