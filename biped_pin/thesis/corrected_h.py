"""Corrected forms of the printed entries of H(q) that are wrong.

Each is the printed entry with the smallest edit that makes it the true entry
(derived from (2.62) link by link; the tests check each against Pinocchio's
CRBA and against the symbolic definition). The edit is named in the docstring
and in :data:`biped_pin.thesis.errata.ERRATA` [kg m^2].
"""

from __future__ import annotations

from collections.abc import Callable

from biped_pin.thesis import printed_h
from biped_pin.thesis._terms import Terms

# ruff: noqa: E501


def _swing_about_hip(t: Terms) -> float:
    # Links 5, 6, 7 about the hip: the true h(5, 5).
    return (t.Iyy1 + t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m2 * t.lc2**2 + t.m7 * t.lc7**2
            + (t.m1 + t.m7) * t.l2**2 + t.m7 * t.l1**2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")))


def h12(t: Terms) -> float:
    """Printed h(1,2) + Iyy3 + m2 lc2^2 + A3 (l2 c67 - l2 c3567): the pelvis inertia,
    the swing thigh's m2 lc2^2 and the second halves of 2 A3 l2 c67 and -2 A3 l2 c3567
    are missing.
    """
    return (t.Iyy1 + 2 * t.Iyy2 + t.Iyy3 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * (t.l1**2 + t.lc7**2) + 2 * t.m2 * t.lc2**2
            + (2 * t.m1 + t.m2 + t.m3 + t.m4 + 2 * t.m7) * t.l2**2
            + (t.m2 * t.lc2 + (t.m1 + t.m2 + t.m3 + t.m4 + t.m7) * t.l2) * t.l1 * t.c("2")
            - t.A2 * (t.l1 * t.c("235") + 2 * t.l2 * t.c("35"))
            - t.A1 * (t.l1 * t.c("2356") + 2 * t.l2 * t.c("356") - 2 * t.l2 * t.c("6"))
            + t.A3 * (2 * t.l1 * t.c("7") + 2 * t.l2 * t.c("67") - t.l1 * t.c("23567") - 2 * t.l2 * t.c("3567"))
            + t.m4 * t.l4 * t.c("4") * (t.l1 * t.c("23") + 2 * t.l2 * t.c("3") + t.l4 * t.c("4")))


def h13(t: Terms) -> float:
    """Printed h(1,3) + 2 A1 l2 c6 (the swing shin's and foot's coupling term is missing)."""
    return printed_h.h13(t) + 2 * t.A1 * t.l2 * t.c("6")


def h15(t: Terms) -> float:
    """Printed h(1,5) with m1 lc2^2 -> m2 lc2^2, the factor l2 restored on
    (A1 c356 + A2 c35 + A3 c3567), and m7 l1^2 added.
    """
    return (_swing_about_hip(t)
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2
            - (t.A1 * t.c("2356") + t.A2 * t.c("235") + t.A3 * t.c("23567")) * t.l1)


def h22(t: Terms) -> float:
    """Printed h(2,2) + m7 l1^2, and the factor 2 on (A1 c356 + A2 c35 + A3 c3567) l2."""
    return (t.Iyy1 + 2 * t.Iyy2 + t.Iyy3 + t.Iyy7 + (2 * t.m1 + t.m2 + t.m3 + t.m4 + 2 * t.m7) * t.l2**2
            + 2 * t.m2 * t.lc2**2 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m7 * t.l1**2
            + t.m4 * t.l4 * t.c("4") * (2 * t.l2 * t.c("3") + t.l4 * t.c("4"))
            - 2 * (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")))


def h23(t: Terms) -> float:
    """Printed h(2,3) without the spurious m4 l4 c4^2 and with m7 l1^2 added."""
    return (_swing_about_hip(t) + t.Iyy3
            + t.m4 * t.l4 * t.c("4") * (t.l2 * t.c("3") + t.l4 * t.c("4"))
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2)


def h25(t: Terms) -> float:
    """Printed h(2,5) with m1 lc2^2 -> m2 lc2^2 and m7 l1^2 added."""
    return _swing_about_hip(t) - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2


def h26(t: Terms) -> float:
    """Printed h(2,6) + m7 lc7^2 + A3 l1 c7 (the foot's own terms, as in h(1,6))."""
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * (t.l1**2 + t.lc7**2) + t.A1 * t.l2 * (t.c("6") - t.c("356"))
            + t.A3 * (2 * t.l1 * t.c("7") + t.l2 * t.c("67") - t.l2 * t.c("3567")))


def h33(t: Terms) -> float:
    """Printed h(3,3) with the duplicated 2 A1 l2 c6 removed and m7 l1^2 added."""
    return _swing_about_hip(t) + t.Iyy3 + t.m4 * t.l4**2 * t.c("4") ** 2


def h35(t: Terms) -> float:
    """Printed h(3,5) with m1 lc2^2 -> m2 lc2^2 and m7 l1^2 added (= h(5,5))."""
    return _swing_about_hip(t)


def h55(t: Terms) -> float:
    """Printed h(5,5) with m1 l2^2 -> (m1 + m7) l2^2."""
    return _swing_about_hip(t)


_UPPER: dict[tuple[int, int], Callable[[Terms], float]] = {
    (1, 2): h12, (1, 3): h13, (1, 5): h15, (2, 2): h22, (2, 3): h23,
    (2, 5): h25, (2, 6): h26, (3, 3): h33, (3, 5): h35, (5, 5): h55,
}

ENTRIES: dict[tuple[int, int], Callable[[Terms], float]] = dict(printed_h.ENTRIES)
for (_i, _j), _f in _UPPER.items():
    ENTRIES[(_i, _j)] = _f
    ENTRIES[(_j, _i)] = _f
"""All 49 entries, correct: the printed function where the print is right."""
