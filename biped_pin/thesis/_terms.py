"""Shorthand of the thesis: s_ijk = sin(q_i + q_j + q_k), c_ijk = cos(...)."""

from __future__ import annotations

import math

from biped_pin.robot.params import THESIS_PARAMS, BipedParams


class Terms:
    """The thesis's symbols at one configuration, for transcribing its formulas.

    ``t.c("2356")`` is c_2356 = cos(q2 + q3 + q5 + q6); ``t.s("23")`` is s_23;
    parameters are attributes named as in the thesis (``t.l1``, ``t.lc2``,
    ``t.m4``, ``t.Iyy7``, ``t.g0``) plus A1, A2, A3 as defined after h(7, 7).
    """

    def __init__(self, q: list[float] | tuple[float, ...], params: BipedParams | None = None):
        self.q = [float(v) for v in q]
        sym = (THESIS_PARAMS if params is None else params).symbols()
        for name, value in sym.items():
            setattr(self, name, value)
        self.A1 = self.m1 * self.lc1 + self.m7 * self.l1
        self.A2 = self.m2 * self.lc2 + (self.m1 + self.m7) * self.l2
        self.A3 = self.m7 * self.lc7

    # Declared for type checkers; set from BipedParams.symbols().
    l0: float
    l1: float
    l2: float
    l3: float
    l4: float
    lc1: float
    lc2: float
    lc3: float
    lc7: float
    m1: float
    m2: float
    m3: float
    m4: float
    m7: float
    Iyy1: float
    Iyy2: float
    Iyy3: float
    Iyy7: float
    g0: float

    def _angle(self, idx: str) -> float:
        return sum(self.q[int(i) - 1] for i in idx)

    def s(self, idx: str) -> float:
        """Sine of the sum of the joint angles named by the digits of ``idx``."""
        return math.sin(self._angle(idx))

    def c(self, idx: str) -> float:
        """Cosine of the sum of the joint angles named by the digits of ``idx``."""
        return math.cos(self._angle(idx))
