"""Kinematics: forward, closed-form IK (2.8)-(2.38), task space rates, change of base (2.39)-(2.40), numerical IK."""
