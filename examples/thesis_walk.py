"""The thesis robot walks four steps with computed torque; print its verdict and ZMP margins.

Judged as the thesis judges it, in the sagittal plane (3.4)-(3.5): it walks. Judged in
the sole's polygon (the default, ``Criteria()``) it tips sideways at t = 0, and its log
ends there (docs/contact.md).

Run: python examples/thesis_walk.py
"""

from biped_pin import Criteria, load_robot, walk

robot = load_robot()  # Table 2.1, in Pinocchio
log = walk(robot, 4, controller="ct", criteria=Criteria(plane="sagittal"))
sagittal, t_s, _ = log.min_margin("sagittal")
polygon, t_p, phase = log.min_margin("zmp")
print(f"{log.robot}: {log.time[-1]:.1f} s, {log.plant} plant, {log.controller}; verdict: {log.verdict_line()}")
print(f"minimum sagittal ZMP margin {sagittal * 1e3:.1f} mm at t = {t_s:.2f} s (the thesis's criterion)")
print(f"minimum margin in the sole's polygon {polygon * 1e3:.1f} mm at t = {t_p:.2f} s ({phase}): "
      "laterally the ZMP leaves the sole")
spatial = walk(robot, 4, controller="ct")
print(f"judged in the sole's polygon: {spatial.verdict_line()}; the log ends there ({spatial.time.size} sample)")
