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
