"""The printed thesis as a test oracle: section 2.5's H(q), g(q), C(q, qd).

``printed_*`` functions evaluate the entries exactly as printed (typos kept);
``corrected_*`` evaluate them with the corrections of :mod:`.errata`. Both take
``q`` [rad] (and ``qd`` [rad/s]) in the thesis's order and, optionally, the
parameters (Table 2.1 when omitted).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_pin.checks import vector
from biped_pin.robot.params import BipedParams
from biped_pin.thesis import corrected_gc, corrected_h, printed_gc, printed_h
from biped_pin.thesis._terms import Terms
from biped_pin.thesis.errata import ERRATA, Erratum, wrong_items

__all__ = [
    "ERRATA",
    "Erratum",
    "Terms",
    "corrected_christoffel",
    "corrected_coriolis_matrix",
    "corrected_gravity",
    "corrected_mass_matrix",
    "printed_christoffel",
    "printed_coriolis_matrix",
    "printed_gravity",
    "printed_mass_matrix",
    "corrected_gc",
    "corrected_h",
    "printed_gc",
    "printed_h",
    "wrong_items",
]

Array = NDArray[np.float64]


def _terms(q: ArrayLike, params: BipedParams | None) -> Terms:
    return Terms(vector(q, "q").tolist(), params)


def _matrix(entries: dict, t: Terms) -> Array:
    return np.array([[entries[(i, j)](t) for j in range(1, 8)] for i in range(1, 8)])


def printed_mass_matrix(q: ArrayLike, params: BipedParams | None = None) -> Array:
    """H(q) with every h(i, j) as printed [kg m^2] (not symmetric: the print is not)."""
    return _matrix(printed_h.ENTRIES, _terms(q, params))


def corrected_mass_matrix(q: ArrayLike, params: BipedParams | None = None) -> Array:
    """H(q) from the printed entries with the errata applied [kg m^2]."""
    return _matrix(corrected_h.ENTRIES, _terms(q, params))


def printed_gravity(q: ArrayLike, params: BipedParams | None = None) -> Array:
    """g(q) as printed [N m]."""
    return np.array(printed_gc.gravity(_terms(q, params)))


def corrected_gravity(q: ArrayLike, params: BipedParams | None = None) -> Array:
    """g(q) with the errata applied [N m]."""
    return np.array(corrected_gc.gravity(_terms(q, params)))


def printed_christoffel(q: ArrayLike, params: BipedParams | None = None) -> dict[str, float]:
    """The printed Christoffel symbols c_kji, keyed ``"kji"`` [kg m^2]."""
    return printed_gc.christoffel(_terms(q, params))


def corrected_christoffel(q: ArrayLike, params: BipedParams | None = None) -> dict[str, float]:
    """The Christoffel symbols with the errata applied, plus c_332 and c_324 [kg m^2]."""
    return corrected_gc.christoffel(_terms(q, params))


def _coriolis(symbols: dict[str, float], qd: ArrayLike) -> Array:
    qdv = vector(qd, "qd").tolist()
    entries = printed_gc.c_entries()
    return np.array([[entries[(i, j)](symbols, qdv) for j in range(1, 8)] for i in range(1, 8)])


def printed_coriolis_matrix(q: ArrayLike, qd: ArrayLike, params: BipedParams | None = None) -> Array:
    """C(q, qd) by the printed c(i, j) on the printed symbols [kg m^2/s].

    c_332 and c_324, which the print uses without defining, take their true
    values; c(5, 5) is the first printed entry labelled c(5, 6).
    """
    t = _terms(q, params)
    symbols = printed_gc.christoffel(t)
    fixed = corrected_gc.christoffel(t)
    symbols["332"], symbols["324"] = fixed["332"], fixed["324"]
    return _coriolis(symbols, qd)


def corrected_coriolis_matrix(q: ArrayLike, qd: ArrayLike, params: BipedParams | None = None) -> Array:
    """C(q, qd) by the printed c(i, j) on the corrected symbols [kg m^2/s]."""
    return _coriolis(corrected_gc.christoffel(_terms(q, params)), qd)
