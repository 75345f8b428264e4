"""Section 2.5's kinematics, read from the thesis's own text and checked exactly.

The printed frames 0T_i, CoG positions 0r_i, Jacobians J_vci (with the printed
j_vc) and J_wci, and the swing-foot pose (2.5), parsed from
``tests/data/thesis_section_2_5_kinematics.md``, against each other and against
physics: each CoG is fixed in its link's frame ((2.61): 0T_i^-1 0r_i does not depend
on q), each J_vci is the derivative of 0r_i, each J_wci is the angular velocity of
the frame's rotation (the vee of dR/dq_k R^T). Where the print fails one of these,
the cells that fail are exactly those docs/errata.md lists.
"""

from __future__ import annotations

import pytest
import sympy as sp

from tests import derivation as dv
from tests.printed_latex import laurent, printed_kinematics

FRAMES = ("1", "2", "3", "m", "5", "6", "P2")  # link i's frame, in link order 1..7
PHI = sum(dv.Q[i] for i in (0, 1, 2, 4, 5, 6))  # the swing sole's pitch q1+q2+q3+q5+q6+q7 [rad]


def _zero(expr) -> bool:
    return laurent(expr) == 0


def _corrected_t_m() -> sp.Matrix:
    """0T_m with docs/errata.md's correction: y = l3 - l4 s4, rotation row 2 = (-c4, 0, -s4)."""
    T = printed_kinematics()["T_m"].copy()
    q4, l3, l4 = dv.Q[3], dv.P["l3"], dv.P["l4"]
    T[1, 2], T[1, 3] = -sp.sin(q4), l3 - l4 * sp.sin(q4)
    return T


def _frame(name: str, corrected: bool = True) -> sp.Matrix:
    return _corrected_t_m() if name == "m" and corrected else printed_kinematics()[f"T_{name}"]


def _ry(angle) -> sp.Matrix:
    return sp.Matrix([[sp.cos(angle), 0, sp.sin(angle)], [0, 1, 0], [-sp.sin(angle), 0, sp.cos(angle)]])


def test_the_printed_cog_positions_are_the_derivations():
    """tests/derivation.py's hand-copied 0r_i are the printed ones, exactly."""
    k = printed_kinematics()
    for i, (name, mine) in enumerate(zip(FRAMES, dv.cog_positions())):
        assert all(_zero(k[f"r_{name}"][a, 0] - mine[a]) for a in range(3)), f"0r_{i + 1}"
        assert k[f"r_{name}"][3, 0] == 1


def _bad_orthonormality(T: sp.Matrix) -> list[tuple[int, int]]:
    R = T[:3, :3]
    E = R.T * R - sp.eye(3)
    return [(a, b) for a in range(3) for b in range(3) if not _zero(E[a, b])]


@pytest.mark.parametrize("name", FRAMES)
def test_every_cog_is_fixed_in_its_link_frame_2_61(name):
    """(2.61): 0r_i = 0T_i ir_i with ir_i constant. So 0T_i^-1 0r_i must not depend on q,
    and 0T_i's rotation must be a rotation. The printed 0T_m fails both; its erratum's
    correction passes both."""
    r = printed_kinematics()[f"r_{name}"][:3, 0]

    def local(T: sp.Matrix) -> sp.Matrix:
        return T[:3, :3].T * (r - T[:3, 3])

    T = _frame(name)
    assert _bad_orthonormality(T) == []
    assert all(_zero(sp.diff(local(T)[a], q)) for a in range(3) for q in dv.Q)
    if name == "m":
        printed = _frame("m", corrected=False)
        assert _bad_orthonormality(printed) != []  # as printed, column 3 is not a unit vector
        assert not all(_zero(sp.diff(local(printed)[a], q)) for a in range(3) for q in dv.Q)


# The cells (row, column), 1-based, where a printed J_vci is not d 0r_i / dq: the errata's.
JVC_ERRATA = {3: [(3, 1)], 6: [(1, 2), (3, 1), (3, 2)], 7: [(1, 1), (1, 2), (1, 3), (1, 5)]}


