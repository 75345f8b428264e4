"""Helpers shared by the tests: central differences, the command-line runner."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np

from biped_pin.gait.verdict import Criteria

CLI = [sys.executable, "-m", "biped_pin"]

SAGITTAL = Criteria(plane="sagittal")
"""The thesis's own criterion (3.4)-(3.5): judged in the sole's polygon the thesis robot tips
sideways at t = 0 (docs/contact.md), and its log then ends there; the tests that study the
thesis walk itself judge it as the thesis does."""


def run_cli(*args: str, timeout: float = 300, **kw) -> subprocess.CompletedProcess:
    """Run ``biped-pin ARGS`` in a fresh interpreter; stdout and stderr captured as text."""
    return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=timeout, **kw)


def eventually(condition: Callable[[], object], what: str, timeout: float = 60.0):
    """Poll ``condition`` until it returns something true, and return that; fail naming ``what``
    after ``timeout`` seconds. For states another process reaches in its own time: never a fixed sleep."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"{what}: not reached within {timeout} s")
        time.sleep(0.02)


def directional_difference(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, direction: np.ndarray,
                           h: float = 1e-6) -> np.ndarray:
    """(f(x + h d) - f(x - h d)) / 2h: the derivative of f along d, O(h^2)."""
    return (np.asarray(f(x + h * direction)) - np.asarray(f(x - h * direction))) / (2 * h)


def jacobian_by_differences(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """The Jacobian of f at x by central differences, one column (last axis) per coordinate of x."""
    return np.stack([directional_difference(f, x, e, h) for e in np.eye(len(x))], axis=-1)


def require_extension(module: object) -> None:
    """Skip the test where the biped-pin-native extension (``module``, None when it is
    missing or built for another pin) is not installed; in CI, where scripts/test builds
    it, fail instead."""
    import os

    import pytest

    if module is None:
        if os.environ.get("CI"):
            pytest.fail("the biped-pin-native extension is not installed; scripts/test builds it")
        pytest.skip("the biped-pin-native extension is not installed (pip install ./native)")
