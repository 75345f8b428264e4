"""The printed section 2.5 against Pinocchio, entry by entry.

Every printed item either matches Pinocchio to 1e-10 (relative to the largest
entry of the same matrix at that sample), or it is on the errata list, its
corrected form matches to 1e-10 and its printed form misses by more than 1e-6
on Table 2.1 or on generic parameters. A typo that starts to match fails, so
the list cannot hide a real match.
"""

import numpy as np
import pinocchio as pin

from biped_pin.robot.dynamics import coriolis_matrix, gravity, mass_matrix
from biped_pin.thesis import (
    ERRATA,
    corrected_christoffel,
    corrected_coriolis_matrix,
    corrected_gravity,
    corrected_mass_matrix,
    printed_christoffel,
    printed_coriolis_matrix,
    printed_gravity,
    printed_mass_matrix,
    wrong_items,
)

MATCH = 1e-10
WRONG = 1e-6


def _cases(robot, generic_robot, generic_params, configs):
    qs, qds = configs
    return [(robot, None, qs, qds), (generic_robot, generic_params, qs, qds)]


def _check(worst_printed, worst_corrected, wrong):
    for item, err in worst_corrected.items():
        assert err < MATCH, f"corrected {item} misses by {err:.1e}"
    for item, err in worst_printed.items():
        if item in wrong:
            assert err > WRONG, f"{item} is listed as a typo but the print matches ({err:.1e})"
        else:
            assert err < MATCH, f"printed {item} misses by {err:.1e} and is not on the errata list"
    assert wrong <= set(worst_printed), f"errata names unknown items {wrong - set(worst_printed)}"


def test_printed_mass_matrix_entries(robot, generic_robot, generic_params, configs):
    worst_p: dict[str, float] = {}
    worst_c: dict[str, float] = {}
    for rb, params, qs, _ in _cases(robot, generic_robot, generic_params, configs):
        for q in qs:
            H = mass_matrix(rb, q)
            scale = np.abs(H).max()
            Hp, Hc = printed_mass_matrix(q, params), corrected_mass_matrix(q, params)
            for i in range(7):
                for j in range(7):
                    key = f"h({i + 1},{j + 1})"
                    worst_p[key] = max(worst_p.get(key, 0.0), abs(Hp[i, j] - H[i, j]) / scale)
                    worst_c[key] = max(worst_c.get(key, 0.0), abs(Hc[i, j] - H[i, j]) / scale)
    assert len(worst_p) == 49
    _check(worst_p, worst_c, wrong_items("h("))


def test_a_table_2_1_coincidence_hides_a_typo(robot, configs):
    # h(2,5) prints m1 lc2^2 for m2 lc2^2 and drops m7 l1^2: with Table 2.1
    # (m1 = m2) only the second slip shows; its size is exactly m7 l1^2.
    q = configs[0][0]
    gap = mass_matrix(robot, q)[1, 4] - printed_mass_matrix(q)[1, 4]
    np.testing.assert_allclose(gap, 0.25 * 0.3**2, rtol=1e-12)


def test_printed_gravity_entries(robot, generic_robot, generic_params, configs):
    worst_p: dict[str, float] = {}
    worst_c: dict[str, float] = {}
    for rb, params, qs, _ in _cases(robot, generic_robot, generic_params, configs):
        for q in qs:
            g = gravity(rb, q)
            scale = np.abs(g).max()
            gp, gc = printed_gravity(q, params), corrected_gravity(q, params)
            for i in range(7):
                key = f"g({i + 1})"
                worst_p[key] = max(worst_p.get(key, 0.0), abs(gp[i] - g[i]) / scale)
                worst_c[key] = max(worst_c.get(key, 0.0), abs(gc[i] - g[i]) / scale)
    _check(worst_p, worst_c, wrong_items("g("))


def _christoffel_from_pinocchio(rb, q):
    """c_kji of (2.58) from Pinocchio's analytic RNEA derivatives: dH_ij/dq_k."""
    z = np.zeros(7)
    dg = pin.computeRNEADerivatives(rb.model, rb.data, q, z, z)[0].copy()
    dH = np.zeros((7, 7, 7))
    for j in range(7):
        e = np.zeros(7)
        e[j] = 1.0
        dH[:, j, :] = pin.computeRNEADerivatives(rb.model, rb.data, q, z, e)[0] - dg
    return {f"{k + 1}{j + 1}{i + 1}": 0.5 * (dH[i, j, k] + dH[i, k, j] - dH[k, j, i])
            for k in range(7) for j in range(7) for i in range(7)}


def test_printed_christoffel_symbols(robot, generic_robot, generic_params, configs):
    worst_p: dict[str, float] = {}
    worst_c: dict[str, float] = {}
    for rb, params, qs, _ in _cases(robot, generic_robot, generic_params, configs):
        for q in qs[:60]:
            true = _christoffel_from_pinocchio(rb, q)
            scale = max(abs(v) for v in true.values())
            for key, v in printed_christoffel(q, params).items():
                worst_p[f"c_{key}"] = max(worst_p.get(f"c_{key}", 0.0), abs(v - true[key]) / scale)
            for key, v in corrected_christoffel(q, params).items():
                worst_c[f"c_{key}"] = max(worst_c.get(f"c_{key}", 0.0), abs(v - true[key]) / scale)
    assert len(worst_p) == 34
    _check(worst_p, worst_c, wrong_items("c_"))


def test_pinocchio_coriolis_is_the_christoffel_matrix(robot, configs):
    qs, qds = configs
    for q, qd in zip(qs[:40], qds[:40]):
        k = _christoffel_from_pinocchio(robot, q)
        C = np.array([[sum(k[f"{kk + 1}{j + 1}{i + 1}"] * qd[kk] for kk in range(7)) for j in range(7)]
                      for i in range(7)])
        np.testing.assert_allclose(coriolis_matrix(robot, q, qd), C, atol=1e-11 * np.abs(C).max())


def test_printed_coriolis_entries(robot, generic_robot, generic_params, configs):
    worst_p: dict[str, float] = {}
    worst_c: dict[str, float] = {}
    for rb, params, qs, qds in _cases(robot, generic_robot, generic_params, configs):
        for q, qd in zip(qs, qds):
            C = coriolis_matrix(rb, q, qd)
            scale = np.abs(C).max()
            Cp, Cc = printed_coriolis_matrix(q, qd, params), corrected_coriolis_matrix(q, qd, params)
            for i in range(7):
                for j in range(7):
                    key = f"C({i + 1},{j + 1})"
                    worst_p[key] = max(worst_p.get(key, 0.0), abs(Cp[i, j] - C[i, j]) / scale)
                    worst_c[key] = max(worst_c.get(key, 0.0), abs(Cc[i, j] - C[i, j]) / scale)
    _check(worst_p, worst_c, wrong_items("C("))


def test_errata_rows_name_a_test_that_exists():
    import tests.test_thesis as me

    for e in ERRATA:
        name = e.test.split("::")[1]
        assert hasattr(me, name), e
    assert len({e.item for e in ERRATA}) == len(ERRATA)
