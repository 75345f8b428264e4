"""Talos's legs walk four steps through the same engine, at their own pace on MuJoCo's
floor: the ZMP-constrained LIPM plan, numerical IK, and the torque-limited whole-body QP
with DCM balance feedback (a floating robot's default law; docs/control.md).

Run: python examples/talos_walk.py  (needs the robots extra: example-robot-data)
"""

from biped_pin import load_robot, walk

talos = load_robot("talos_legs")
log = walk(talos, 4)
steps, distance, duration = log.covered()
margin, t, phase = log.min_margin()
print(f"{log.robot}: {log.controller}, {log.plant} plant; {steps} steps, {distance:.2f} m in {duration:.1f} s")
print(f"minimum ZMP margin in the support polygon {margin * 1e3:.1f} mm at t = {t:.2f} s ({phase})")
print(f"verdict: {log.verdict_line()}")
