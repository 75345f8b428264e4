"""Ground reaction, reaction torque and ZMP from the full dynamics, sections 3.1-3.2.

The stance foot is fixed. The wrench the foot transmits to the stance shin
comes from RNEA; the ground must supply it plus the foot's own weight. The
ZMP is the point of the floor (the sole plane z = 0 of the stance frame) where
the ground's horizontal moment vanishes; the foot does not rotate while it lies
inside the sole (3.4)-(3.5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.robot.params import THESIS_PARAMS, BipedParams

Array = NDArray[np.float64]


@dataclass(frozen=True)
class GroundReaction:
    """The ground's wrench on the stance foot, about the sole origin, stance frame.

    Attributes:
        force: (Fx, Fy, Fz) [N].
        moment: (Mx, My, Mz) [N m].
        zmp: (x, y) on the sole plane [m]; NaN-free: where Fz <= 0 it is set to
            the origin and ``lifted`` is True.
        lifted: True where the ground would have to pull (Fz <= 0).
    """

    force: Array
    moment: Array
    zmp: Array
    lifted: bool


def ground_reaction(model: pin.Model, data: pin.Data, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> GroundReaction:
    """Ground reaction for one state and acceleration (the links' model, no armature)."""
    pin.rnea(model, data, np.asarray(q, float), np.asarray(qd, float), np.asarray(qdd, float))
    # RNEA updates liMi but not oMi: joint 1 hangs from the base, so its placement
    # in the stance frame is liMi[1].
    f1 = data.liMi[1].act(data.f[1])  # foot on shin, in the stance frame, about its origin
    foot = model.inertias[0]
    weight = foot.mass * model.gravity.linear
    F = f1.linear - weight
    c = foot.lever
    # c x weight, written out (np.cross costs more than the whole RNEA here).
    M = f1.angular - np.array([c[1] * weight[2] - c[2] * weight[1], c[2] * weight[0] - c[0] * weight[2],
                               c[0] * weight[1] - c[1] * weight[0]])
    lifted = F[2] <= 0.0
    zmp = np.zeros(2) if lifted else np.array([-M[1] / F[2], M[0] / F[2]])
    return GroundReaction(force=np.array(F), moment=np.array(M), zmp=zmp, lifted=bool(lifted))


def sole_margin(zmp: ArrayLike, params: BipedParams | None = None) -> Array:
    """Sagittal foot-rotation margin: distance from the ZMP to the heel or toe [m];
    negative when the foot would rotate about that edge, (3.4)-(3.5).

    The sole is foot_length long, centred on the ankle. This is the thesis's
    criterion (it studies the x-z plane only).
    """
    p = THESIS_PARAMS if params is None else params
    z = np.asarray(zmp, dtype=float)
    return p.foot_length / 2 - np.abs(z[..., 0])


def lateral_margin(zmp: ArrayLike, params: BipedParams | None = None) -> Array:
    """Lateral margin: distance from the ZMP to the sole's inner or outer edge [m].

    The thesis does not check this plane. In single support its robot keeps
    the lateral ZMP 0.06 to 0.09 m from the stance ankle, off any sole narrower
    than about 0.17 m (docs/errata.md).
    """
    p = THESIS_PARAMS if params is None else params
    z = np.asarray(zmp, dtype=float)
    return p.foot_width / 2 - np.abs(z[..., 1])


@dataclass(frozen=True)
class ContactReport:
    """Whether and when the ZMP left the sole during a run."""

    inside: bool
    min_margin: float
    min_margin_time: float
    first_exit_time: float | None
    worst_excursion: float

    def __str__(self) -> str:
        if self.inside:
            return (f"ZMP inside the sole throughout; minimum margin {self.min_margin * 1e3:.1f} mm "
                    f"at t = {self.min_margin_time:.3f} s")
        return (f"ZMP leaves the sole at t = {self.first_exit_time:.3f} s, by up to {self.worst_excursion * 1e3:.1f} mm "
                f"(at t = {self.min_margin_time:.3f} s)")


def contact_report(time: ArrayLike, margin: ArrayLike, lifted: ArrayLike | None = None) -> ContactReport:
    """Summarise a margin history: a foot that lifts counts as leaving the sole."""
    t = np.asarray(time, dtype=float)
    m = np.asarray(margin, dtype=float).copy()
    if lifted is not None:
        m[np.asarray(lifted, dtype=bool)] = -np.inf
    i = int(np.argmin(m))
    out = m < 0
    return ContactReport(
        inside=not bool(out.any()),
        min_margin=float(m[i]),
        min_margin_time=float(t[i]),
        first_exit_time=float(t[int(np.argmax(out))]) if out.any() else None,
        worst_excursion=float(max(0.0, -m[i])),
    )
