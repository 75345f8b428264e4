"""A walk's metrics, the columns of a sweep's table: measured on the log, up to its verdict."""

from __future__ import annotations

import numpy as np

METRICS = ("completed", "verdict", "verdict_time_s", "reason", "steps_completed", "min_sagittal_margin_m",
           "min_zmp_margin_m", "max_friction_needed", "max_sole_tilt_rad", "cop_at_edge_s", "peak_torque_Nm",
           "rms_torque_Nm", "peak_voltage_V", "peak_current_A", "energy_J", "rms_tracking_error_rad", "distance_m",
           "wall_time_s")
"""Every metric a row holds (``metrics=`` picks a subset). Each is measured on the walk's
log, which ends at its verdict: a failing walk's metrics are those of its samples up
to the failure. ``min_zmp_margin_m`` is ``WalkLog.zmp_margin``'s (the support polygon),
``min_sagittal_margin_m`` ``WalkLog.sagittal_margin``'s (heel and toe)."""


def walk_metrics(log, dt: float) -> dict[str, float]:
    """A walk's metrics (:data:`METRICS`) from its log, at control period ``dt`` [s].
    Samples a plant could not measure (NaN: the last one before MuJoCo warned) are left out.
    """
    err = log.tracking_error()

    def peak(x) -> float:
        x = np.abs(x[np.isfinite(x)])
        return float(x.max()) if x.size else float("nan")

    def rms(x) -> float:
        x = x[np.isfinite(x)]
        return float(np.sqrt(np.mean(x**2))) if x.size else float("nan")

    steps, travel, _ = log.covered()
    finite_mu = log.friction_needed[np.isfinite(log.friction_needed)]
    return dict(
        steps_completed=float(steps),
        min_sagittal_margin_m=float(np.min(log.sagittal_margin)),
        min_zmp_margin_m=float(np.min(log.zmp_margin)),
        max_friction_needed=float(np.max(finite_mu, initial=0.0)),
        max_sole_tilt_rad=peak(log.sole_tilt()),
        cop_at_edge_s=log.time_at_edge(),
        peak_torque_Nm=peak(log.tau), rms_torque_Nm=rms(log.tau),
        peak_voltage_V=peak(log.voltage), peak_current_A=peak(log.current),
        # Energy drawn from the supply: the integral of sum V i dt [J].
        energy_J=float(np.nansum(log.voltage * log.current) * dt) if np.isfinite(log.voltage).any() else float("nan"),
        rms_tracking_error_rad=rms(err),
        distance_m=travel,
    )


__all__ = ["METRICS", "walk_metrics"]
