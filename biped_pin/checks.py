"""Boundary validation: array arguments and the fields of parameter dataclasses."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidInput


def vector(value: ArrayLike, name: str, size: int = 7) -> NDArray[np.float64]:
    """Return ``value`` as a finite float vector of length ``size``, or raise."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name} = {value!r} is not numeric, expected {size} numbers") from exc
    if arr.shape != (size,):
        raise InvalidInput(f"{name} has shape {arr.shape}, expected ({size},)")
    if not np.all(np.isfinite(arr)):
        raise InvalidInput(f"{name} = {arr.tolist()} holds non-finite values, expected finite numbers")
    return arr


def check_fields(obj: object, names: Iterable[str], what: str, error: type[Exception], positive: bool = True) -> None:
    """Raise ``error`` naming the first field of ``obj`` that is not a finite number
    (and, with ``positive``, not > 0).
    """
    for name in names:
        v = getattr(obj, name)
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and (not positive or v > 0)
        if not ok:
            rule = "a finite number > 0" if positive else "a finite number"
            raise error(f"{what} {name} = {v!r}, expected {rule}")
