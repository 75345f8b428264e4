"""Field checks shared by the parameter dataclasses of every layer."""

from __future__ import annotations

import math
from collections.abc import Iterable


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
