"""biped-pin's compiled parts (the Python side: biped_pin.sim.native, biped_pin.planners.cog_plan,
biped_pin.sim.native_constrained, biped_pin.sim.native_contact, biped_pin.sim.native_planar).

- ``biped_pin_native.welded``: the welded plant's closed loop on libpinocchio; import
  pinocchio first, the extension links to the libpinocchio it loaded.
- ``biped_pin_native.cogplan``: the CoG plan's loop, pure numerics.
- ``biped_pin_native.constrained``: the floating robots' constrained plant.
- ``biped_pin_native.contact3d`` and ``contactplanar``: the MuJoCo contact plants (the
  floating robots' under the whole-body QP, the thesis robot's under its four laws); import
  mujoco first, they link to the libmujoco it loaded.
"""
