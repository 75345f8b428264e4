"""A sweep's resume file: one JSON row per finished walk, each tagged with the code that computed it."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

from biped_pin.study.metrics import METRICS


def read_store(path: Path) -> dict[str, dict[str, Any]]:
    """The rows a resume file holds, by sample id: those of this code with every metric
    (a line an interruption cut, a row of other code or of other metrics is left out, and
    its sample runs again).
    """
    rows: dict[str, dict[str, Any]] = {}
    if not path.exists():
        return rows
    with open(path, encoding="utf-8", errors="replace") as fh:  # a garbled line fails to parse: it runs again
        for line in fh:
            line = line.strip()
            if not line:
                continue
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by an interruption: that sample runs again
            if not isinstance(r, dict) or not set(METRICS) <= set(r) or r.pop(CODE_KEY, None) != code_version() \
                    or not isinstance(r.get("sample_id"), str):
                continue  # a row of other code (or no row): that sample runs again
            rows[r["sample_id"]] = r
    return rows


CODE_KEY = "_code"
"""The key of a stored row's :func:`code_version` in a resume file (not a table column)."""


def trusted(row: dict[str, Any], sample: dict[str, Any]) -> bool:
    """Whether a stored row is this sample's: its parameters are the sample's (as a row
    stores them: sequences as JSON text) and each metric has its type (``completed`` a
    bool, ``verdict`` and ``reason`` text, the others numbers or missing).
    """
    if set(row) - set(sample) - set(METRICS) - {"sample_id"}:
        return False  # a parameter the sample does not set
    for k, v in sample.items():
        if row.get(k, object()) != (json.dumps(v) if isinstance(v, (list, tuple)) else v):
            return False
    for m in METRICS:
        v = row.get(m)
        if m == "completed":
            ok = isinstance(v, bool)
        elif m in ("verdict", "reason"):
            ok = v is None or isinstance(v, str) or (isinstance(v, float) and math.isnan(v))
        else:
            ok = v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))
        if not ok:
            return False
    return True


def foreign_rows(path: Path, ids: set[str]) -> int:
    """How many lines of a resume file are rows of samples not in ``ids`` (another space's)."""
    n = 0
    if not path.exists():
        return n
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(r, dict) and isinstance(r.get("sample_id"), str) and r["sample_id"] not in ids:
                n += 1
    return n


def code_version() -> str:
    """A digest of biped-pin's own Python sources: a resume file's row is reused only by
    the code that computed it (a sweep resumed after an upgrade or an edit recomputes).
    """
    global _CODE
    if _CODE is None:
        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha1()
        for p in sorted(root.rglob("*.py")):
            h.update(p.relative_to(root).as_posix().encode())
            h.update(p.read_bytes())
        _CODE = h.hexdigest()[:16]
    return _CODE


_CODE: str | None = None


def stored_line(row: dict[str, Any]) -> str:
    """The resume file's line of a finished row, tagged with :func:`code_version`."""
    return json.dumps({**row, CODE_KEY: code_version()}, default=float) + "\n"


__all__ = ["CODE_KEY", "code_version", "foreign_rows", "read_store", "stored_line", "trusted"]
