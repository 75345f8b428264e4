"""An independent symbolic derivation of the thesis model, for the tests.

Builds H(q) from its definition (2.62) with sympy, from the CoG positions 0r_i
of section 2.5 (which are consistent with Fig. 2.9 and (2.2)-(2.7)), with the
Jacobians obtained by differentiating those positions, not copied from the
thesis. g(q) follows from (2.52) and the Christoffel symbols from (2.58). Nothing
here imports Pinocchio or the code under test's dynamics.
"""

from __future__ import annotations

import functools

import sympy as sp

Q = sp.symbols("q1:8")
QD = sp.symbols("qd1:8")
PARAM_NAMES = ("l0", "l1", "l2", "l3", "l4", "lc1", "lc2", "lc7", "m1", "m2", "m3",
               "m4", "m7", "Iyy1", "Iyy2", "Iyy3", "Iyy7", "g0")
P = {n: sp.Symbol(n) for n in PARAM_NAMES}


def _ang(idx: str) -> sp.Expr:
    return sum(Q[int(i) - 1] for i in idx)


def s(idx: str) -> sp.Expr:
    return sp.sin(_ang(idx))


def c(idx: str) -> sp.Expr:
    return sp.cos(_ang(idx))


def cog_positions() -> list[tuple[sp.Expr, sp.Expr, sp.Expr]]:
    """The thesis's 0r_1 .. 0r_7 (section 2.5), base at the ankle (no l0)."""
    l1, l2, l3, l4, lc1, lc2, lc7 = (P[k] for k in ("l1", "l2", "l3", "l4", "lc1", "lc2", "lc7"))
    hip_x = l1 * s("1") + l2 * s("12")
    hip_z = l1 * c("1") + l2 * c("12")
    return [
        (lc1 * s("1"), 0, lc1 * c("1")),
        (l1 * s("1") + lc2 * s("12"), 0, l1 * c("1") + lc2 * c("12")),
        (hip_x, l3, hip_z),
        (hip_x + l4 * s("123") * c("4"), l3 - l4 * s("4"), hip_z + l4 * c("123") * c("4")),
        (hip_x - lc2 * s("1235"), 2 * l3, hip_z - lc2 * c("1235")),
        (hip_x - l2 * s("1235") - lc1 * s("12356"), 2 * l3, hip_z - l2 * c("1235") - lc1 * c("12356")),
        (hip_x - l2 * s("1235") - l1 * s("12356") - lc7 * s("123567"), 2 * l3,
         hip_z - l2 * c("1235") - l1 * c("12356") - lc7 * c("123567")),
    ]


def masses() -> list[sp.Expr]:
    m = P
    return [m["m1"], m["m2"], m["m3"], m["m4"], m["m2"], m["m1"], m["m7"]]


def pitch_inertias() -> list[sp.Expr]:
    return [P["Iyy1"], P["Iyy2"], P["Iyy3"], 0, P["Iyy2"], P["Iyy1"], P["Iyy7"]]


def angular_jacobian_y(i: int) -> list[int]:
    """Which joints rotate link i (0-based) about y: (2.44), J_omega_ci row y."""
    chains = [[0], [0, 1], [0, 1, 2], [0, 1, 2], [0, 1, 2, 4], [0, 1, 2, 4, 5], [0, 1, 2, 4, 5, 6]]
    row = [0] * 7
    for j in chains[i]:
        row[j] = 1
    return row


@functools.lru_cache(maxsize=1)
def mass_matrix() -> sp.Matrix:
    """H(q) by the definition (2.62)."""
    H = sp.zeros(7, 7)
    qv = sp.Matrix(Q)
    for i, (r, m, iyy) in enumerate(zip(cog_positions(), masses(), pitch_inertias())):
        Jv = sp.Matrix(r).jacobian(qv)
        H += m * Jv.T * Jv
        wy = sp.Matrix([angular_jacobian_y(i)])
        H += iyy * wy.T * wy
    # The torso (link 4) is a point mass: its roll adds no rotational inertia.
    return H


@functools.lru_cache(maxsize=1)
def gravity() -> sp.Matrix:
    """g(q) = dP/dq, (2.52)-(2.53), gravity g0 along -z."""
    Pot = sum(m * P["g0"] * r[2] for r, m in zip(cog_positions(), masses()))
    return sp.Matrix([sp.diff(Pot, qi) for qi in Q])


@functools.lru_cache(maxsize=1)
def christoffel() -> dict[tuple[int, int, int], sp.Expr]:
    """c_kji of (2.58), keyed by 1-based (k, j, i)."""
    H = mass_matrix()
    out = {}
    for k in range(7):
        for j in range(7):
            for i in range(7):
                out[(k + 1, j + 1, i + 1)] = sp.Rational(1, 2) * (
                    sp.diff(H[i, j], Q[k]) + sp.diff(H[i, k], Q[j]) - sp.diff(H[k, j], Q[i]))
    return out


def lambdified(expr: sp.Expr):
    """A numeric function f(q, params_dict) of a symbolic expression."""
    f = sp.lambdify((Q, [P[n] for n in PARAM_NAMES]), expr, ["math", {"ImmutableDenseMatrix": list}])

    def call(q, params):
        return f(list(q), [params[n] for n in PARAM_NAMES])

    return call
