"""A small parameter sweep on the local cores: stride against controller, one-step walks.

Run: python examples/small_sweep.py
"""

from biped_pin import expand, sweep

if __name__ == "__main__":  # the process pool re-imports this file in its workers
    samples = expand({"stride": [0.2, 0.3], "controller": ["ct", "pd"]}, {"n_steps": 1})
    table = sweep(samples, executor="serial")
    print(table[["stride", "controller", "completed", "min_zmp_margin_m", "rms_tracking_error_rad"]].to_string())
