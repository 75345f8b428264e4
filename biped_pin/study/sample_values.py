"""A sweep sample's values as a walk takes them: its gait and its push."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from biped_pin.errors import InvalidParameter

GAIT_KEYS = ("duration", "stride", "apex_height", "lateral_shift", "ds_duration", "first_ds", "last_ds", "step_length")
"""The sample parameters that set the gait: :class:`~biped_pin.gait.params.WalkGait`'s fields [s, m],
and ``step_length`` [m], the footprint spacing (half the stride)."""


def gait_values(sample: Mapping[str, Any]) -> dict[str, float]:
    """The sample's :class:`~biped_pin.gait.params.WalkGait` fields: ``step_length`` [m] is the
    footprint spacing, half the ``stride``.
    """
    if "step_length" in sample and "stride" in sample:
        raise InvalidParameter(f"sample {dict(sample)} sets both stride and step_length (stride = 2 step_length); "
                               "expected one")
    out = {k: float(sample[k]) for k in GAIT_KEYS if k in sample and k != "step_length"}
    if "step_length" in sample:
        out["stride"] = 2.0 * float(sample["step_length"])
    return out


def push_value(sample: Mapping[str, Any]):
    """The sample's push [T s, DURATION s, FX N, FY N, FZ N] as a plant takes it, or None."""
    from biped_pin.sim.push import check_push

    if "push" not in sample:
        return None
    v = sample["push"]
    if not (isinstance(v, (list, tuple)) and len(v) == 5
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        raise InvalidParameter(f"parameter push = {v!r}, expected [T s, DURATION s, FX N, FY N, FZ N]")
    return check_push((v[0], v[0] + v[1], tuple(v[2:])))


__all__ = ["GAIT_KEYS", "gait_values", "push_value"]
