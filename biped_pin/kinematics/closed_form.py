"""Closed-form inverse kinematics of the torso point and the swing foot,
section 2.4.2, (2.8)-(2.36), vectorised over any number of targets.

Targets are in the stance-sole frame: the torso point ("CoG") (x_cg, y_cg,
z_cg) [m], the torso pitch phi_x = q1 + q2 + q3 (2.11) [rad], the swing sole
(x_p, z_p) [m] and its pitch phi_p = phi_x + q5 + q6 + q7 (2.25) [rad]. The
flat-ground case (2.37)-(2.38) is phi_x = phi_p = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidInput, UnreachableTarget
from biped_pin.robot.params import THESIS_PARAMS, BipedParams

Array = NDArray[np.float64]

BOUNDARY_TOL = 1e-9
"""A target within this distance [m] outside a chain's reach is clamped onto the boundary instead of refused."""


@dataclass(frozen=True)
class Branches:
    """Signs of the square roots of (2.9), (2.19) and (2.30).

    Attributes:
        torso: Sign of c4 (2.9); +1 keeps the torso above the pelvis.
        stance_knee: Sign of s2 (2.19); -1 bends the stance knee forwards, as (4.15) does.
        swing_knee: Sign of s6 (2.30); +1 bends the swing knee forwards, as (4.15) does.
    """

    torso: int = 1
    stance_knee: int = -1
    swing_knee: int = 1

    def __post_init__(self) -> None:
        for name in ("torso", "stance_knee", "swing_knee"):
            if getattr(self, name) not in (1, -1):
                raise InvalidInput(f"branch {name} = {getattr(self, name)!r}, expected +1 or -1")


WALKING = Branches()
"""The branches of the thesis's walking posture (4.15)."""


@dataclass(frozen=True)
class IKSolution:
    """Joint angles that place the torso point and the swing sole on their targets.

    Attributes:
        q: (q1, ..., q7) [rad], shape (7,) for one target or (N, 7) for N.
        branches: The root signs used.
        reachable: Per target, whether it is within reach (all True unless the
            solve was asked for a mask); unreachable rows of ``q`` are NaN-free
            zeros and must not be used.
    """

    q: Array
    branches: Branches
    reachable: NDArray[np.bool_] | np.bool_

    @property
    def success(self) -> bool:
        """True when every target was reachable."""
        return bool(np.all(self.reachable))


