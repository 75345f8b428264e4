"""The numerical IK providers by name: damped least squares or pink, the same tasks
(:class:`~biped_pin.kinematics.tasks.Task`) and the same answer, (q, iterations).
"""

from __future__ import annotations

from biped_pin.errors import InvalidInput
from biped_pin.kinematics.numeric import solve_numeric_ik
from biped_pin.kinematics.pink_ik import solve_pink_ik


def numeric_ik(name: str):
    """The numerical IK provider ``name``: ``"dls"`` (:func:`biped_pin.kinematics.numeric.solve_numeric_ik`,
    the default) or ``"pink"`` (:func:`biped_pin.kinematics.pink_ik.solve_pink_ik`).
    Both take (robot, tasks, q_init, tol=...) and return (q, iterations).
    """
    if name == "dls":
        return solve_numeric_ik
    if name == "pink":
        return solve_pink_ik
    raise InvalidInput(f"ik = {name!r}, expected 'dls' or 'pink'")


__all__ = ["numeric_ik"]
