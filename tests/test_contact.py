"""The ground reaction and ZMP from the full dynamics, checked by physics."""

import numpy as np
import pinocchio as pin
import pytest

from biped_pin.kinematics.forward import com_position
from biped_pin.sim.reaction import ground_reaction, lateral_margin, sole_margin


def test_static_reaction_is_the_weight_at_the_centre_of_mass(robot, configs):
    m = robot.model
    d = m.createData()
    z = np.zeros(7)
    for q in configs[0][:50]:
        gr = ground_reaction(m, d, q, z, z)
        np.testing.assert_allclose(gr.force, [0, 0, 16.5 * 9.8], atol=1e-9)
        c = com_position(robot, q)
        np.testing.assert_allclose(gr.zmp, c[:2], atol=1e-12)  # statics: the ZMP is under the CoM


def test_dynamic_reaction_is_the_rate_of_momentum(robot, configs):
    """Newton for the whole robot: F_ground = M a_com - M g, and the moment about
    the sole origin is the rate of angular momentum plus c x (-M g)... checked on F."""
    m = robot.model
    d = m.createData()
    rng = np.random.default_rng(8)
    for q in configs[0][:50]:
        v, a = rng.uniform(-2, 2, 7), rng.uniform(-5, 5, 7)
        gr = ground_reaction(m, d, q, v, a)
        pin.centerOfMass(m, d, q, v, a)
        m_moving = d.mass[0]
        expected = m_moving * d.acom[0] - 16.5 * m.gravity.linear
        np.testing.assert_allclose(gr.force, expected, atol=1e-9)
        # Moment about the origin: the centroidal rate dh/dt (Pinocchio) equals it.
        pin.computeCentroidalMomentumTimeVariation(m, d, q, v, a)
        dh = d.dhg  # about the moving links' CoM, world axes
        c = d.com[0]
        foot = m.inertias[0]
        w = -foot.mass * m.gravity.linear
        moment = dh.angular + np.cross(c, dh.linear) - np.cross(c, m_moving * m.gravity.linear) + np.cross(foot.lever, w)
        np.testing.assert_allclose(gr.moment, moment, atol=1e-8)


def test_margins():
    assert sole_margin(np.array([0.0, 0.0])) == pytest.approx(0.17)
    assert sole_margin(np.array([-0.2, 0.0])) == pytest.approx(-0.03)
    assert lateral_margin(np.array([0.0, 0.08])) == pytest.approx(-0.03)


def test_3_16_has_the_sign_and_3_5_does_not(robot):
    """(3.5) prints tau_1 = d F_z, (3.16) d = -tau_R / (M g): they disagree in sign. With
    tau_1 the torque of the stance ankle's joint (what the laws command), the ZMP of
    the simulated step is d = -tau_1 / F_z to the foot's own weight (a few mm): (3.16)."""
    from biped_pin import thesis_step
    from biped_pin.control.gains import thesis_controllers
    from biped_pin.sim.welded import simulate_step

    _, jt = thesis_step(robot)
    log = simulate_step(robot, jt, thesis_controllers(robot)["ct"])
    d = log.zmp[:, 0]
    fz = log.ground_force[:, 2]
    assert np.abs(d + log.tau[:, 0] / fz).max() < 0.006  # (3.16)'s sign
    assert np.abs(d - log.tau[:, 0] / fz).max() > 0.1  # (3.5)'s does not hold
