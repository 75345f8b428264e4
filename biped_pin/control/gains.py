"""Default gains of the four controllers, chosen in one place.

The thesis found its gains "by trial and error" and prints none. biped-pin
places every joint's error dynamics at a critically damped natural frequency
omega = 100 rad/s: computed torque directly, (2.69) with Kp = omega^2,
Kv = 2 omega; the classical laws per joint with the joint's effective inertia
at the initial posture, m_i = 1 / (H^-1)_ii (H with the rotor inertias
r^2 Jm), the inertia joint i feels when the other joints are free:
Kp = omega^2 m_i, Kv = 2 omega m_i, and for the PID Ki = omega_i Kp with
omega_i = 2 rad/s, an integral that acts over the 2 s phase.

Two choices are forced by the robot's coupling (measured on the thesis step):

- Scaling by H_ii instead (the joint's inertia with the others locked) makes
  the largest eigenvalue of H^-1 diag(m) about 40, the fastest closed-loop mode
  runs near 2 omega 40, and the 1 kHz zero-order-hold loop diverges. With
  1 / (H^-1)_ii the eigenvalues of H^-1 diag(m) lie in [0.026, 2.09].
- Per mode lambda of H^-1 diag(m), the PID's cubic s^3 + lambda (2 omega s^2 +
  omega^2 s + omega_i omega^2) is stable only for omega_i < 2 omega lambda; the
  slowest mode (lambda = 0.026) bounds omega_i below 5.2 rad/s. omega_i = 10
  diverges (measured).

At omega = 30 rad/s PD without gravity compensation leaves 0.46 rad of
steady-state error at the stance knee, (2.74), which is why omega is higher.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from biped_pin.control.base import Controller
from biped_pin.control.classical import PD, PID, PDGravity
from biped_pin.control.computed_torque import ComputedTorque
from biped_pin.sim.motor import MotorBank

OMEGA = 100.0  # [rad/s] closed-loop natural frequency of every joint
OMEGA_I = 2.0  # [rad/s] PID integral rate, Ki = OMEGA_I Kp


def effective_inertia(robot: pin.RobotWrapper, motors: MotorBank | None = None) -> np.ndarray:
    """m_i = 1 / (H^-1)_ii at q0, with the rotor inertias [kg m^2]."""
    bank = MotorBank() if motors is None else motors
    H = pin.crba(robot.model, robot.model.createData(), robot.q0)
    H = np.triu(H) + np.triu(H, 1).T + np.diag(bank.armature)
    return 1.0 / np.diag(np.linalg.inv(H))


def thesis_controllers(robot: pin.RobotWrapper, motors: MotorBank | None = None,
                       omega: float = OMEGA, omega_i: float = OMEGA_I) -> dict[str, Controller]:
    """The four laws of section 2.6 with the default gains, keyed by short name
    (``"ct"``, ``"pd"``, ``"pdg"``, ``"pid"``).
    """
    m = effective_inertia(robot, motors)
    return {
        "ct": ComputedTorque(robot.model, omega**2, 2 * omega),
        "pd": PD(omega**2 * m, 2 * omega * m),
        "pdg": PDGravity(omega**2 * m, 2 * omega * m, robot.model),
        "pid": PID(omega**2 * m, 2 * omega * m, omega_i * omega**2 * m),
    }
