"""The package's exception tree.

Every error raised on purpose by biped-pin derives from :class:`BipedError` and
from the builtin exception a Python user would expect, so that both
``except BipedError`` and ``except ValueError`` work.
"""

from __future__ import annotations

__all__ = [
    "BipedError",
    "InfeasiblePlan",
    "InvalidDesign",
    "InvalidInput",
    "InvalidParameter",
    "ModelLoadError",
    "SingularConfiguration",
    "UnreachableStep",
    "UnreachableTarget",
]


class BipedError(Exception):
    """Root of every error raised on purpose by biped-pin."""


class InvalidDesign(BipedError, ValueError):
    """A controller or observer design, or a planner argument, is invalid."""


class UnreachableStep(BipedError, ValueError):
    """A gait asks for a step the legs cannot reach."""


class InvalidParameter(BipedError, ValueError):
    """A physical or design parameter breaks a rule (sign, range, consistency)."""


class InvalidInput(BipedError, ValueError):
    """An array argument has the wrong shape or holds non-finite values."""


class ModelLoadError(BipedError, ValueError):
    """A URDF is missing, malformed, or is not the thesis's seven-joint biped."""


class UnreachableTarget(BipedError, ValueError):
    """A Cartesian target lies outside the reach of a kinematic sub-chain."""


class SingularConfiguration(BipedError, ValueError):
    """A Jacobian is singular (a straight knee) where it has to be inverted."""


class InfeasiblePlan(BipedError, ValueError):
    """No motion of the planner's model keeps the ZMP inside the supports at the asked timing.

    ``cause``: what the planner found infeasible, where it could tell (``"steps"``, the
    ``"stop"`` at rest over the last support, the ``"start"`` from rest in the first
    double support; None where the solver did not finish).
    """

    def __init__(self, message: str, cause: str | None = None):
        super().__init__(message)
        self.cause = cause
