"""Machine-readable list of the thesis items found wrong (section 2.5 so far).

Each :class:`Erratum` names the item, what is printed, what is right, and the
test that proves it. ``kind`` is ``"value"`` when the printed formula evaluates
to a wrong number, ``"notation"`` when it cannot be evaluated as printed (an
undefined symbol, a missing or duplicated label) but its only sensible reading
is right.
"""

from __future__ import annotations

from dataclasses import dataclass

H_TEST = "tests/test_thesis.py::test_printed_mass_matrix_entries"
G_TEST = "tests/test_thesis.py::test_printed_gravity_entries"
K_TEST = "tests/test_thesis.py::test_printed_christoffel_symbols"
C_TEST = "tests/test_thesis.py::test_printed_coriolis_entries"


@dataclass(frozen=True)
class Erratum:
    """One thesis item that is wrong as printed."""

    item: str
    where: str
    printed: str
    corrected: str
    kind: str
    test: str
    delta: str = ""
    """For a "value" erratum of H, g or a Christoffel symbol: printed minus true, exactly,
    in the thesis's LaTeX notation (``tests/test_thesis_exact.py`` checks it symbolically)."""


_SWING = "(m1 + m7) l2^2 ... m2 lc2^2 ... + m7 l1^2"

ERRATA: tuple[Erratum, ...] = (
    Erratum("h(1,2)", "2.5", "... + m2 lc2^2 ... + A3(2 l1 c7 + l2 c67 - l1 c23567 - l2 c3567) ...; no Iyy3",
            "+ Iyy3, 2 m2 lc2^2, A3(2 l1 c7 + 2 l2 c67 - l1 c23567 - 2 l2 c3567)", "value", H_TEST,
            delta=r"-I_{yy3} - m_2l_{c2}^2 - A_3(l_2c_{67} - l_2c_{3567})"),
    Erratum("h(2,1)", "2.5", "as h(1,2), but no m2 lc2^2 at all, and (2m1 + m2 + m3 + m4 + 2m7) l1^2",
            "= corrected h(1,2) (2 m2 lc2^2; the factor is l2^2)", "value", H_TEST,
            delta=r"-I_{yy3} - 2m_2l_{c2}^2 - A_3(l_2c_{67} - l_2c_{3567}) "
                  r"+ (2m_1 + m_2 + m_3 + m_4 + 2m_7)(l_1^2 - l_2^2)"),
    Erratum("h(1,3)", "2.5", "no 2 A1 l2 c6 term", "+ 2 A1 l2 c6", "value", H_TEST,
            delta=r"-2A_1l_2c_6"),
    Erratum("h(3,1)", "2.5", "as h(1,3)", "= corrected h(1,3)", "value", H_TEST,
            delta=r"-2A_1l_2c_6"),
    Erratum("h(1,5)", "2.5", "m1 lc2^2; -(A1 c356 + A2 c35 + A3 c3567) without l2; no m7 l1^2",
            "m2 lc2^2; -(A1 c356 + A2 c35 + A3 c3567) l2; + m7 l1^2", "value", H_TEST,
            delta=r"(m_1 - m_2)l_{c2}^2 - m_7l_1^2 - (A_1c_{356} + A_2c_{35} + A_3c_{3567})(1 - l_2)"),
    Erratum("h(5,1)", "2.5", "as h(1,5)", "= corrected h(1,5)", "value", H_TEST,
            delta=r"(m_1 - m_2)l_{c2}^2 - m_7l_1^2 - (A_1c_{356} + A_2c_{35} + A_3c_{3567})(1 - l_2)"),
    Erratum("h(2,2)", "2.5", "-(A1 c356 + A2 c35 + A3 c3567) l2; no m7 l1^2",
            "-2 (A1 c356 + A2 c35 + A3 c3567) l2; + m7 l1^2", "value", H_TEST,
            delta=r"(A_1c_{356} + A_2c_{35} + A_3c_{3567})l_2 - m_7l_1^2"),
    Erratum("h(2,3)", "2.5", "+ m4 l4 c4^2; no m7 l1^2", "no m4 l4 c4^2 term; + m7 l1^2", "value", H_TEST,
            delta=r"m_4l_4c_4^2 - m_7l_1^2"),
    Erratum("h(3,2)", "2.5", "2 A1 l2 c6 twice; m4 l4^2 c4^2 without m4 l2 l4 c3 c4; no m7 l1^2",
            "= corrected h(2,3)", "value", H_TEST,
            delta=r"2A_1l_2c_6 - m_4l_2l_4c_3c_4 - m_7l_1^2"),
    Erratum("h(2,5)", "2.5", "m1 lc2^2; no m7 l1^2", "m2 lc2^2; + m7 l1^2", "value", H_TEST,
            delta=r"(m_1 - m_2)l_{c2}^2 - m_7l_1^2"),
    Erratum("h(5,2)", "2.5", "as h(2,5)", "= corrected h(2,5)", "value", H_TEST,
            delta=r"(m_1 - m_2)l_{c2}^2 - m_7l_1^2"),
    Erratum("h(2,6)", "2.5", "m7 l1^2 (no m7 lc7^2); A3(l1 c7 + ...)",
            "m7 (l1^2 + lc7^2); A3(2 l1 c7 + l2 c67 - l2 c3567)", "value", H_TEST,
            delta=r"-m_7l_{c7}^2 - A_3l_1c_7"),
    Erratum("h(6,2)", "2.5", "as h(2,6)", "= corrected h(2,6)", "value", H_TEST,
            delta=r"-m_7l_{c7}^2 - A_3l_1c_7"),
    Erratum("h(3,3)", "2.5", "2 A1 l2 c6 twice; no m7 l1^2", "2 A1 l2 c6 once; + m7 l1^2", "value", H_TEST,
            delta=r"2A_1l_2c_6 - m_7l_1^2"),
    Erratum("h(3,5)", "2.5", "m1 lc2^2; no m7 l1^2", f"= h(5,5): {_SWING}", "value", H_TEST,
            delta=r"(m_1 - m_2)l_{c2}^2 - m_7l_1^2"),
    Erratum("h(5,3)", "2.5", "as h(3,5)", "= corrected h(3,5)", "value", H_TEST,
            delta=r"(m_1 - m_2)l_{c2}^2 - m_7l_1^2"),
    Erratum("h(5,5)", "2.5", "m1 l2^2", "(m1 + m7) l2^2", "value", H_TEST,
            delta=r"-m_7l_2^2"),
    Erratum("g(2)", "2.5", "-(m2 + lc2 + (m1 + m2 + m3 + m4 + m7) l2) g0 s12 + g(3)",
            "-(m2 lc2 + (m1 + m2 + m3 + m4 + m7) l2) g0 s12 + g(3)", "value", G_TEST,
            delta=r"-(m_2 + l_{c2} - m_2l_{c2})g_0s_{12}"),
    Erratum("g(1)", "2.5", "... + g(2), with the printed g(2)", "... + corrected g(2)", "value", G_TEST,
            delta=r"-(m_2 + l_{c2} - m_2l_{c2})g_0s_{12}"),
    Erratum("c_211", "2.5", "... - m4 l2 l4 c23 s4", "... - m4 l1 l4 s23 c4", "value", K_TEST,
            delta=r"m_4l_4(l_1s_{23}c_4 - l_2c_{23}s_4)"),
    Erratum("c_112", "2.5", "... + m4 l2 l4 c23 s4", "... + m4 l1 l4 s23 c4 (= -c_211)", "value", K_TEST,
            delta=r"m_4l_4(l_2c_{23}s_4 - l_1s_{23}c_4)"),
    Erratum("c_311", "2.5", "... - m4 l4 (l1 s23 + l2 s3)", "... - m4 l4 c4 (l1 s23 + l2 s3)", "value", K_TEST,
            delta=r"-m_4l_4(1 - c_4)(l_1s_{23} + l_2s_3)"),
    Erratum("c_113", "2.5", "-A1(...) + A2(...) + A3(...) + m4 l4 (l1 s23 + l2 s3)",
            "-A1(...) - A2(...) - A3(...) + m4 l4 c4 (l1 s23 + l2 s3) (= -c_311)", "value", K_TEST,
            delta=r"2A_2(l_1s_{235} + l_2s_{35}) + 2A_3(l_1s_{23567} + l_2s_{3567}) + m_4l_4(1 - c_4)(l_1s_{23} + l_2s_3)"),
    Erratum("c_711", "2.5", "A3(l1 s23567 + l2 s34567 - ...)", "A3(l1 s23567 + l2 s3567 - ...)", "value", K_TEST,
            delta=r"A_3l_2(s_{34567} - s_{3567})"),
    Erratum("c_117", "2.5", "-A3(l1 s23567 + l2 s34567 - ...)", "-A3(l1 s23567 + l2 s3567 - ...)", "value", K_TEST,
            delta=r"A_3l_2(s_{3567} - s_{34567})"),
    Erratum("c_713", "2.5", "-A3(l1 s7 + l - 2 s67)", "-A3(l1 s7 + l2 s67)", "notation", K_TEST),
    Erratum("c_332", "2.5", "used in c(2,2), never defined", "(A1 s356 + A2 s35 + A3 s3567) l2 - m4 l2 l4 c4 s3",
            "notation", K_TEST),
    Erratum("c_324", "2.5", "used in c(4,2) and c(4,3), never defined", "m4 l4^2 s4 c4 (= c_314)", "notation", K_TEST),
    Erratum("c(5,5)", "2.5", "not printed; two entries labelled c(5,6), rows 5-6 printed twice",
            "the first 'c(5,6)': c615 qd6 + c715 qd7", "notation", C_TEST),
    *(Erratum(f"C({i},{j})", "2.5", f"c({i},{j}) built on the wrong printed symbols",
              "the same formula on the corrected symbols", "value", C_TEST)
      for (i, j) in ((1, 1), (1, 2), (1, 3), (1, 5), (1, 6), (1, 7), (2, 1), (3, 1), (7, 1))),
)


def wrong_items(prefix: str) -> frozenset[str]:
    """Names of the items of one family (``"h("``, ``"g("``, ``"c_"``, ``"C("``)
    whose printed value is wrong (kind ``"value"``).
    """
    return frozenset(e.item for e in ERRATA if e.item.startswith(prefix) and e.kind == "value")
