"""The plan of the LIPM pattern generators: its samples, ZMP and DCM, the held jerk integrated.

Shared by the dense QP (:mod:`biped_pin.planners.lipm_mpc`), its sparse form
(:mod:`biped_pin.planners.lipm_sparse`) and preview control.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InfeasiblePlan, InvalidDesign
from biped_pin.planners.preview import cart_table

Array = NDArray[np.float64]
ZMP_MARGIN = 0.01  # [m] the ZMP kept this far inside every support edge
W_ZMP, W_JERK = 1.0, 1e-6  # the objective's weights [1/m^2, s^6/m^2]


@dataclass(frozen=True)
class LipmPlan:
    """CoM (n, 2) [m], its velocity (n, 2) [m/s], acceleration (n, 2) [m/s^2] and the jerk
    (n, 2) [m/s^3] held from each sample to the next, at ``time`` (n,) [s]; the CoM height
    [m] and gravity [m/s^2]. The ZMP and the DCM follow from them.
    """

    time: Array
    com: Array
    vel: Array
    acc: Array
    jerk: Array
    height: float
    g: float

    @property
    def omega(self) -> float:
        """The LIPM's natural frequency sqrt(g / z_c) [1/s]."""
        return float(np.sqrt(self.g / self.height))

    @property
    def zmp(self) -> Array:
        """The cart-table ZMP c - (z_c / g) c'' (n, 2) [m]."""
        return self.com - self.acc / self.omega**2

    @property
    def dcm(self) -> Array:
        """The divergent component of motion (capture point) c + c' / omega (n, 2) [m]."""
        return self.com + self.vel / self.omega


def halfplanes(polygon: Array) -> tuple[Array, Array]:
    """(a (K, 2), b (K,)) with a . p <= b inside the CCW convex polygon."""
    P = np.asarray(polygon, dtype=float)
    d1, d2 = P[1] - P[0], P[2] - P[1]
    if d1[0] * d2[1] - d1[1] * d2[0] < 0:  # make it counter-clockwise
        P = P[::-1]
    E = np.roll(P, -1, axis=0) - P
    a = np.column_stack([E[:, 1], -E[:, 0]])
    a /= np.linalg.norm(a, axis=1)[:, None]
    return a, np.einsum("ij,ij->i", a, P)


def integrate_jerk(t: Array, x0: Array, ux: Array, uy: Array, dt: float, height: float, g: float) -> LipmPlan:
    """The plan at the times t [s] from the state x0 (2, 3) [m, m/s, m/s^2] and the jerks ux, uy
    [m/s^3] held over each step of dt [s] (the cart-table model at height [m], gravity g [m/s^2]).
    """
    A, B, _ = cart_table(dt, height, g)
    X = np.zeros((2, t.size, 3))
    X[:, 0] = x0
    for k in range(t.size - 1):
        X[0, k + 1] = A @ X[0, k] + B[:, 0] * ux[k]
        X[1, k + 1] = A @ X[1, k] + B[:, 0] * uy[k]
    jerk = np.column_stack([ux, uy])
    jerk = np.vstack([jerk, jerk[-1:]])  # the last sample holds the last period's jerk
    return LipmPlan(t, X[:, :, 0].T, X[:, :, 1].T, X[:, :, 2].T, jerk, height, g)


def qp_grid(supports, height: float, dt: float, g: float, margin: float,
            start: Array | None = None) -> tuple[int, Array]:
    """(N, the QP's N + 1 sample times [s]) over the supports, the arguments checked
    (``start``, the CoM's starting position (2,) [m], too when given).
    """
    values = np.array([height, dt, g, margin], dtype=float)
    if not (np.all(np.isfinite(values)) and height > 0 and dt > 0 and g > 0 and margin >= 0):
        raise InvalidDesign(f"height {height} m, dt {dt} s, g {g}, margin {margin} m: expected finite and > 0 "
                            "(margin >= 0)")
    if len(supports) == 0:
        raise InvalidDesign("no supports to plan over: expected the walk's supports (footsteps.timeline)")
    for i, sp in enumerate(supports):
        if not all(np.all(np.isfinite(np.asarray(x, dtype=float))) for x in (sp.polygon, sp.zmp_from, sp.zmp_to)):
            raise InvalidDesign(f"support {i} ({sp.phase}, {sp.start:g}-{sp.end:g} s) has a non-finite polygon or "
                                "ZMP reference [m]: expected finite coordinates")
    if start is not None and not (np.shape(start) == (2,) and np.all(np.isfinite(np.asarray(start, float)))):
        raise InvalidDesign(f"start = {start!r}: expected the CoM's finite starting position (x, y) [m]")
    N = int(round(supports[-1].end / dt))
    if N < 1:
        raise InvalidDesign(f"dt = {dt} s: expected at most the walk's {supports[-1].end:g} s")
    return N, np.arange(N + 1, dtype=float) * dt