def _as_targets(value: ArrayLike, width: int, name: str) -> Array:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1 and arr.shape == (width,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != width:
        raise InvalidInput(f"{name} has shape {np.shape(value)}, expected ({width},) or (N, {width})")
    if not np.all(np.isfinite(arr)):
        raise InvalidInput(f"{name} holds non-finite values, expected finite numbers [m]")
    return arr


def _as_angles(value: ArrayLike, n: int, name: str) -> Array:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise InvalidInput(f"{name} has shape {np.shape(value)}, expected a finite scalar or ({n},) [rad]")
    return arr


def _cosine(value: Array, dist: Array, chain: str, low: float, high: float, raise_first: bool,
            ok: NDArray[np.bool_]) -> Array:
    """Clamp a cosine onto [-1, 1] where the distance asked for is within
    BOUNDARY_TOL [m] of the chain's reach [low, high]; mark or raise beyond.
    """
    bad = (dist > high + BOUNDARY_TOL) | (dist < low - BOUNDARY_TOL)
    if raise_first and np.any(bad):
        i = int(np.argmax(bad))
        raise UnreachableTarget(
            f"{chain}: target {i} asks for a distance of {float(dist[i]):.9g} m, the chain reaches "
            f"{low:.9g} m to {high:.9g} m"
        )
    ok &= ~bad
    return np.clip(value, -1.0, 1.0)


def _is_vector(v: object) -> bool:
    return isinstance(v, (tuple, list)) or (isinstance(v, np.ndarray) and v.ndim == 1)


def _lengths(p: BipedParams) -> tuple[float, float, float, float, float]:
    """(l0, ..., l4) of ``p`` [m], kept for the last parameters by identity: hashing a
    BipedParams, as a functools cache would, costs more than the closed form itself.
    """
    global _LAST_LENGTHS
    last = _LAST_LENGTHS  # one read: another thread may replace it
    if last[0] is not p:
        last = _LAST_LENGTHS = (p, (p.foot.length, p.shin.length, p.thigh.length, p.pelvis.length, p.torso.length))
    return last[1]  # type: ignore[return-value]


_LAST_LENGTHS: tuple = (None, None)


def _solve_one(cog: ArrayLike, foot: ArrayLike, phx: float, php: float, b: Branches, p: BipedParams) -> IKSolution:
    """The same closed form for one target, in plain floats (no array overhead)."""
    try:
        x, y, z = map(float, cog.tolist() if isinstance(cog, np.ndarray) else cog)  # type: ignore[union-attr,arg-type]
        xp, zp = map(float, foot.tolist() if isinstance(foot, np.ndarray) else foot)  # type: ignore[union-attr,arg-type]
        phx, php = float(phx), float(php)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"cog = {cog!r}, foot = {foot!r}: expected 3 and 2 numbers [m]") from exc
    if not math.isfinite(x + y + z + xp + zp + phx + php):  # a sum is finite iff every term is
        raise InvalidInput(f"cog = {cog!r}, foot = {foot!r} hold non-finite values, expected finite numbers")
    l0, l1, l2, l3, l4 = _lengths(p)
    tol = BOUNDARY_TOL

    def reach(dist: float, low: float, high: float, chain: str) -> None:
        if dist > high + tol or dist < low - tol:
            raise UnreachableTarget(
                f"{chain}: target 0 asks for a distance of {dist:.9g} m, the chain reaches {low:.9g} m to {high:.9g} m")

    reach(abs(l3 - y), 0.0, l4, "torso lateral")
    s4 = min(1.0, max(-1.0, (l3 - y) / l4))  # (2.8)
    c4 = b.torso * math.sqrt(1.0 - s4 * s4)  # (2.9)
    k1 = x - l4 * math.sin(phx) * c4
    k2 = z - l4 * math.cos(phx) * c4 - l0
    r = math.hypot(k1, k2)
    reach(r, abs(l1 - l2), l1 + l2, "stance leg")
    c2 = min(1.0, max(-1.0, (r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2)))  # (2.18)
    s2 = b.stance_knee * math.sqrt(1.0 - c2 * c2)  # (2.19)
    a_, b_ = l1 + l2 * c2, l2 * s2
    q1 = math.atan2(a_ * k1 - b_ * k2, a_ * k2 + b_ * k1)  # (2.23)
    q2 = math.atan2(s2, c2)
    q3 = phx - q1 - q2  # (2.24)
    k3 = l1 * math.sin(q1) + l2 * math.sin(q1 + q2) - (xp + l0 * math.sin(php))
    k4 = l0 + l1 * math.cos(q1) + l2 * math.cos(q1 + q2) - (zp + l0 * math.cos(php))
    r = math.hypot(k3, k4)
    reach(r, abs(l1 - l2), l1 + l2, "swing leg")
    c6 = min(1.0, max(-1.0, (r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2)))  # (2.29)
    s6 = b.swing_knee * math.sqrt(1.0 - c6 * c6)  # (2.30)
    a_, b_ = l2 + l1 * c6, l1 * s6
    alpha = math.atan2(a_ * k3 - b_ * k4, a_ * k4 + b_ * k3)
    q6 = math.atan2(s6, c6)
    q5 = alpha - phx  # (2.35)
    q7 = php - phx - q5 - q6  # (2.36)
    pi, turn = math.pi, 2 * math.pi
    q = [(q1 + pi) % turn - pi, (q2 + pi) % turn - pi, (q3 + pi) % turn - pi, (math.atan2(s4, c4) + pi) % turn - pi,
         (q5 + pi) % turn - pi, (q6 + pi) % turn - pi, (q7 + pi) % turn - pi]
    return IKSolution(q=np.array(q), branches=b, reachable=np.bool_(True))


