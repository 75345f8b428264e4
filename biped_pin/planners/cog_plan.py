"""The CoG planner of Fig. 3.8b: the pendulum regulated by observer-based state
feedback, its control u = xdd_cg bounded, from x0 to xf over one single support.

"To xf" means: the law regulates the state error about the equilibrium of
(3.22) at the target CoG position, x_e = (x_f, 0, -a1 x_f / a2, 0), so
u = -k^T (x_hat - x_e) (3.35). The thesis's xf = (0.08, 0, 0.01, 0) is that
equilibrium with phi rounded (phi_e = 0.00938 rad for Table 3.1): xf itself is
not an equilibrium, A xf = (0, 0, 0, -0.092 rad/s^2).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from biped_pin.errors import InvalidDesign
from biped_pin.planners.lipm import SpringFootPendulum

Array = NDArray[np.float64]

THESIS_X0 = (-0.08, 0.0, -0.01, 0.0)
"""Initial state of section 3.4: (x_cg [m], xd_cg [m/s], phi [rad], phid [rad/s])."""
THESIS_XF = (0.08, 0.0, 0.01, 0.0)
"""Target state of section 3.4 (see the module docstring for its reading)."""


@dataclass(frozen=True)
class CogPlan:
    """A planned CoG motion along x, sampled at ``time``.

    Attributes:
        time: Sample times [s], from 0 to the duration inclusive.
        x_cg: CoG position relative to the stance ankle [m].
        xd_cg: CoG velocity [m/s].
        xdd_cg: CoG acceleration, the control u, held over each sample [m/s^2].
        phi: Foot spring angle [rad].
        phid: Its rate [rad/s].
        reaction_torque: tau_R = -Kr phi (3.15) [N m].
        zmp: d = -tau_R / (M g) (3.16) [m].
        estimate: Observer state estimate, shape (N, 4).
        saturated: Per sample, whether |u| hit u_max.
        target: The equilibrium regulated to.
    """

    time: Array
    x_cg: Array
    xd_cg: Array
    xdd_cg: Array
    phi: Array
    phid: Array
    reaction_torque: Array
    zmp: Array
    estimate: Array
    saturated: NDArray[np.bool_]
    target: Array

    @property
    def state(self) -> Array:
        """(x_cg, xd_cg, phi, phid) per sample, shape (N, 4)."""
        return np.column_stack([self.x_cg, self.xd_cg, self.phi, self.phid])


def _rk4(f, x: Array, u: float, dt: float) -> Array:
    k1 = f(x, u)
    k2 = f(x + 0.5 * dt * k1, u)
    k3 = f(x + 0.5 * dt * k2, u)
    k4 = f(x + dt * k3, u)
    return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def _compiled_plan():
    """The extension's plan module (pure numerics, like this package), or None."""
    try:
        from biped_pin_native import cogplan
    except ImportError:
        return None
    return cogplan


@functools.lru_cache(maxsize=64)
def _zoh_exponential(aug: bytes) -> Array:
    """expm of the (9, 9) augmented matrix given as its bytes, read-only: a sweep plans the
    same pendulum, gains and period walk after walk, and the exponential is most of a plan.
    """
    E = expm(np.frombuffer(aug).reshape(9, 9))
    E.setflags(write=False)
    return E


def steps_in(duration: float, dt: float) -> int:
    """The number of steps of size dt in duration, or InvalidDesign if dt does not divide it."""
    if not (math.isfinite(duration) and duration > 0):
        raise InvalidDesign(f"duration = {duration!r} s, expected a finite number > 0")
    if not (math.isfinite(dt) and 0 < dt <= duration):
        raise InvalidDesign(f"dt = {dt!r} s, expected 0 < dt <= duration = {duration} s")
    n = round(duration / dt)
    if abs(n * dt - duration) > 1e-9 * duration:
        raise InvalidDesign(f"dt = {dt} s does not divide the duration {duration} s into whole steps")
    return int(n)


