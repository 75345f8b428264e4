"""Talos's legs walk two steps through the same engine: plan, numerical IK,
constrained floating-base dynamics with contact-consistent computed torque.

Run: python examples/talos_walk.py  (needs the robots extra: example-robot-data)
"""

from biped_pin import load_robot, walk

talos = load_robot("talos_legs")
log = walk(talos, 2)
margin, t, phase = log.min_margin()
print(f"{log.robot}: {log.time[-1]:.1f} s in the {log.plant} plant; worst tracking error "
      f"{abs(log.tracking_error()).max():.1e} rad")
print(f"minimum ZMP margin in the support polygon {margin * 1e3:.1f} mm at t = {t:.2f} s ({phase})")