def solve_ik(
    cog: ArrayLike,
    foot: ArrayLike,
    torso_pitch: ArrayLike = 0.0,
    foot_pitch: ArrayLike = 0.0,
    branches: Branches = WALKING,
    params: BipedParams | None = None,
    unreachable: str = "raise",
) -> IKSolution:
    """Closed-form IK (2.8)-(2.36) for one target or a batch of N.

    Args:
        cog: Torso point (x_cg, y_cg, z_cg) [m], shape (3,) or (N, 3).
        foot: Swing sole (x_p, z_p) [m], shape (2,) or (N, 2).
        torso_pitch: phi_x (2.11) [rad], scalar or (N,).
        foot_pitch: phi_p (2.25) [rad], scalar or (N,).
        branches: Root signs; :data:`WALKING` by default.
        params: Link lengths; Table 2.1 when omitted.
        unreachable: ``"raise"`` raises on the first target out of reach;
            ``"mask"`` returns ``reachable`` with False there instead.

    Raises:
        UnreachableTarget: A target lies out of a sub-chain's reach by more
            than 1e-9 m, naming the sub-chain, the distance and the reach.
        InvalidInput: Shapes or values are wrong.
    """
    if unreachable not in ("raise", "mask"):
        raise InvalidInput(f"unreachable = {unreachable!r}, expected 'raise' or 'mask'")
    raise_first = unreachable == "raise"
    p = THESIS_PARAMS if params is None else params
    if (raise_first and isinstance(torso_pitch, (int, float)) and isinstance(foot_pitch, (int, float))
            and _is_vector(cog) and _is_vector(foot)):
        if len(cog) != 3 or len(foot) != 2:  # type: ignore[arg-type]
            raise InvalidInput(f"cog has shape {np.shape(cog)} and foot {np.shape(foot)}, expected (3,) and (2,)")
        return _solve_one(cog, foot, torso_pitch, foot_pitch, branches, p)  # type: ignore[arg-type]
    single = np.ndim(cog) == 1
    C = _as_targets(cog, 3, "cog")
    F = _as_targets(foot, 2, "foot")
    if C.shape[0] != F.shape[0]:
        raise InvalidInput(f"cog has {C.shape[0]} targets and foot {F.shape[0]}, expected the same number")
    n = C.shape[0]
    phx = _as_angles(torso_pitch, n, "torso_pitch")
    php = _as_angles(foot_pitch, n, "foot_pitch")
    l0, l1, l2, l3, l4 = p.foot.length, p.shin.length, p.thigh.length, p.pelvis.length, p.torso.length
    ok = np.ones(n, dtype=bool)

    # q4 from the lateral position, (2.8)-(2.10).
    s4 = (l3 - C[:, 1]) / l4
    s4 = _cosine(s4, np.abs(l3 - C[:, 1]), "torso lateral", 0.0, l4, raise_first, ok)
    c4 = branches.torso * np.sqrt(1.0 - s4**2)
    q4 = np.arctan2(s4, c4)

    # Stance leg, (2.15)-(2.24): the hip from the torso point.
    k1 = C[:, 0] - l4 * np.sin(phx) * c4
    k2 = C[:, 2] - l4 * np.cos(phx) * c4 - l0
    r2 = k1**2 + k2**2
    c2 = _cosine((r2 - (l1**2 + l2**2)) / (2 * l1 * l2), np.sqrt(r2), "stance leg", abs(l1 - l2), l1 + l2, raise_first, ok)
    s2 = branches.stance_knee * np.sqrt(1.0 - c2**2)
    q2 = np.arctan2(s2, c2)
    a, b = l1 + l2 * c2, l2 * s2
    q1 = np.arctan2(a * k1 - b * k2, a * k2 + b * k1)  # (2.23)
    q3 = phx - (q1 + q2)  # (2.24)

    # Swing leg, (2.27)-(2.36): from the hip down to the sole.
    hip_x = l1 * np.sin(q1) + l2 * np.sin(q1 + q2)
    hip_z = l0 + l1 * np.cos(q1) + l2 * np.cos(q1 + q2)
    k3 = hip_x - (F[:, 0] + l0 * np.sin(php))
    k4 = hip_z - (F[:, 1] + l0 * np.cos(php))
    r6 = k3**2 + k4**2
    c6 = _cosine((r6 - (l1**2 + l2**2)) / (2 * l1 * l2), np.sqrt(r6), "swing leg", abs(l1 - l2), l1 + l2, raise_first, ok)
    s6 = branches.swing_knee * np.sqrt(1.0 - c6**2)
    q6 = np.arctan2(s6, c6)  # (2.31)
    a, b = l2 + l1 * c6, l1 * s6
    alpha = np.arctan2(a * k3 - b * k4, a * k4 + b * k3)  # after (2.34)
    q5 = alpha - phx  # (2.35)
    q7 = php - (phx + q5 + q6)  # (2.36)

    q = np.column_stack([q1, q2, q3, q4, q5, q6, q7])
    q = (q + np.pi) % (2 * np.pi) - np.pi  # wrap into [-pi, pi)
    q[~ok] = 0.0
    return IKSolution(q=q[0] if single else q, branches=branches, reachable=ok[0] if single else ok)


from biped_pin.kinematics.task_space import joint_rates, task_jacobian, task_position  # noqa: E402,F401  (re-export)