def test_the_printed_linear_jacobians_are_the_derivatives_of_the_cog_positions():
    """J_vc1, 2, 4, 5 are exact; J_vc3, J_vc6 and J_vc7 (through j_vc5..7) miss exactly
    in the cells docs/errata.md names."""
    k = printed_kinematics()
    placeholders = {sp.Symbol(f"j_vc{n}"): k[f"j_vc{n}"][0, 0] for n in range(1, 11)}
    found = {}
    for i, name in enumerate(FRAMES, start=1):
        J = k[f"r_{name}"][:3, 0].jacobian(sp.Matrix(dv.Q))
        printed = k[f"J_vc{i}"].subs(placeholders)
        bad = [(a + 1, b + 1) for a in range(3) for b in range(7) if not _zero(J[a, b] - printed[a, b])]
        if bad:
            found[i] = bad
    assert found == JVC_ERRATA


def _angular_jacobian(R: sp.Matrix) -> sp.Matrix:
    J = sp.zeros(3, 7)
    for k, q in enumerate(dv.Q):
        W = sp.diff(R, q) * R.T  # skew: the angular velocity per unit qd_k, in the world frame
        J[:, k] = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
    return J


@pytest.mark.parametrize("link", range(1, 8))
def test_the_printed_angular_jacobians_are_the_frames_angular_velocities(link):
    """J_wci is vee(dR_i/dq R_i^T) of the frame's rotation, J_wc4's roll column
    (c123, 0, -s123) included (with the corrected 0T_m; the printed one gives another)."""
    name = FRAMES[link - 1]
    printed = printed_kinematics()[f"J_wc{link}"]
    derived = _angular_jacobian(_frame(name)[:3, :3])
    assert [(a, b) for a in range(3) for b in range(7) if not _zero(derived[a, b] - printed[a, b])] == []
    if name == "m":
        as_printed = _angular_jacobian(_frame("m", corrected=False)[:3, :3])
        assert not all(_zero(as_printed[a, 3] - printed[a, 3]) for a in range(3))


def test_2_5_is_0T_P2_turned_half_a_turn_about_y():
    """(2.5) prints the swing sole's rotation as Ry(phi) diag(-1, 1, -1) = Ry(phi + pi),
    the pi-flipped frame of section 2.4.1, while section 2.5's 0T_P2 (and biped-pin's
    swing-foot pose) is Ry(phi); their positions agree, l0 apart in z (P1 is the stance
    sole, l0 below frame 0)."""
    k = printed_kinematics()
    flipped, T = k["H_P2"], k["T_P2"]
    assert all(_zero(e) for e in flipped[:3, :3] - _ry(PHI) * sp.diag(-1, 1, -1))
    assert all(_zero(e) for e in flipped[:3, :3] - _ry(PHI + sp.pi))
    assert all(_zero(e) for e in T[:3, :3] - _ry(PHI))
    assert all(_zero(e) for e in flipped[:3, 3] - T[:3, 3] - sp.Matrix([0, 0, dv.P["l0"]]))


def test_2_1_is_the_corrected_0T_m_and_the_cog_of_2_2_to_2_4():
    """(2.1), the torso pose from the stance sole, prints the rotation row 2 and the y
    that 0T_m's erratum restores: (2.1) is the corrected 0T_m, l0 apart in z (its l_b
    read as l2, as (2.2) prints), and not the printed one."""
    k = printed_kinematics()
    pose, T = k["H_m"], _corrected_t_m()
    assert all(_zero(e) for e in pose[:3, :3] - T[:3, :3])
    assert all(_zero(e) for e in pose[:3, 3] - T[:3, 3] - sp.Matrix([0, 0, dv.P["l0"]]))
    assert not all(_zero(e) for e in pose[:3, :] - k["T_m"][:3, :] - sp.Matrix([[0, 0, 0, 0]] * 2 + [[0, 0, 0, dv.P["l0"]]]))
