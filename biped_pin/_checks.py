"""Boundary validation of array arguments."""

from __future__ import annotations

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
