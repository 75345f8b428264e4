"""biped-pin's compiled parts (the Python side: biped_pin.sim.native, biped_pin.planners.cog_plan).

- ``biped_pin_native.welded``: the welded plant's closed loop on libpinocchio; import
  pinocchio first, the extension links to the libpinocchio it loaded.
- ``biped_pin_native.cogplan``: the CoG plan's loop, pure numerics.
"""
