"""The root of biped-pin's exception tree, and the planners' errors.

The root lives here, in the lowest layer, so that planners (which never import
biped_pin) and biped_pin share one tree: ``except BipedError`` catches both.
"""

from __future__ import annotations


class BipedError(Exception):
    """Root of every error raised on purpose by biped-pin."""


class InvalidDesign(BipedError, ValueError):
    """A controller or observer design, or a planner argument, is invalid."""


class UnreachableStep(BipedError, ValueError):
    """A gait asks for a step the legs cannot reach."""
