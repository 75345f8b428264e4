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


class PeriodWrench:
    """The soles' wrenches over one control period: :meth:`add` each MuJoCo step's force and
    CoP (:func:`sole_wrenches` of the state it steps from), then :meth:`mean`: each sole's
    mean force [N] (2, 3) and the CoP of its summed normal forces [m] (2, 3), the point
    about which the period's impulse has no horizontal moment (NaN where the sole pressed
    at no step). The QP's torques are held over the period; this is what the floor gave
    back over it.
    """

    def __init__(self) -> None:
        self.F, self.fzc, self.fz, self.n = np.zeros((2, 3)), np.zeros((2, 2)), np.zeros(2), 0

    def add(self, F: Array, cop: Array) -> None:
        """One step's forces (2, 3) [N] and CoPs (2, 3) [m]."""
        self.F += F
        for j in range(2):
            f = F[j, 2]
            if f > 0:
                self.fz[j] += f
                self.fzc[j, 0] += f * cop[j, 0]
                self.fzc[j, 1] += f * cop[j, 1]
        self.n += 1

    def mean(self) -> tuple[Array, Array]:
        """(mean force (2, 3) [N], CoP (2, 3) [m])."""
        F = self.F / self.n if self.n > 0 else np.zeros((2, 3))
        cop = np.full((2, 3), np.nan)
        for j in range(2):
            if self.fz[j] > 0:
                cop[j] = [self.fzc[j, 0] / self.fz[j], self.fzc[j, 1] / self.fz[j], 0.0]
        return F, cop


__all__ = ["PeriodWrench", "sole_wrenches"]
