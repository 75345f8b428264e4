"""Error bars of an identification by the delete-one-segment jackknife.

The textbook covariance sigma^2 (W^T W)^-1 assumes white residuals. A
differentiated log's are not: the noise of q, differentiated twice, is a
high-pass signal correlated over the filter's window, and the smooth regressor
averages it out far better than white noise would, so those bars were 10-50
times too wide with noise and, without noise (a bias), far too narrow
(docs/identification.md). Here the log is cut into K contiguous segments,
each differentiated on its own so that no filtered sample spans two; with
(A_k, b_k) = (Z_k^T W_k, Z_k^T y_k) the estimate solves (sum A_k) theta = sum b_k and
the delete-one estimates theta_(k) solve (A - A_k) theta = b - b_k. Their spread,

    cov = (K - 1) / K  sum_k (theta_(k) - mean)(theta_(k) - mean)^T

(Quenouille and Tukey's jackknife; for regression, Wu 1986) is the variance of
what changes between segments, the noise and whatever part of the
differentiation's bias differs between them; the 95 % interval is Student's
t with K - 1 degrees of freedom times its square root.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
SINGULAR = 1e-15  # a system whose smallest singular value is below this share of its largest


def jackknife(fit: Callable[[int | None], Array | None], K: int) -> tuple[Array | None, Array]:
    """(estimate, covariance): ``fit(None)`` on every segment, ``fit(k)`` without segment k.

    The covariance is NaN when fewer than two segments are given, or when leaving one
    out leaves a singular system (``fit`` returns None: that segment alone determines a
    parameter); the estimate is None when the whole system is singular.
    """
    est = fit(None)
    if est is None:
        return None, np.empty((0, 0))
    p = est.size
    nan = np.full((p, p), np.nan)
    if K < 2:
        return est, nan
    drops = []
    for k in range(K):
        d = fit(k)
        if d is None:
            return est, nan
        drops.append(d)
    dev = np.array(drops) - np.mean(drops, axis=0)
    return est, (K - 1) / K * dev.T @ dev


def normal_equations(A: Array, b: Array) -> Callable[[int | None], Array | None]:
    """A ``fit`` for :func:`jackknife` from the segments' normal equations A (K, p, p), b (K, p):
    (sum A_k) theta = sum b_k, and without segment k (A - A_k) theta = b - b_k.
    """
    At, bt = A.sum(axis=0), b.sum(axis=0)

    def fit(k: int | None) -> Array | None:
        M, v = (At, bt) if k is None else (At - A[k], bt - b[k])
        sv = np.linalg.svd(M, compute_uv=False)
        if not sv[-1] > SINGULAR * sv[0]:
            return None
        return np.asarray(np.linalg.solve(M, v), dtype=np.float64)

    return fit


def t_quantile(dof: int, level: float = 0.975) -> float:
    """Student's t quantile (``scipy.special.stdtrit``), NaN for dof < 1."""
    from scipy.special import stdtrit

    return float(stdtrit(dof, level)) if dof >= 1 else float("nan")


def segment_bounds(phase: NDArray[np.int64], segments: int, window: int) -> NDArray[np.int64]:
    """Segment labels (N,) cutting one log into ``segments`` runs of about equal length, each
    boundary moved onto a change of phase when one lies within ``window`` samples (a
    differentiated piece is then either at least ``window`` long or a whole phase).
    """
    n = phase.size
    changes = np.flatnonzero(np.diff(phase)) + 1
    cuts = []
    for k in range(1, segments):
        c = int(round(k * n / segments))
        near = changes[np.abs(changes - c) <= window]
        cuts.append(int(near[np.argmin(np.abs(near - c))]) if near.size else c)
    edges = np.unique(np.clip(np.array(cuts, dtype=np.int64), 1, max(n - 1, 1)))
    return np.searchsorted(edges, np.arange(n), side="right").astype(np.int64)


__all__ = ["jackknife", "normal_equations", "segment_bounds", "t_quantile"]
