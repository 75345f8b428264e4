"""Velocities and accelerations of sampled motions, on the configuration space."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

Array = NDArray[np.float64]


def motion_rates(model: pin.Model, Q: Array, dt: float) -> tuple[Array, Array]:
    """Velocities and accelerations of sampled configurations Q (N, nq) at period dt [s],
    by central differences on the configuration space (``pinocchio.difference``); zero at both ends.
    """
    N = len(Q)
    V = np.zeros((N, model.nv))
    A = np.zeros((N, model.nv))
    for i in range(1, N - 1):
        back, ahead = pin.difference(model, Q[i - 1], Q[i]), pin.difference(model, Q[i], Q[i + 1])
        V[i] = (back + ahead) / (2 * dt)
        A[i] = (ahead - back) / dt**2
    return V, A


__all__ = ["motion_rates"]
