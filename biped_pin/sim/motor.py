"""Permanent-magnet DC motors with gearboxes, section 4.1, (4.1)-(4.14), Table 4.1.

Per joint, with the armature inductance neglected (4.6) and viscous friction:

    Jm qdd + (fm + Ka Kb / Ra) qd + tau / r^2 = Ka / (r Ra) V        (4.10)-(4.11)

so the torque delivered to the link is

    tau = r Ka / Ra (V - Kb r qd) - r^2 fm qd - r^2 Jm qdd.

Combined with the robot, (4.14): (H + r^2 Jm) qdd + C qd + (D + r^2 Df) qd + g
= r Ka / Ra V, with Df = fm + Ka Kb / Ra. The reflected rotor inertia r^2 Jm
goes into Pinocchio's ``model.armature``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidParameter

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Motor:
    """One motor and its gearbox, Table 4.1.

    Attributes:
        resistance: Ra, armature resistance [ohm].
        torque_constant: Ka [N m/A].
        back_emf_constant: Kb [V s/rad].
        rotor_inertia: Jm [kg m^2].
        friction: fm, viscous friction at the motor shaft [N m s/rad].
        gear_ratio: r, motor turns per joint turn [1].
        max_voltage: Supply limit |V| <= max_voltage [V]; None for no limit.
            Table 4.1 gives none: 24 V, the usual supply of the small brushed DC
            motors (14 mN m/A, 0.2 ohm) a 2010 university lab would fit, and of
            the lead-acid and NiMH packs of its day. At 24 V a joint gets at most
            r Ka / Ra 24 V = 168 N m at stall and turns at most 24 V / (Kb r) =
            17 rad/s unloaded (docs/contact.md measures what the walks use).
    """

    resistance: float = 0.2
    torque_constant: float = 0.014
    back_emf_constant: float = 0.014
    rotor_inertia: float = 3.35e-6
    friction: float = 1e-3
    gear_ratio: float = 100.0
    max_voltage: float | None = 24.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "max_voltage" and v is None:
                continue
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InvalidParameter(f"motor {f.name} = {v!r}, expected a finite number")
            if f.name in ("rotor_inertia", "friction") and v < 0:
                raise InvalidParameter(f"motor {f.name} = {v}, expected >= 0")
            if f.name not in ("rotor_inertia", "friction") and v <= 0:
                raise InvalidParameter(f"motor {f.name} = {v}, expected > 0")

    @property
    def damping(self) -> float:
        """Df = fm + Ka Kb / Ra of (4.12) [N m s/rad, motor side]."""
        return self.friction + self.torque_constant * self.back_emf_constant / self.resistance


THESIS_MOTOR = Motor()
"""Table 4.1."""


class MotorBank:
    """The seven motors of the robot: (4.12)'s diagonal matrices and conversions.

    Args:
        motors: One :class:`Motor` for all joints, or a sequence of seven.
    """

    def __init__(self, motors: Motor | list[Motor] | tuple[Motor, ...] = THESIS_MOTOR, nv: int = 7):
        ms = [motors] * nv if isinstance(motors, Motor) else list(motors)
        if len(ms) != nv or not all(isinstance(m, Motor) for m in ms):
            raise InvalidParameter(f"expected one Motor or {nv} Motors, got {motors!r}")
        self.motors = ms
        self.r = np.array([m.gear_ratio for m in ms])
        self.Ra = np.array([m.resistance for m in ms])
        self.Ka = np.array([m.torque_constant for m in ms])
        self.Kb = np.array([m.back_emf_constant for m in ms])
        self.Jm = np.array([m.rotor_inertia for m in ms])
        self.fm = np.array([m.friction for m in ms])
        self.v_max = np.array([np.inf if m.max_voltage is None else m.max_voltage for m in ms])

    @property
    def armature(self) -> Array:
        """Reflected rotor inertia r^2 Jm = Dn^-1 Dj of (4.14) [kg m^2]."""
        return self.r**2 * self.Jm

    @property
    def reflected_damping(self) -> Array:
        """r^2 Df = Dn^-1 Df of (4.14) [N m s/rad]: friction plus back-EMF."""
        return self.r**2 * (self.fm + self.Ka * self.Kb / self.Ra)

    @property
    def voltage_gain(self) -> Array:
        """r Ka / Ra = Dn^-1 Dk of (4.14) [N m/V]."""
        return self.r * self.Ka / self.Ra

    def with_armature(self, model: pin.Model) -> pin.Model:
        """A copy of ``model`` whose ``armature`` holds r^2 Jm."""
        m = model.copy()
        m.armature = self.armature.copy()
        return m

    def clip(self, V: ArrayLike) -> Array:
        """Voltages clipped to the supply limits [V]."""
        return np.clip(np.asarray(V, dtype=float), -self.v_max, self.v_max)

    def current(self, V: ArrayLike, qd: ArrayLike) -> Array:
        """Armature currents i_a = (V - Kb r qd) / Ra, (4.6) [A]."""
        return (np.asarray(V, dtype=float) - self.Kb * self.r * np.asarray(qd, dtype=float)) / self.Ra

    def electromagnetic_torque(self, V: ArrayLike, qd: ArrayLike) -> Array:
        """Torque at the joint side of the gearbox before motor losses, r Ka i_a [N m]."""
        return self.r * self.Ka * self.current(V, qd)

    def linear_coefficients(self) -> tuple[Array, Array]:
        """(gV, gE) with electromagnetic torque = gV V - gE qd: gV = r Ka / Ra [N m/V],
        gE = r^2 Ka Kb / Ra [N m s/rad], the back-EMF damping.
        """
        return self.r * self.Ka / self.Ra, self.r**2 * self.Ka * self.Kb / self.Ra

    def joint_torque(self, V: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """Torque delivered to the links, tau of (4.10) solved for tau [N m]."""
        qdv, qddv = np.asarray(qd, dtype=float), np.asarray(qdd, dtype=float)
        return self.electromagnetic_torque(V, qdv) - self.r**2 * self.fm * qdv - self.armature * qddv

    def voltage(self, tau: ArrayLike, qd: ArrayLike, qdd: ArrayLike | None = None) -> Array:
        """The motor inverse: voltages that deliver ``tau`` to the links [V].

        Solves (4.10) for V. With ``qdd`` (the acceleration the controller
        expects) the rotor inertia is compensated too; without it, only the
        back-EMF and the friction are, and the rotor inertia acts as a load.
        The result is not clipped (see :meth:`clip`).
        """
        tauv, qdv = np.asarray(tau, dtype=float), np.asarray(qd, dtype=float)
        friction, per_torque, back_emf = self.inverse_coefficients()
        em = tauv + friction * qdv
        if qdd is not None:
            em = em + self.armature * np.asarray(qdd, dtype=float)
        return per_torque * em + back_emf * qdv

    def inverse_coefficients(self) -> tuple[Array, Array, Array]:
        """(r^2 fm [N m s/rad], Ra / (r Ka) [V/(N m)], Kb r [V s/rad]) of :meth:`voltage`:
        V = Ra / (r Ka) (tau + r^2 fm qd + r^2 Jm qdd) + Kb r qd, (4.10) solved for V.
        The compiled loop (biped_pin.sim.native) takes them from here.
        """
        return self.r**2 * self.fm, self.Ra / (self.r * self.Ka), self.Kb * self.r


class IdealActuators(MotorBank):
    """Actuators that deliver the commanded torque exactly: no rotor inertia, no
    friction, no back-EMF. "Voltages" are then the torques themselves [N m]
    and currents are zero. For studies (and tests) of the bare model (2.60).
    """

    def __init__(self, nv: int = 7):
        super().__init__(THESIS_MOTOR, nv)
        self.Jm = np.zeros(nv)
        self.fm = np.zeros(nv)
        self.v_max = np.full(nv, np.inf)

    @property
    def reflected_damping(self) -> Array:
        return np.zeros_like(self.r)

    @property
    def voltage_gain(self) -> Array:
        return np.ones_like(self.r)

    def current(self, V: ArrayLike, qd: ArrayLike) -> Array:
        return np.zeros_like(np.asarray(V, dtype=float))

    def electromagnetic_torque(self, V: ArrayLike, qd: ArrayLike) -> Array:
        return np.asarray(V, dtype=float).copy()

    def linear_coefficients(self) -> tuple[Array, Array]:
        return np.ones_like(self.r), np.zeros_like(self.r)

    def voltage(self, tau: ArrayLike, qd: ArrayLike, qdd: ArrayLike | None = None) -> Array:
        return np.asarray(tau, dtype=float).copy()