def zmp_sites(supports, t: Array, dt: float):
    """Where the QP holds the ZMP in a support: (kind, sample indices k, half-planes a (K, 2),
    b (K,)) per support and kind. ``"node"``: the ZMP at t_{k+1}, each node in the support it
    lies in and a node on a boundary in the ending one too (the ZMP is continuous);
    ``"mid"``: the midpoint of step k (the ZMP is cubic within a step).
    """
    ends = [sp.end for sp in supports]
    for times, kind, shift in ((t[1:], "node", 0.0), (t[1:], "node", -1e-9), (t[:-1] + dt / 2, "mid", 0.0)):
        which = np.searchsorted(ends, times + shift, side="right").clip(0, len(supports) - 1)
        for i, sp in enumerate(supports):
            ks = np.flatnonzero(which == i)
            if ks.size:
                yield (kind, ks, *halfplanes(sp.polygon))


START_EXTRA = 2.0
"""[s] How much longer a first double support the planner tries before it blames the start."""


def infeasible(supports, margin: float, height: float, cause: str = "steps") -> InfeasiblePlan:
    """The error of a request no CoM motion meets, with its ``cause`` (what the caller
    found by solving variants): ``"steps"`` (the longest transfer and its timing), the
    ``"stop"`` (the steps have a plan ending with the DCM held in the last support, not
    at rest), the ``"start"`` (with the first double support :data:`START_EXTRA` longer
    the plan exists) or ``"start and stop"`` (then only the stop fails).
    """
    lengths = [np.linalg.norm(b.zmp_to - b.zmp_from) for b in supports if b.phase == "ds"]
    ss = next((s.end - s.start for s in supports if s.phase != "ds"), 0.0)
    first, last = supports[0].end - supports[0].start, supports[-1].end - supports[-1].start
    head = f"no CoM motion keeps the ZMP {margin * 1e3:.0f} mm inside the supports"
    if cause == "stop":
        return InfeasiblePlan(f"{head} and ends at rest: the steps alone are feasible, the last support "
                              f"({last:.2f} s) is too short to stop the CoM over it at a {height:.3f} m CoM height "
                              "(a longer last double support, or slower or shorter last steps)", cause)
    if cause in ("start", "start and stop"):
        also = "" if cause == "start" else f", and the last support ({last:.2f} s) too short to stop it over"
        return InfeasiblePlan(f"{head} from rest: the first double support ({first:.2f} s) is too short to bring the "
                              f"CoM over the first stance sole at a {height:.3f} m CoM height{also} (with the "
                              f"first {START_EXTRA:g} s longer the steps have a plan)", cause)
    ds = [b for b in supports if b.phase == "ds"]
    k = int(np.argmax(lengths)) if lengths else -1
    within = f" in a {ds[k].end - ds[k].start:.2f} s double support" if k >= 0 else ""
    return InfeasiblePlan(f"{head}: the longest transfer is {max(lengths, default=0.0):.3f} m{within} with "
                          f"{ss:.2f} s single supports at a {height:.3f} m CoM height (shorter steps, longer double "
                          "supports, slower steps or a lower margin)", cause)


def longer_start(supports, extra: float = START_EXTRA) -> list:
    """The supports with the first one ``extra`` [s] longer and every later one as much later."""
    out = [replace(supports[0], end=supports[0].end + extra)]
    return out + [replace(s, start=s.start + extra, end=s.end + extra) for s in supports[1:]]


def resample(plan: LipmPlan, time: Array) -> LipmPlan:
    """The plan at other times [s] (within its span): the held jerk integrated exactly."""
    tt = np.clip(np.asarray(time, dtype=float), plan.time[0], plan.time[-1])
    k = np.clip(np.searchsorted(plan.time, tt + 1e-12, side="right") - 1, 0, plan.time.size - 1)
    tau = (tt - plan.time[k])[:, None]
    c0, v0, a0, j = plan.com[k], plan.vel[k], plan.acc[k], plan.jerk[k]
    com = c0 + v0 * tau + a0 * tau**2 / 2 + j * tau**3 / 6
    vel = v0 + a0 * tau + j * tau**2 / 2
    return LipmPlan(tt, com, vel, a0 + j * tau, j, plan.height, plan.g)


__all__ = ["START_EXTRA", "W_JERK", "W_ZMP", "ZMP_MARGIN", "LipmPlan", "halfplanes", "infeasible", "integrate_jerk",
           "longer_start", "qp_grid",
           "resample", "zmp_sites"]
