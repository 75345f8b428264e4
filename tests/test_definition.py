"""H(q) from the definition (2.62) and the thesis's own CoG positions equals CRBA."""

import numpy as np
import pytest
import sympy as sp

from biped_pin.robot.dynamics import gravity, mass_matrix
from tests import derivation as dv


@pytest.fixture(scope="module")
def numeric():
    return dv.lambdified(dv.mass_matrix()), dv.lambdified(dv.gravity())


@pytest.mark.parametrize("which", ["table", "generic"])
def test_definition_2_62_equals_crba(which, numeric, robot, generic_robot, generic_params, configs):
    H_def, g_def = numeric
    rb = robot if which == "table" else generic_robot
    sym = rb.params.symbols() if which == "table" else generic_params.symbols()
    for q in configs[0][:100]:
        H = mass_matrix(rb, q)
        np.testing.assert_allclose(np.array(H_def(q, sym), dtype=float), H, atol=1e-12 * np.abs(H).max())
        np.testing.assert_allclose(np.array(g_def(q, sym), dtype=float).ravel(), gravity(rb, q), atol=1e-10)


def test_printed_jacobian_jvc3_has_a_typo():
    """J_vc3 prints -l1 c1 in row z, column 1; the derivative of 0r_3 is -l1 s1."""
    r3 = sp.Matrix(dv.cog_positions()[2])
    J = r3.jacobian(sp.Matrix(dv.Q))
    l1, l2 = dv.P["l1"], dv.P["l2"]
    printed = -l1 * sp.cos(dv.Q[0]) - l2 * sp.sin(dv.Q[0] + dv.Q[1])
    assert sp.simplify(J[2, 0] - (-l1 * sp.sin(dv.Q[0]) - l2 * sp.sin(dv.Q[0] + dv.Q[1]))) == 0
    assert sp.simplify(J[2, 0] - printed) != 0


def test_printed_jacobian_jvc6_has_three_entries_misplaced():
    """J_vc6 prints j_vc2 at (1,2), j_vc3 at (3,1) and j_vc4 at (3,2). Differentiating
    the printed 0r_6: (1,2) is j_vc3 = d x6 / d q2, (3,1) is j_vc2 = d z6 / d q1, and
    (3,2) is -l2 s12 + l2 s1235 + lc1 s12356, which no printed j_vc is."""
    r6 = sp.Matrix(dv.cog_positions()[5])
    J = r6.jacobian(sp.Matrix(dv.Q))
    l1, l2, lc1 = dv.P["l1"], dv.P["l2"], dv.P["lc1"]
    s, c = dv.s, dv.c
    j_vc2 = -l1 * s("1") - l2 * s("12") + l2 * s("1235") + lc1 * s("12356")
    j_vc3 = l2 * c("12") - l2 * c("1235") - lc1 * c("12356")
    j_vc4 = -l2 * c("1235") - lc1 * c("12356")
    printed = {(0, 1): j_vc2, (2, 0): j_vc3, (2, 1): j_vc4}
    corrected = {(0, 1): j_vc3, (2, 0): j_vc2, (2, 1): -l2 * s("12") + l2 * s("1235") + lc1 * s("12356")}
    for (i, j), wrong in printed.items():
        assert sp.simplify(J[i, j] - corrected[(i, j)]) == 0
        assert sp.simplify(J[i, j] - wrong) != 0
    # The entries printed right, for the record: (1,3), (1,5), (1,6) and (3,3), (3,5), (3,6).
    assert sp.simplify(J[0, 2] - j_vc4) == 0 and sp.simplify(J[2, 5] - lc1 * s("12356")) == 0


def test_printed_0T_m_rotation_is_not_a_rotation():
    """0T_m's rotation prints row 2 as (-c4, 0, 0): its third column (s123 c4, 0, c123 c4)
    is then not a unit vector for q4 != 0. With (-c4, 0, -s4) it is a rotation."""
    A, q4 = sp.symbols("A q4")
    def rot(r23):
        return sp.Matrix([[-sp.sin(A) * sp.sin(q4), sp.cos(A), sp.sin(A) * sp.cos(q4)],
                          [-sp.cos(q4), 0, r23],
                          [-sp.cos(A) * sp.sin(q4), -sp.sin(A), sp.cos(A) * sp.cos(q4)]])
    printed, corrected = rot(0), rot(-sp.sin(q4))
    assert sp.simplify(corrected.T * corrected - sp.eye(3)) == sp.zeros(3)
    assert sp.simplify(corrected.det()) == 1
    assert sp.simplify(printed.T * printed - sp.eye(3)) != sp.zeros(3)


def test_printed_j_vc5_to_j_vc7_carry_q4_where_0r_7_has_none():
    """j_vc5..j_vc7 print c_1234567: the torso roll q4 would move the swing foot. The
    derivatives of the printed 0r_7 have c_123567; with q4 in them they are wrong."""
    r7 = sp.Matrix(dv.cog_positions()[6])
    J = r7.jacobian(sp.Matrix(dv.Q))
    l1, l2, lc7 = dv.P["l1"], dv.P["l2"], dv.P["lc7"]
    c = dv.c
    printed = {0: l1 * c("1") + l2 * c("12") - l2 * c("1235") - l1 * c("12356") - lc7 * c("1234567"),
               1: l2 * c("12") - l2 * c("1235") - l1 * c("12356") - lc7 * c("1234567"),
               2: -l2 * c("1235") - l1 * c("12356") - lc7 * c("1234567")}
    for col, wrong in printed.items():
        corrected = wrong.subs(c("1234567"), c("123567"))
        assert sp.simplify(J[0, col] - corrected) == 0
        assert sp.simplify(J[0, col] - wrong) != 0
    assert all(J[i, 3] == 0 for i in range(3))  # q4 does not move the swing foot's CoG