def plan_cog_x(
    pendulum: SpringFootPendulum,
    gains: ArrayLike,
    observer: ArrayLike,
    x0: ArrayLike = THESIS_X0,
    xf: ArrayLike = THESIS_XF,
    duration: float = 2.0,
    dt: float = 1e-3,
    u_max: float = 1.0,
    estimate0: ArrayLike | None = None,
    model: str = "linear",
    method: str | None = None,
    compiled: bool | None = None,
) -> CogPlan:
    """Simulate the closed loop of Fig. 3.8b and return the planned CoG motion.

    The plant and the observer (3.31) are integrated together by RK4, with u
    held over each step (a controller at 1/dt Hz); the observer sees the
    output y = tau_R and the applied, bounded u.

    Args:
        pendulum: The model.
        gains: k of (3.24), e.g. from ``state_feedback_gains``.
        observer: l of (3.31), e.g. from ``observer_gains`` with y = tau_R.
        x0: Initial state (x_cg [m], xd_cg [m/s], phi [rad], phid [rad/s]).
        xf: Target; only its CoG position x_f is used (see the module docstring).
        duration: Single-support duration [s].
        dt: Control period and integration step [s]; must divide ``duration``.
        u_max: Bound on |u| = |xdd_cg| [m/s^2] (the thesis: 1).
        estimate0: Observer's initial estimate. Default: x_cg and xd_cg known
            (forward kinematics gives them), phi and phid zero (not measured).
        model: ``"linear"`` (3.22) or ``"nonlinear"`` (3.9)-(3.10).
        method: ``"zoh"`` (the linear model's exact zero-order-hold discretisation,
            a matrix exponential: the default for ``"linear"``) or ``"rk4"`` (the
            reference, and the only one for ``"nonlinear"``). The two agree to
            RK4's truncation error (below 1e-9 m at 1 kHz).
        compiled: For ``"zoh"``: run its loop in the biped-pin-native extension (True),
            in Python (False, the reference), or compiled when installed (None).

    Raises:
        InvalidDesign: u_max <= 0, dt not dividing the duration, bad shapes.
    """
    if not (math.isfinite(u_max) and u_max > 0):
        raise InvalidDesign(f"u_max = {u_max!r} m/s^2, expected > 0")
    n = steps_in(duration, dt)
    vecs = {}
    for name, v in (("gains", gains), ("observer", observer), ("x0", x0), ("xf", xf)):
        arr = np.asarray(v, dtype=float)
        if arr.shape != (4,) or not np.all(np.isfinite(arr)):
            raise InvalidDesign(f"{name} = {v!r}: expected 4 finite numbers")
        vecs[name] = arr
    k, ell, x = vecs["gains"], vecs["observer"], vecs["x0"].copy()
    if model == "linear":
        f = pendulum.linear_derivative
    elif model == "nonlinear":
        f = pendulum.nonlinear_derivative
    else:
        raise InvalidDesign(f"model = {model!r}, expected 'linear' or 'nonlinear'")
    target = pendulum.equilibrium(float(vecs["xf"][0]))
    A, b = pendulum.state_space()
    c = pendulum.output_matrix("reaction_torque")
    xh = np.array([x[0], x[1], 0.0, 0.0]) if estimate0 is None else np.asarray(estimate0, dtype=float).copy()

    def joint_rhs(z: Array, u: float) -> Array:
        # Plant and observer (3.31) integrated together: the observer sees the
        # continuous output y = tau_R(t) = c x(t) and the held input u.
        x_, e_ = z[:4], z[4:]
        return np.concatenate([f(x_, u), A @ e_ + b * u + ell * (c @ x_ - c @ e_)])

    how = ("zoh" if model == "linear" else "rk4") if method is None else method
    if how not in ("zoh", "rk4") or (how == "zoh" and model != "linear"):
        raise InvalidDesign(f"method = {method!r}, expected 'rk4', or 'zoh' with the linear model")
    states = np.empty((n + 1, 4))
    estimates = np.empty((n + 1, 4))
    us = np.empty(n + 1)
    sat = np.zeros(n + 1, dtype=bool)
    z = np.concatenate([x, xh])
    if how == "zoh":
        # z' = F z + G u with u held over the period: z(k+1) = Phi z(k) + Gamma u(k),
        # [Phi Gamma; 0 1] = expm([F G; 0 0] dt), exact for the linear model.
        F = np.block([[A, np.zeros((4, 4))], [np.outer(ell, c), A - np.outer(ell, c)]])
        aug = np.zeros((9, 9))
        aug[:8, :8], aug[:8, 8] = F * dt, np.concatenate([b, b]) * dt
        E = _zoh_exponential(aug.tobytes())
        Phi, Gamma = E[:8, :8], E[:8, 8]
        kt = float(k @ target)
        plan = _compiled_plan() if compiled is not False else None
        if compiled and plan is None:
            raise InvalidDesign("compiled = True: the biped-pin-native extension is not installed (pip install ./native)")
        if plan is not None:
            f8 = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
            states, estimates, us, sat = plan.zoh_plan(f8(Phi), f8(Gamma), f8(k), kt, f8(z), n, float(u_max))
        for i in range(n + 1 if plan is None else 0):
            u = kt - float(k @ z[4:])  # (3.35)
            if abs(u) >= u_max:
                u, sat[i] = math.copysign(u_max, u), True
            us[i] = u
            if i == n:
                states[i], estimates[i] = z[:4], z[4:]
                break
            states[i], estimates[i] = z[:4], z[4:]
            z = Phi @ z + Gamma * u
    else:
        for i in range(n + 1):
            u = float(-k @ (z[4:] - target))  # (3.35)
            if abs(u) >= u_max:
                u, sat[i] = math.copysign(u_max, u), True
            states[i], estimates[i], us[i] = z[:4], z[4:], u
            if i == n:
                break
            z = _rk4(joint_rhs, z, u, dt)
    phi = states[:, 2]
    return CogPlan(
        time=np.arange(n + 1, dtype=np.float64) * dt,
        x_cg=states[:, 0],
        xd_cg=states[:, 1],
        xdd_cg=us,
        phi=phi,
        phid=states[:, 3],
        reaction_torque=pendulum.reaction_torque(phi),
        zmp=pendulum.zmp(phi),
        estimate=estimates,
        saturated=sat,
        target=target,
    )
