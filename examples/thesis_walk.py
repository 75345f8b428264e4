"""The thesis robot walks four steps with computed torque; print its ZMP margins.

Run: python examples/thesis_walk.py
"""

from biped_pin import load_robot, walk

robot = load_robot()  # Table 2.1, in Pinocchio
log = walk(robot, 4, controller="ct")
sagittal, t_s, _ = log.min_margin("sagittal")
polygon, t_p, phase = log.min_margin("zmp")
print(f"{log.robot}: {log.time[-1]:.1f} s, {log.plant} plant, {log.controller}")
print(f"minimum sagittal ZMP margin {sagittal * 1e3:.1f} mm at t = {t_s:.2f} s (the thesis's criterion)")
print(f"minimum margin in the sole's polygon {polygon * 1e3:.1f} mm at t = {t_p:.2f} s ({phase}): "
      "laterally the ZMP leaves the sole")
