"""Pole placement for the pendulum: state feedback (3.24)-(3.29) and the
Luenberger observer (3.31)-(3.34), section 3.4, by Ackermann's formula (single input:
the placement is unique, and needs no more than numpy).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidDesign
from biped_pin.planners.lipm import SpringFootPendulum, controllability_matrix, observability_matrix

Array = NDArray[np.float64]

THESIS_POLES = (-5.0, -8.0, -10.0, -15.0)
"""(3.28) [1/s]: the slowest has a time constant of 0.2 s, a tenth of the 2 s phase."""
THESIS_OBSERVER_POLES = (-10.0, -16.0, -20.0, -30.0)
"""Twice (3.28), as section 3.4 chooses for A - l c^T [1/s]."""


def _check_poles(poles: Sequence[float], what: str) -> Array:
    p = np.asarray(poles, dtype=complex)
    if p.shape != (4,):
        raise InvalidDesign(f"{what} poles {list(poles)}: expected 4 poles, got {p.size}")
    if not np.all(np.isfinite(p)):
        raise InvalidDesign(f"{what} poles {list(poles)} must be finite")
    if np.any(p.real >= 0):
        raise InvalidDesign(f"{what} poles {list(poles)}: expected all real parts < 0 (stable)")
    if len(set(np.round(p, 12))) < 4:
        raise InvalidDesign(f"{what} poles {list(poles)} repeat a pole; expected 4 distinct poles")
    if np.any(np.abs(p.imag) > 0):
        raise InvalidDesign(f"{what} poles {list(poles)}: expected real poles (the design aims at no overshoot)")
    return p.real


def _ackermann(A: Array, b: Array, poles: Array) -> Array:
    """k with eig(A - b k^T) = poles, single input: k^T = e_n^T C^-1 phi(A), C the
    controllability matrix and phi the polynomial with those roots (Ackermann).
    """
    n = A.shape[0]
    coeffs = np.real(np.poly(poles))  # phi(s) = s^n + c1 s^(n-1) + ... + cn
    phi = np.zeros_like(A)
    for c in coeffs:  # Horner: phi(A)
        phi = phi @ A + c * np.eye(n)
    e_n = np.zeros(n)
    e_n[-1] = 1.0
    return np.linalg.solve(controllability_matrix(A, b).T, e_n) @ phi


def state_feedback_gains(pendulum: SpringFootPendulum, poles: Sequence[float] = THESIS_POLES) -> Array:
    """Gains k of u = -k^T x (3.24) placing the eigenvalues of A - b k^T at ``poles``.

    Raises:
        InvalidDesign: Poles repeated, unstable or complex, or (A, b) not controllable.
    """
    p = _check_poles(poles, "state-feedback")
    A, b = pendulum.state_space()
    if np.linalg.matrix_rank(controllability_matrix(A, b)) < 4:
        raise InvalidDesign("the pendulum is not controllable from u = xdd_cg")
    return _ackermann(A, b, p)


def observer_gains(
    pendulum: SpringFootPendulum,
    poles: Sequence[float] = THESIS_OBSERVER_POLES,
    output: str = "reaction_torque",
) -> Array:
    """Gains l of the observer (3.31) placing the eigenvalues of A - l c^T at ``poles``.

    Args:
        pendulum: The model.
        poles: Observer poles [1/s].
        output: ``"reaction_torque"`` (y = tau_R, observable, (3.33)) or ``"cog"``
            (y = x_cg, not observable: raises).

    Raises:
        InvalidDesign: Bad poles, or the output does not make the state observable.
    """
    p = _check_poles(poles, "observer")
    A, _ = pendulum.state_space()
    c = pendulum.output_matrix(output)
    rank = np.linalg.matrix_rank(observability_matrix(A, c))
    if rank < 4:
        raise InvalidDesign(
            f"output {output!r} leaves the pendulum unobservable (observability rank {rank}, expected 4); "
            "use output='reaction_torque'"
        )
    return _ackermann(A.T, c, p)  # duality: eig(A - l c^T) = eig(A^T - c l^T)
