"""Appendix A's properties of the thesis robot, proven where a test can prove them.

- (A.16), passivity with psi != 0: under an arbitrary torque and joint friction, the
  supplied power's integral equals the change of K + P ((A.10) with q-dot, the
  errata's reading), so it is bounded below by -(E(0) - min P).
- (A.12)-(A.14) and A.2.3, A.2.5, A.2.7: bounds computed analytically from the
  independent symbolic model (tests/derivation.py, Table 2.1): every entry of H,
  of the Christoffel symbols and of dg/dq is a sum of products of sines and cosines,
  so the sum of its coefficients' magnitudes bounds it over all q. Pinocchio's H,
  C and dg/dq (the product's) are then checked against those bounds; lambda_min(H)
  is positive at every sample (no analytic lower bound is claimed).
"""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from biped_pin.robot.dynamics import coriolis_matrix, forward_dynamics, kinetic_energy, mass_matrix, potential_energy
from tests import derivation as dv


def _bound(expr: sp.Expr) -> float:
    """sup over q of |expr|, bounded above: expr expanded into terms coefficient x a
    product of sines and cosines (each of magnitude <= 1), the coefficients summed."""
    total = 0.0
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, rest = term.as_coeff_Mul()
        assert all(f.func in (sp.sin, sp.cos) or (f.is_Pow and f.base.func in (sp.sin, sp.cos))
                   for f in sp.Mul.make_args(rest) if f != 1), term
        total += abs(float(coeff))
    return total


@functools.cache
def _bounds(table: tuple[tuple[str, float], ...]) -> dict[str, float]:
    values = {dv.P[k]: v for k, v in table if k in dv.P}
    H = dv.mass_matrix().subs(values)
    K = {key: v.subs(values) for key, v in dv.christoffel().items()}
    g = dv.gravity().subs(values)
    dg = g.jacobian(sp.Matrix(dv.Q))
    h = np.array([[_bound(H[i, j]) for j in range(7)] for i in range(7)])
    k = np.array([_bound(v) for v in K.values()])
    d = np.array([[_bound(dg[i, j]) for j in range(7)] for i in range(7)])
    return {
        "lambda_H": float(h.sum(axis=1).max()),  # Gershgorin: |lambda| <= max_i sum_j |h_ij|
        "k_c": float(np.sqrt((k**2).sum())),  # ||C||_2 <= ||C||_F <= sqrt(sum c_kji^2) ||qd||
        "alpha": float(np.sqrt((d**2).sum())),  # ||dg/dq||_2 <= ||dg/dq||_F
    }


@pytest.fixture(scope="module")
def bounds(robot):
    return _bounds(tuple(sorted(robot.params.symbols().items())))


def test_the_docs_table_holds_these_bounds(bounds):
    """docs/errata.md's Appendix A table, to its printed digits."""
    assert round(bounds["lambda_H"], 2) == 34.16 and round(bounds["k_c"], 2) == 12.75
    assert round(bounds["alpha"], 1) == 164.9


def test_a_2_1_to_a_2_3_the_inertia_matrix_is_bounded_and_positive(robot, configs, bounds):
    """(A.12)-(A.13) with lambda_h > 0 and lambda_H < infinity: over 200 configurations
    the product's H is symmetric positive definite and inside the analytic bound."""
    eigs = np.array([np.linalg.eigvalsh(mass_matrix(robot, q)) for q in configs[0]])
    assert eigs.min() > 1e-4  # [kg m^2]: positive everywhere sampled
    assert eigs.max() <= bounds["lambda_H"]
    for q in configs[0][:20]:  # (A.13): y^T H^-1 y between lambda_max^-1 and lambda_min^-1 (times |y|^2)
        H = mass_matrix(robot, q)
        lo, hi = np.linalg.eigvalsh(H)[[0, -1]]
        y = np.random.default_rng(3).normal(size=7)
        quad = y @ np.linalg.solve(H, y)
        assert 1 / hi * (y @ y) * (1 - 1e-12) <= quad <= 1 / lo * (y @ y) * (1 + 1e-12)


def test_a_2_5_coriolis_grows_linearly_in_the_speed_and_inside_its_bound(robot, configs, bounds):
    qs, qds = configs
    for q, qd in zip(qs, qds):
        C = coriolis_matrix(robot, q, qd)
        np.testing.assert_allclose(coriolis_matrix(robot, q, 3.0 * qd), 3.0 * C, atol=1e-12 * np.abs(C).max())
        assert np.linalg.norm(C, 2) <= bounds["k_c"] * np.linalg.norm(qd)


def test_a_14_the_gravity_gradient_is_inside_its_bound(robot, configs, bounds):
    model, data = robot.model, robot.data
    worst = 0.0
    for q in configs[0]:
        dg = pin.computeGeneralizedGravityDerivatives(model, data, q)
        worst = max(worst, float(np.linalg.norm(dg, 2)))
    assert 0.0 < worst <= bounds["alpha"]


def test_a_16_the_robot_is_passive_from_psi_to_qd(robot):
    """With psi = tau - D qd, a torque that changes sign and joint friction 0.5 N m s/rad:
    the integral of qd^T psi equals E(T) - E(0) (to the integrator's 1e-9), so it never
    falls below -(E(0) - min P) >= -beta."""
    D = 0.5 * np.eye(7)
    rng = np.random.default_rng(11)
    amp, freq, phase = rng.uniform(0.5, 2.0, 7), rng.uniform(1.0, 4.0, 7), rng.uniform(0, 2 * np.pi, 7)

    def tau(t: float) -> np.ndarray:  # [N m]
        return amp * np.sin(freq * t + phase)

    def f(t: float, x: np.ndarray) -> np.ndarray:
        q, qd = x[:7], x[7:14]
        psi = tau(t) - D @ qd
        return np.concatenate([qd, forward_dynamics(robot, q, qd, tau(t), D), [qd @ psi]])

    x0 = np.concatenate([robot.q0, np.zeros(7), [0.0]])
    sol = solve_ivp(f, (0.0, 1.5), x0, rtol=1e-11, atol=1e-12, dense_output=True)
    assert sol.success
    energy = np.array([kinetic_energy(robot, x[:7], x[7:14]) + potential_energy(robot, x[:7]) for x in sol.y.T])
    work = sol.y[14]
    np.testing.assert_allclose(work, energy - energy[0], atol=1e-7)
    assert np.abs(sol.y[7:14]).max() > 0.5  # it moved: psi did real work
    assert work.min() < -0.01  # the robot gave energy back to the supply at some point
    # beta = E(0) - min P, with P = sum m_i g0 (l0 + z_i) (zero at the sole) and |z_i|
    # bounded as above: the integral can never fall below -beta.
    values = {dv.P[k]: v for k, v in robot.params.symbols().items() if k in dv.P}
    min_p = sum(float(m.subs(values)) * float(dv.P["g0"].subs(values)) * (float(dv.P["l0"].subs(values))
                                                                             - _bound(r[2].subs(values)))
                for m, r in zip(dv.masses(), dv.cog_positions()))
    assert energy.min() >= min_p
    assert work.min() >= -(energy[0] - min_p)
