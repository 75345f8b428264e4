"""Simulation: motors (4.1)-(4.14), ground reaction and ZMP, the plants (welded, constrained, ideal, MuJoCo contact)."""
