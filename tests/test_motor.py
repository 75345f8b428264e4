"""Motors (4.1)-(4.14), Table 4.1."""

import numpy as np
import pinocchio as pin
import pytest

from biped_pin import InvalidParameter
from biped_pin.sim.motor import THESIS_MOTOR, IdealActuators, Motor, MotorBank


def test_table_4_1():
    m = THESIS_MOTOR
    assert (m.resistance, m.torque_constant, m.back_emf_constant, m.rotor_inertia, m.friction, m.gear_ratio) == (
        0.2, 0.014, 0.014, 3.35e-6, 1e-3, 100.0)
    bank = MotorBank()
    np.testing.assert_allclose(bank.armature, 100**2 * 3.35e-6)  # r^2 Jm = 0.0335 kg m^2
    np.testing.assert_allclose(bank.reflected_damping, 100**2 * (1e-3 + 0.014 * 0.014 / 0.2))
    np.testing.assert_allclose(bank.voltage_gain, 100 * 0.014 / 0.2)


def test_steady_state_torque_at_constant_speed():
    """At constant speed (qdd = 0): tau = r Ka/Ra (V - Kb r qd) - r^2 fm qd, to 1e-12."""
    bank = MotorBank()
    rng = np.random.default_rng(2)
    for _ in range(100):
        V, qd = rng.uniform(-24, 24, 7), rng.uniform(-3, 3, 7)
        expected = 100 * 0.014 / 0.2 * (V - 0.014 * 100 * qd) - 100**2 * 1e-3 * qd
        np.testing.assert_allclose(bank.joint_torque(V, qd, np.zeros(7)), expected, rtol=1e-12, atol=1e-12)


def test_4_10_holds_for_the_joint_torque():
    bank = MotorBank()
    rng = np.random.default_rng(3)
    V, qd, qdd = rng.uniform(-10, 10, 7), rng.uniform(-2, 2, 7), rng.uniform(-5, 5, 7)
    tau = bank.joint_torque(V, qd, qdd)
    lhs = 3.35e-6 * qdd + (1e-3 + 0.014 * 0.014 / 0.2) * qd + tau / 100**2  # (4.10)
    np.testing.assert_allclose(lhs, 0.014 / (100 * 0.2) * V, rtol=1e-12, atol=1e-15)


def test_motor_inverse_reproduces_the_commanded_torque(robot):
    """(4.14) driven by V from the motor inverse gives back the commanded torque."""
    bank = MotorBank()
    plant = bank.with_armature(robot.model)
    data = plant.createData()
    rng = np.random.default_rng(4)
    for _ in range(50):
        q, qd, tau = rng.uniform(-1, 1, 7), rng.uniform(-2, 2, 7), rng.uniform(-20, 20, 7)
        qdd_links = pin.aba(robot.model, robot.model.createData(), q, qd, tau)  # (2.60) under tau
        V = bank.voltage(tau, qd, qdd_links)
        em = bank.electromagnetic_torque(V, qd)
        qdd = pin.aba(plant, data, q, qd, em - bank.r**2 * bank.fm * qd)  # (4.14)
        np.testing.assert_allclose(qdd, qdd_links, atol=1e-9)
        np.testing.assert_allclose(bank.joint_torque(V, qd, qdd), tau, atol=1e-9)


def test_4_14_matches_its_matrix_form(robot):
    bank = MotorBank()
    plant = bank.with_armature(robot.model)
    data = plant.createData()
    q, qd, V = robot.q0, np.full(7, 0.5), np.linspace(-3, 3, 7)
    qdd = pin.aba(plant, data, q, qd, bank.electromagnetic_torque(V, qd) - bank.r**2 * bank.fm * qd)
    H = pin.crba(robot.model, robot.model.createData(), q)
    H = np.triu(H) + np.triu(H, 1).T
    nle = pin.nonLinearEffects(robot.model, robot.model.createData(), q, qd)
    lhs = (H + np.diag(bank.armature)) @ qdd + nle + bank.reflected_damping * qd
    np.testing.assert_allclose(lhs, bank.voltage_gain * V, atol=1e-9)


def test_voltage_limit_clips():
    bank = MotorBank(Motor(max_voltage=12.0))
    np.testing.assert_array_equal(bank.clip([30.0, -30.0, 5.0, 0, 0, 0, 0]), [12, -12, 5, 0, 0, 0, 0])


@pytest.mark.parametrize("field", ["resistance", "gear_ratio", "torque_constant"])
def test_bad_motor_parameter(field):
    with pytest.raises(InvalidParameter, match=field):
        Motor(**{field: 0.0})


def test_ideal_actuators_pass_torque_through():
    ideal = IdealActuators()
    tau = np.arange(7.0)
    assert np.array_equal(ideal.electromagnetic_torque(ideal.voltage(tau, np.ones(7)), np.ones(7)), tau)
    assert np.all(ideal.armature == 0)
