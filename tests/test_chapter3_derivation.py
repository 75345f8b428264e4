"""Chapter 3's pendulum on a spring foot, derived symbolically from its Lagrangian.

From the kinetic energy (3.6) and the potential (3.7), Euler-Lagrange gives (3.9)
and (3.10); solved for the accelerations, (3.11) and (3.12); linearised at rest,
(3.13) and (3.14); with (3.18)-(3.20), (3.17) and (3.21), whose coefficients are
those of (3.22), which biped-pin's SpringFootPendulum uses. The printed potential
(3.7), ``1/2 Kr phi``, does not give (3.10): only ``1/2 Kr phi^2`` does (an erratum).
The printed right-hand sides are copied here from the thesis (their symbols as
printed, K_r for (3.12)'s k_r).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from biped_pin.planners import SpringFootPendulum

t = sp.Symbol("t")
M, l, J2, Kr, g, tau = sp.symbols("M l J_2 K_r g tau", positive=True)
theta, phi = sp.Function("theta")(t), sp.Function("phi")(t)
x = sp.Symbol("x_cg")
thd, phd = theta.diff(t), phi.diff(t)
thdd, phdd = theta.diff(t, 2), phi.diff(t, 2)

K_3_6 = sp.Rational(1, 2) * M * l**2 * (thd + phd) ** 2 + sp.Rational(1, 2) * J2 * phd**2


def _euler_lagrange(potential: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """(d/dt dL/dqd - dL/dq) for q = theta (generalised force tau) and q = phi (none)."""
    L = K_3_6 - potential
    return tuple(sp.expand(sp.diff(L.diff(q.diff(t)), t) - L.diff(q)) for q in (theta, phi))  # type: ignore[return-value]


# The printed equations, left side minus right side.
EQ_3_9 = M * l**2 * (thdd + phdd) - M * g * l * sp.sin(theta + phi) - tau
EQ_3_10 = M * l**2 * (thdd + phdd) + J2 * phdd - M * g * l * sp.sin(theta + phi) + Kr * phi
RHS_3_11 = (M * l**2 + J2) / (J2 * M * l**2) * tau + (M * g * l) / (M * l**2) * sp.sin(theta + phi) + Kr / J2 * phi
RHS_3_12 = -(tau + Kr * phi) / J2
RHS_3_13 = (M * l**2 + J2) / (J2 * M * l**2) * tau + (M * g * l) / (M * l**2) * (theta + phi) + Kr / J2 * phi
RHS_3_17 = -(M * l**2 + J2) / (M * l**2) * phdd + (M * g * l) / (M * l**2) * theta + (M * g * l - Kr) / (M * l**2) * phi
A1, A2, B1 = M * g / (M * l**2 + J2), (M * g * l - Kr) / (M * l**2 + J2), -M * l**2 / (l * (M * l**2 + J2))  # (3.21)


def test_3_9_and_3_10_follow_from_the_lagrangian_with_half_kr_phi_squared_not_the_printed_3_7():
    theta_eq, phi_eq = _euler_lagrange(M * g * l * sp.cos(theta + phi) + sp.Rational(1, 2) * Kr * phi**2)
    assert sp.simplify(theta_eq - tau - EQ_3_9) == 0  # the generalised force on theta is the ankle torque
    assert sp.simplify(phi_eq - EQ_3_10) == 0
    _, printed = _euler_lagrange(M * g * l * sp.cos(theta + phi) + sp.Rational(1, 2) * Kr * phi)  # (3.7) as printed
    assert sp.simplify(printed - EQ_3_10) != 0
    assert sp.simplify(printed - EQ_3_10 + Kr * phi - Kr / 2) == 0  # a constant Kr/2 where (3.10) has Kr phi


def test_3_11_and_3_12_solve_3_9_and_3_10():
    sol = sp.solve([EQ_3_9, EQ_3_10], [thdd, phdd], dict=True)[0]
    assert sp.simplify(sol[thdd] - RHS_3_11) == 0
    assert sp.simplify(sol[phdd] - RHS_3_12) == 0


def test_3_13_3_14_3_17_and_3_21_linearise_and_eliminate():
    e = sp.Symbol("epsilon")
    small = {theta: e * theta, phi: e * phi, tau: e * tau}
    linear = sp.series(RHS_3_11.subs(small), e, 0, 2).removeO().subs(e, 1)
    assert sp.simplify(linear - RHS_3_13) == 0
    assert sp.simplify(RHS_3_12.subs(small).subs(e, 1) - RHS_3_12) == 0  # (3.14) = (3.12): already linear
    tau_from_3_14 = sp.solve(sp.Eq(phdd, RHS_3_12), tau)[0]
    assert sp.simplify(RHS_3_13.subs(tau, tau_from_3_14) - RHS_3_17) == 0
    # (3.18)-(3.20): x_cg = l theta, so xdd_cg = l thetadd; (3.17) solved for phidd is (3.21).
    xdd = sp.Symbol("xdd_cg")
    phidd_3_21 = sp.solve(sp.Eq(xdd / l, RHS_3_17.subs(theta, x / l)), phdd)[0]
    assert sp.simplify(phidd_3_21 - (A1 * x + A2 * phi + B1 * xdd)) == 0


def test_the_product_s_state_space_is_3_21_s():
    p = SpringFootPendulum()
    values = {M: p.mass, l: p.length, J2: p.foot_inertia, Kr: p.spring_stiffness, g: p.gravity}
    A, b = p.state_space()
    np.testing.assert_allclose([A[3, 0], A[3, 2], b[3]], [float(c.subs(values)) for c in (A1, A2, B1)], rtol=1e-14)
