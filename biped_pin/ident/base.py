"""The base parameters: the combinations of theta that the joint torques determine.

Many columns of the regressor are zero (a parameter no joint torque feels) or
combinations of others (a body's parameters that only act together with its
parent's). The base parameters theta_b = theta_I + K theta_D keep a maximal
independent set I of columns and fold the dependent ones D into them, so that
Y theta = Y_I theta_b for every motion. I is chosen greedily in a fixed column
order (a column joins I when its distance from the span of those before it is
more than ``tol`` of its own norm), not by the pivots of a floating-point QR:
the same set on every machine, whatever its BLAS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biped_pin.errors import InvalidInput
from biped_pin.ident.regressor import parameter_names, stacked

Array = NDArray[np.float64]
RANK_TOLERANCE = 1e-8
"""A column is independent when its residual off the span of the kept ones exceeds
this fraction of its norm (the dependent ones leave 1e-14 or less, the
independent ones 1e-3 or more, on random states of the thesis robot)."""


@dataclass(frozen=True)
class BaseParameters:
    """theta_b = theta[independent] + K theta[dependent].

    Attributes:
        independent: Indices into theta of the kept columns (r,).
        dependent: Indices of the folded ones (p - r,), the zero columns among them.
        K: (r, p - r) [m or m^2 or 1, by the units of the two parameters].
        names: Pinocchio's names of theta (p,).
        tolerance: The rank tolerance used.
    """

    independent: NDArray[np.int64]
    dependent: NDArray[np.int64]
    K: Array
    names: tuple[str, ...]
    tolerance: float

    @property
    def rank(self) -> int:
        """The number of base parameters."""
        return int(self.independent.size)

    def of(self, theta: ArrayLike) -> Array:
        """theta_b of a full parameter vector."""
        th = np.asarray(theta, dtype=float)
        return th[self.independent] + self.K @ th[self.dependent]

    def matrix(self) -> Array:
        """B with theta_b = B theta, (r, p)."""
        B = np.zeros((self.rank, len(self.names)))
        B[np.arange(self.rank), self.independent] = 1.0
        B[:, self.dependent] = self.K
        return B

    def columns(self, W: Array) -> Array:
        """The base regressor Y_I of a (stacked) full regressor."""
        return W[:, self.independent]

    def expressions(self, digits: int = 4) -> list[str]:
        """Each base parameter as its combination of Pinocchio's parameters."""
        out = []
        for i, j in enumerate(self.independent):
            terms = [self.names[j]]
            for k, d in enumerate(self.dependent):
                c = self.K[i, k]
                if abs(c) > 1e-10:
                    terms.append(f"{'+' if c > 0 else '-'} {abs(c):.{digits}g} {self.names[d]}")
            out.append(" ".join(terms))
        return out


def independent_columns(W: Array, tol: float = RANK_TOLERANCE) -> NDArray[np.int64]:
    """The greedy independent set of W's columns, in column order (see the module docstring)."""
    basis = np.zeros((W.shape[0], 0))
    keep = []
    scale = np.linalg.norm(W, axis=0)
    top = scale.max() if scale.size else 0.0
    for j in range(W.shape[1]):
        c = W[:, j]
        if scale[j] <= tol * top:
            continue  # a zero column: no torque feels this parameter
        r = c - basis @ (basis.T @ c)
        r = r - basis @ (basis.T @ r)  # twice: Gram-Schmidt loses orthogonality once
        if np.linalg.norm(r) > tol * scale[j]:
            basis = np.column_stack([basis, r / np.linalg.norm(r)])
            keep.append(j)
    return np.array(keep, dtype=np.int64)


def motor_columns(QD: Array, QDD: Array) -> Array:
    """The columns of the motors' unknowns, stacked like :func:`stacked`: per joint j, the
    reflected rotor inertia r^2 Jm (its column qdd_j) and the viscous friction r^2 fm
    (qd_j), (N nv, 2 nv).
    """
    n, nv = QD.shape
    out = np.zeros((n, nv, 2 * nv))
    idx = np.arange(nv)
    out[:, idx, idx] = QDD
    out[:, idx, nv + idx] = QD
    return out.reshape(n * nv, 2 * nv)


def motor_names(model: pin.Model) -> list[str]:
    """Names of the motor unknowns of :func:`motor_columns`."""
    return ([f"{model.names[j]}.armature" for j in range(1, model.njoints)]
            + [f"{model.names[j]}.viscous" for j in range(1, model.njoints)])


def base_parameters(model: pin.Model, samples: int = 200, seed: int = 0, tol: float = RANK_TOLERANCE,
                    motors: bool = False) -> BaseParameters:
    """The base parameters of ``model`` from its regressor at ``samples`` random states.

    Args:
        model: A Pinocchio model (fixed base).
        samples: Random (q, qd, qdd) drawn uniformly in [-pi, pi] (rad, rad/s, rad/s^2).
        seed: The random generator's seed.
        tol: The rank tolerance (:data:`RANK_TOLERANCE`).
        motors: Append the motors' unknowns (:func:`motor_columns`) after theta; a
            joint's rotor inertia that acts only as its link's inertia does folds into it.
    """
    if samples < 1:
        raise InvalidInput(f"samples = {samples}, expected at least 1")
    rng = np.random.default_rng(seed)
    n = model.nv
    Q, QD, QDD = (rng.uniform(-np.pi, np.pi, (samples, n)) for _ in range(3))
    W = stacked(model, Q, QD, QDD)
    names = parameter_names(model)
    if motors:
        W = np.hstack([W, motor_columns(QD, QDD)])
        names = names + motor_names(model)
    ind = independent_columns(W, tol)
    dep = np.setdiff1d(np.arange(W.shape[1]), ind)
    K = np.asarray(np.linalg.lstsq(W[:, ind], W[:, dep], rcond=None)[0] if dep.size else np.zeros((ind.size, 0)),
                   dtype=np.float64)
    K[np.abs(K) < 1e-12] = 0.0
    return BaseParameters(ind, dep, K, tuple(names), tol)


__all__ = ["RANK_TOLERANCE", "BaseParameters", "base_parameters", "independent_columns", "motor_columns", "motor_names"]
