"""The 49 entries h(i, j) of H(q), transcribed exactly as printed in section 2.5.

Typos are kept on purpose: this is the thesis as a test oracle. Each function
takes a :class:`~biped_pin.thesis._terms.Terms` and returns the printed entry
[kg m^2]. The corrected forms are in :mod:`biped_pin.thesis.corrected`.
"""

from __future__ import annotations

from collections.abc import Callable

from biped_pin.thesis._terms import Terms

# ruff: noqa: E501  (the thesis's lines are long; they are kept as printed)


def h11(t: Terms) -> float:
    return (2 * t.Iyy1 + 2 * t.Iyy2 + t.Iyy3 + t.Iyy7 + 2 * t.m1 * t.lc1**2 + 2 * t.m2 * t.lc2**2 + t.m7 * t.lc7**2
            + (t.m1 + 2 * t.m2 + t.m3 + t.m4 + 2 * t.m7) * t.l1**2 + (2 * t.m1 + t.m2 + t.m3 + t.m4 + 2 * t.m7) * t.l2**2
            + 2 * (t.m2 * t.lc2 + (t.m1 + t.m2 + t.m3 + t.m4 + t.m7) * t.l2) * t.l1 * t.c("2")
            + t.m4 * t.l4 * t.c("4") * (2 * t.l1 * t.c("23") + 2 * t.l2 * t.c("3") + t.l4 * t.c("4"))
            - 2 * t.A1 * (t.l1 * t.c("2356") + t.l2 * t.c("356") - t.l2 * t.c("6"))
            - 2 * t.A2 * (t.l1 * t.c("235") + t.l2 * t.c("35"))
            + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67") - t.l1 * t.c("23567") - t.l2 * t.c("3567")))


def h12(t: Terms) -> float:
    return (t.Iyy1 + 2 * t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * (t.l1**2 + t.lc7**2) + t.m2 * t.lc2**2
            + (2 * t.m1 + t.m2 + t.m3 + t.m4 + 2 * t.m7) * t.l2**2
            + (t.m2 * t.lc2 + (t.m1 + t.m2 + t.m3 + t.m4 + t.m7) * t.l2) * t.l1 * t.c("2")
            - t.A2 * (t.l1 * t.c("235") + 2 * t.l2 * t.c("35"))
            - t.A1 * (t.l1 * t.c("2356") + 2 * t.l2 * t.c("356") - 2 * t.l2 * t.c("6"))
            + t.A3 * (2 * t.l1 * t.c("7") + t.l2 * t.c("67") - t.l1 * t.c("23567") - t.l2 * t.c("3567"))
            + t.m4 * t.l4 * t.c("4") * (t.l1 * t.c("23") + 2 * t.l2 * t.c("3") + t.l4 * t.c("4")))


def h13(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy3 + t.Iyy7 + (t.m1 + t.m7) * t.l2**2 + t.m7 * t.l1**2 + t.m1 * t.lc1**2
            + t.m2 * t.lc2**2 + t.m7 * t.lc7**2
            + t.m4 * t.l4 * t.c("4") * (t.l1 * t.c("23") + t.l2 * t.c("3") + t.l4 * t.c("4"))
            - (t.A1 * t.c("2356") + t.A2 * t.c("235") + t.A3 * t.c("23567")) * t.l1
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2
            + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")))


def h14(t: Terms) -> float:
    return -t.m4 * t.l1 * t.l4 * t.s("23") * t.s("4") - t.m4 * t.l2 * t.l4 * t.s("3") * t.s("4")


def h15(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m1 * t.lc2**2 + (t.m1 + t.m7) * t.l2**2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67"))
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567"))
            - (t.A1 * t.c("2356") + t.A2 * t.c("235") + t.A3 * t.c("23567")) * t.l1)


def h16(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.l1**2 + 2 * t.m7 * t.l1 * t.lc7 * t.c("7") + t.m7 * t.lc7**2
            + (t.A1 * t.c("6") + t.A3 * t.c("67")) * t.l2
            - (t.A1 * t.c("356") + t.A3 * t.c("3567")) * t.l2
            - (t.A1 * t.c("2356") + t.A3 * t.c("23567")) * t.l1)


def h17(t: Terms) -> float:
    return t.Iyy7 + t.m7 * t.lc7**2 + t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67") - t.l1 * t.c("23567") - t.l2 * t.c("3567"))


def h21(t: Terms) -> float:
    return (t.Iyy1 + 2 * t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * (t.l1**2 + t.lc7**2)
            + (2 * t.m1 + t.m2 + t.m3 + t.m4 + 2 * t.m7) * t.l1**2
            + (t.lc2 * t.m2 + (t.m1 + t.m2 + t.m3 + t.m4 + t.m7) * t.l2) * t.l1 * t.c("2")
            - t.A2 * (t.l1 * t.c("235") + 2 * t.l2 * t.c("35"))
            - t.A1 * (t.l1 * t.c("2356") + 2 * t.l2 * t.c("356") - 2 * t.l2 * t.c("6"))
            + t.A3 * (2 * t.l1 * t.c("7") + t.l2 * t.c("67") - t.l1 * t.c("23567") - t.l2 * t.c("3567"))
            + t.m4 * t.l4 * t.c("4") * (t.l1 * t.c("23") + 2 * t.l2 * t.c("3") + t.l4 * t.c("4")))


def h22(t: Terms) -> float:
    return (t.Iyy1 + 2 * t.Iyy2 + t.Iyy3 + t.Iyy7 + (2 * t.m1 + t.m2 + t.m3 + t.m4 + 2 * t.m7) * t.l2**2
            + 2 * t.m2 * t.lc2**2 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2
            + t.m4 * t.l4 * t.c("4") * (2 * t.l2 * t.c("3") + t.l4 * t.c("4"))
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")))


def h23(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy3 + t.Iyy7 + (t.m1 + t.m7) * t.l2**2 + t.m1 * t.lc1**2 + t.m2 * t.lc2**2
            + t.m7 * t.lc7**2 + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67"))
            + t.m4 * t.l4 * t.c("4") ** 2
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2
            + t.m4 * t.l4 * t.c("4") * (t.l2 * t.c("3") + t.l4 * t.c("4")))


def h24(t: Terms) -> float:
    return -t.m4 * t.l2 * t.l4 * t.s("3") * t.s("4")


def h25(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m1 * t.lc2**2 + (t.m1 + t.m7) * t.l2**2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67"))
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2)


def h26(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.l1**2 + t.A1 * t.l2 * (t.c("6") - t.c("356"))
            + t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67") - t.l2 * t.c("3567")))


def h27(t: Terms) -> float:
    return t.Iyy7 + t.m7 * t.lc7**2 + t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67") - t.l2 * t.c("3567"))


def h31(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy3 + t.Iyy7 + (t.m1 + t.m7) * t.l2**2 + t.m7 * t.l1**2 + t.m1 * t.lc1**2
            + t.m2 * t.lc2**2 + t.m7 * t.lc7**2
            + t.m4 * t.l4 * t.c("4") * (t.l1 * t.c("23") + t.l2 * t.c("3") + t.l4 * t.c("4"))
            - (t.A1 * t.c("2356") + t.A2 * t.c("235") + t.A3 * t.c("23567")) * t.l1
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2
            + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")))


def h32(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy3 + t.Iyy7 + (t.m1 + t.m7) * t.l2**2 + t.m1 * t.lc1**2 + t.m2 * t.lc2**2
            + t.m7 * t.lc7**2 + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A1 * t.l2 * t.c("6")
            + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")) + t.m4 * t.l4**2 * t.c("4") ** 2
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2)


def h33(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy3 + t.Iyy7 + (t.m1 + t.m7) * t.l2**2 + t.m1 * t.lc1**2 + t.m2 * t.lc2**2
            + t.m7 * t.lc7**2 + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A1 * t.l2 * t.c("6")
            + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")) + t.m4 * t.l4**2 * t.c("4") ** 2)


def h35(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m1 * t.lc2**2 + (t.m1 + t.m7) * t.l2**2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")))


def h36(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.l1**2 + 2 * t.m7 * t.l1 * t.lc7 * t.c("7") + t.m7 * t.lc7**2
            + (t.A1 * t.c("6") + t.A3 * t.c("67")) * t.l2)


def h37(t: Terms) -> float:
    return t.Iyy7 + t.m7 * t.lc7**2 + t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67"))


def h41(t: Terms) -> float:
    return -t.m4 * t.l1 * t.l4 * t.s("23") * t.s("4") - t.m4 * t.l2 * t.l4 * t.s("3") * t.s("4")


def h42(t: Terms) -> float:
    return -t.m4 * t.l2 * t.l4 * t.s("3") * t.s("4")


def h44(t: Terms) -> float:
    return t.m4 * t.l4**2


def h51(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m1 * t.lc2**2 + (t.m1 + t.m7) * t.l2**2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67"))
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567"))
            - (t.A1 * t.c("2356") + t.A2 * t.c("235") + t.A3 * t.c("23567")) * t.l1)


def h52(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m1 * t.lc2**2 + (t.m1 + t.m7) * t.l2**2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67"))
            - (t.A1 * t.c("356") + t.A2 * t.c("35") + t.A3 * t.c("3567")) * t.l2)


def h53(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m1 * t.lc2**2 + (t.m1 + t.m7) * t.l2**2
            + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")))


def h55(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy2 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m1 * t.l2**2 + t.m2 * t.lc2**2
            + t.m7 * t.l1**2 + 2 * t.A1 * t.l2 * t.c("6") + 2 * t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67")))


def h56(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.l1**2 + t.m7 * t.lc7**2 + t.A1 * t.l2 * t.c("6")
            + t.A3 * (2 * t.l1 * t.c("7") + t.l2 * t.c("67")))


def h57(t: Terms) -> float:
    return t.Iyy7 + t.m7 * t.lc7**2 + t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67"))


def h61(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.l1**2 + 2 * t.m7 * t.l1 * t.lc7 * t.c("7") + t.m7 * t.lc7**2
            + (t.A1 * t.c("6") + t.A3 * t.c("67")) * t.l2
            - (t.A1 * t.c("356") + t.A3 * t.c("3567")) * t.l2
            - (t.A1 * t.c("2356") + t.A3 * t.c("23567")) * t.l1)


def h62(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.l1**2 + t.A1 * t.l2 * (t.c("6") - t.c("356"))
            + t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67") - t.l2 * t.c("3567")))


def h63(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.l1**2 + 2 * t.m7 * t.l1 * t.lc7 * t.c("7") + t.m7 * t.lc7**2
            + (t.A1 * t.c("6") + t.A3 * t.c("67")) * t.l2)


def h65(t: Terms) -> float:
    return (t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.l1**2 + t.m7 * t.lc7**2 + t.A1 * t.l2 * t.c("6")
            + t.A3 * (2 * t.l1 * t.c("7") + t.l2 * t.c("67")))


def h66(t: Terms) -> float:
    return t.Iyy1 + t.Iyy7 + t.m1 * t.lc1**2 + t.m7 * t.lc7**2 + t.m7 * t.l1**2 + 2 * t.A3 * t.l1 * t.c("7")


def h67(t: Terms) -> float:
    return t.Iyy7 + t.m7 * t.lc7**2 + t.A3 * t.l1 * t.c("7")


def h71(t: Terms) -> float:
    return t.Iyy7 + t.m7 * t.lc7**2 + t.A3 * (t.l1 * t.c("7") + t.l2 * t.c("67") - t.l1 * t.c("23567") - t.l2 * t.c("3567"))


def h72(t: Terms) -> float:
    return (-t.m7 * t.l2 * t.lc7 * t.c("3567") + t.m7 * t.l2 * t.lc7 * t.c("67") + t.m7 * t.l1 * t.lc7 * t.c("7")
            + t.m7 * t.lc7**2 + t.Iyy7)


def h73(t: Terms) -> float:
    return t.m7 * t.l2 * t.lc7 * t.c("67") + t.m7 * t.l1 * t.lc7 * t.c("7") + t.m7 * t.lc7**2 + t.Iyy7


def h75(t: Terms) -> float:
    return t.m7 * t.l2 * t.lc7 * t.c("67") + t.m7 * t.l1 * t.lc7 * t.c("7") + t.m7 * t.lc7**2 + t.Iyy7


def h76(t: Terms) -> float:
    return t.Iyy7 + t.m7 * t.lc7**2 + t.A3 * t.l1 * t.c("7")


def h77(t: Terms) -> float:
    return t.m7 * t.lc7**2 + t.Iyy7


def _zero(t: Terms) -> float:
    return 0.0


ENTRIES: dict[tuple[int, int], Callable[[Terms], float]] = {}
for _i in range(1, 8):
    for _j in range(1, 8):
        ENTRIES[(_i, _j)] = globals().get(f"h{_i}{_j}", _zero)
"""h(i, j) as printed, 1-based; the entries printed as 0 map to a zero function."""
