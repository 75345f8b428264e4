"""biped-pin's compiled simulation loop (see biped_pin.sim.native for the Python side).

Import pinocchio first: the extension links to the libpinocchio it loaded.
"""

import pinocchio  # noqa: F401  (loads libpinocchio, which the extension links to)

from biped_pin_native._loop import PIN_VERSION, Dynamics, ground_reactions, simulate_welded

__all__ = ["PIN_VERSION", "Dynamics", "ground_reactions", "simulate_welded"]
