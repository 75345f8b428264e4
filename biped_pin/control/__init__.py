"""Tracking controllers of section 2.6, (2.63)-(2.76), behind one interface."""

from biped_pin.control.base import Controller, JointReference
from biped_pin.control.classical import PD, PID, PDGravity
from biped_pin.control.computed_torque import ComputedTorque
from biped_pin.control.gains import effective_inertia, thesis_controllers

__all__ = [
    "PD",
    "PID",
    "ComputedTorque",
    "Controller",
    "JointReference",
    "PDGravity",
    "effective_inertia",
    "thesis_controllers",
]
