"""Corrected forms of the printed g(q) and Christoffel symbols that are wrong.

g in [N m], Christoffel symbols in [kg m^2]. Each correction is the printed form
with the smallest edit that makes it equal the definition (2.52) / (2.58).
"""

from __future__ import annotations

from biped_pin.thesis import printed_gc
from biped_pin.thesis._terms import Terms

# ruff: noqa: E501


def gravity(t: Terms) -> list[float]:
    """g(q) with the printed "(m2 + lc2 + ...)" of g(2) read as "(m2 lc2 + ...)"."""
    g = printed_gc.gravity(t)
    g3 = g[2]
    g2 = -(t.m2 * t.lc2 + (t.m1 + t.m2 + t.m3 + t.m4 + t.m7) * t.l2) * t.g0 * t.s("12") + g3
    g1 = -(t.m1 * t.lc1 + (t.m1 + 2 * t.m2 + t.m3 + t.m4 + t.m7) * t.l1) * t.g0 * t.s("1") + g2
    return [g1, g2, *g[2:]]


def christoffel(t: Terms) -> dict[str, float]:
    """All printed Christoffel symbols, corrected, plus c_332 and c_324, which the
    printed C(q, qd) uses but the print never defines.
    """
    k = printed_gc.christoffel(t)
    A1, A2, A3, m4, l1, l2, l4 = t.A1, t.A2, t.A3, t.m4, t.l1, t.l2, t.l4
    s, c = t.s, t.c
    Mup = t.m2 * t.lc2 + (t.m1 + t.m2 + t.m3 + t.m4 + t.m7) * l2
    swing1 = (A1 * s("2356") + A2 * s("235") + A3 * s("23567")) * l1
    # c211: the torso term is -m4 l1 l4 s23 c4, printed -m4 l2 l4 c23 s4.
    k["211"] = -Mup * l1 * s("2") + swing1 - m4 * l1 * l4 * s("23") * c("4")
    k["112"] = -k["211"]
    # c311: the torso term lacks its factor c4.
    k["311"] = (A1 * (l1 * s("2356") + l2 * s("356")) + A2 * (l1 * s("235") + l2 * s("35"))
                + A3 * (l1 * s("23567") + l2 * s("3567")) - m4 * l4 * c("4") * (l1 * s("23") + l2 * s("3")))
    # c113 = -c311: the print has +A2, +A3 and no c4.
    k["113"] = -k["311"]
    # c711 and c117: s34567 is s3567 (q4 does not move the swing foot).
    k["711"] = A3 * (l1 * s("23567") + l2 * s("3567") - l2 * s("67") - l1 * s("7"))
    k["117"] = -k["711"]
    # Used by the printed c(2, 2), c(4, 2) and c(4, 3) but not printed:
    # c332 = d h23 / d q3 (h33 does not depend on q2); c324 = c314 = m4 l4^2 s4 c4.
    k["332"] = (A1 * s("356") + A2 * s("35") + A3 * s("3567")) * l2 - m4 * l2 * l4 * c("4") * s("3")
    k["324"] = m4 * l4**2 * s("4") * c("4")
    return k
