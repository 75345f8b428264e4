"""The closed-loop simulation, Fig. 4.2, and the four controllers of section 2.6."""

import numpy as np
import pinocchio as pin
import pytest

from biped_pin.control import PD, PID, ComputedTorque, JointReference, PDGravity, thesis_controllers
from biped_pin.robot.dynamics import kinetic_energy, potential_energy
from biped_pin.sim.motor import IdealActuators, MotorBank
from biped_pin.sim.welded import JointTrajectory, StepLog, simulate, simulate_step, thesis_step


@pytest.fixture(scope="module")
def step(robot):
    return thesis_step(robot)


@pytest.fixture(scope="module")
def logs(robot, step):
    _, jt = step
    return {name: simulate_step(robot, jt, c) for name, c in thesis_controllers(robot).items()}


def smooth_reference(q0):
    w = np.array([1.0, 1.3, 0.7, 0.9, 1.1, 1.7, 0.5])
    a = 0.1

    def ref(t):
        return JointReference(q0 + a * np.sin(w * t), a * w * np.cos(w * t), -a * w**2 * np.sin(w * t))

    return ref


def test_computed_torque_error_converges_at_rk4_order(robot):
    """Exact model, continuous law: the only error is RK4's, O(dt^4)."""
    ref = smooth_reference(robot.q0)
    ct = ComputedTorque(robot.model, 25.0, 10.0)
    errs = []
    for dt in (8e-3, 4e-3, 2e-3):
        t = np.arange(0, 1.0 + dt / 2, dt)
        log = simulate(robot, ref, ct, IdealActuators(), time=t, hold=False)
        errs.append(np.abs(log.tracking_error()).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[-1] < 1e-9
    np.testing.assert_allclose(orders, 4.0, atol=0.1)


def test_with_motors_computed_torque_tracks_to_the_hold_error(robot, logs):
    # The law is exact; what remains is the 1 kHz zero-order hold.
    assert np.abs(logs["ct"].tracking_error()).max() < 2e-4


def _free_motion(robot, dt, seconds=10.0, damping=0.0):
    # Unactuated, no gravity compensation, from near the hanging posture (the
    # fixed-base chain below its ankle), where the motion stays a bounded but
    # irregular multi-pendulum swing (joint rates reach 80 rad/s).
    q0 = np.array([np.pi, 0.3, -0.2, 0.3, 0.2, -0.3, 0.1])
    t = np.arange(0, seconds + dt / 2, dt)
    hold = lambda _t: JointReference(q0, np.zeros(7), np.zeros(7))  # noqa: E731
    log = simulate(robot, hold, PD(1e-300, 1e-300), IdealActuators(), q0=q0, qd0=np.zeros(7), time=t, damping=damping)
    every = max(1, int(round(0.05 / dt)))
    E = np.array([kinetic_energy(robot, q, v) + potential_energy(robot, q) for q, v in zip(log.q[::every], log.qd[::every])])
    return log, E


def test_energy_is_conserved_unactuated(robot):
    """K + P (P from the stance sole, (2.47)) drifts < 1e-6 relative over 10 s at 1 kHz with RK4,
    and the drift shrinks at RK4's order when dt halves."""
    log, E = _free_motion(robot, 1e-3)
    assert np.abs(log.qd).max() > 10.0  # it really moves
    drift = np.abs(E - E[0]).max()
    assert drift < 1e-6 * np.abs(E).max()
    _, E2 = _free_motion(robot, 5e-4, seconds=3.0)
    _, E1 = _free_motion(robot, 1e-3, seconds=3.0)
    ratio = np.abs(E1 - E1[0]).max() / np.abs(E2 - E2[0]).max()
    assert ratio > 8.0  # at least third order; RK4's energy error is O(dt^4)


def test_energy_decreases_with_damping(robot):
    log, E = _free_motion(robot, 1e-3, seconds=3.0, damping=0.5)
    assert np.all(np.diff(E) < 0)
    assert E[-1] < E[0] - 1.0


def _regulate(robot, controller, seconds=6.0, motors=None):
    target = robot.q0 + np.array([0.05, -0.05, 0.05, 0.05, -0.05, 0.05, -0.05])
    t = np.arange(0, seconds + 5e-4, 1e-3)
    ref = lambda _t: JointReference(target, np.zeros(7), np.zeros(7))  # noqa: E731
    return target, simulate(robot, ref, controller, motors or MotorBank(), q0=robot.q0, qd0=np.zeros(7), time=t)


def test_pd_settles_to_the_steady_state_error_of_2_74(robot):
    pd = thesis_controllers(robot)["pd"]
    target, log = _regulate(robot, pd)
    q_ss = log.q[-1]
    assert np.abs(log.qd[-1]).max() < 1e-6
    g = pin.computeGeneralizedGravity(robot.model, robot.data, q_ss)
    np.testing.assert_allclose(-pd.kp * (q_ss - target), g, atol=1e-4)  # (2.74)
    assert np.abs(q_ss - target).max() > 1e-3  # the error is real


@pytest.mark.parametrize("name", ["pdg", "pid"])
def test_gravity_compensation_and_integral_remove_it(robot, name):
    target, log = _regulate(robot, thesis_controllers(robot)[name], seconds=8.0)
    pd_err = np.abs(_regulate(robot, thesis_controllers(robot)["pd"])[1].q[-1] - target).max()
    err = np.abs(log.q[-1] - target).max()
    assert err < 1e-6 if name == "pdg" else err < 0.05 * pd_err


def test_lyapunov_function_decreases_along_pd_regulation_without_gravity(robot):
    """(2.72) V = qd^T H qd / 2 + e^T Kp e / 2 with g = 0 and q_d constant:
    Vdot = -qd^T (D + Kv) qd <= 0 (2.73), for the continuous law."""
    from biped_pin.control import effective_inertia

    model = robot.model.copy()
    model.gravity.linear = np.zeros(3)
    r0 = pin.RobotWrapper(model)
    r0.q0, r0.params = robot.q0, robot.params
    m = effective_inertia(r0, IdealActuators())
    pd = PD(100.0 * m, 20.0 * m)  # omega = 10 rad/s
    target = robot.q0 + 0.1
    t = np.arange(0, 3.0 + 5e-4, 1e-3)
    ref = lambda _t: JointReference(target, np.zeros(7), np.zeros(7))  # noqa: E731
    log = simulate(r0, ref, pd, IdealActuators(), q0=robot.q0, qd0=np.zeros(7), time=t, hold=False)
    data = model.createData()
    V = []
    for q, qd in zip(log.q, log.qd):
        H = pin.crba(model, data, q)
        H = np.triu(H) + np.triu(H, 1).T
        V.append(0.5 * qd @ H @ qd + 0.5 * (q - target) @ (pd.kp * (q - target)))
    V = np.array(V)
    assert np.all(np.diff(V) <= 1e-12 * V[0])
    assert V[-1] < 0.5 * V[0]  # the slowest coupled mode decays at about 1.6 rad/s


def test_pid_integrator_is_reset_between_runs(robot, step):
    _, jt = step
    pid = thesis_controllers(robot)["pid"]
    a = simulate_step(robot, jt, pid)
    b = simulate_step(robot, jt, pid)
    np.testing.assert_array_equal(a.q, b.q)


def test_thesis_step_with_each_controller(logs, step, robot):
    refs, jt = step
    assert jt.time[-1] == pytest.approx(2.0)
    for name, log in logs.items():
        rms = np.sqrt((log.tracking_error() ** 2).mean(axis=0))
        assert rms.max() < 0.01, name  # below 0.6 degree RMS on every joint
        report = log.contact()
        assert report.inside, f"{name}: {report}"  # sagittal ZMP on the sole: the thesis's criterion
        assert not log.lifted.any()
        # tau_1 = tau_R (3.5): the motors' torque on the stance ankle is what the rigid
        # bodies need there, by Newton-Euler from the simulated motion (no joint friction here).
        rnea = np.array([pin.rnea(robot.model, robot.model.createData(), q, v, a)[0]
                         for q, v, a in zip(log.q[::50], log.qd[::50], log.qdd[::50])])
        np.testing.assert_allclose(log.ankle_torque[::50], rnea, rtol=1e-9, atol=1e-9)
    ordering = {n: np.sqrt((log.tracking_error() ** 2).mean()) for n, log in logs.items()}
    assert ordering["ct"] < ordering["pdg"] < ordering["pid"] < ordering["pd"]


def test_lateral_zmp_leaves_any_narrow_sole(logs):
    """The thesis checks only the x-z plane; laterally its robot is not balanced."""
    for log in logs.values():
        assert log.zmp[:, 1].min() > 0.05
        assert not log.lateral_contact().inside


def test_sagittal_zmp_agrees_with_the_pendulum_sign(logs):
    # Early in the step the CoG is behind the ankle and the ZMP too; late, both ahead.
    for log in logs.values():
        assert log.zmp[:200, 0].mean() < 0 < log.zmp[-200:, 0].mean()


def test_scipy_reference_integrator_agrees_with_rk4(robot, step):
    _, jt = step
    short = JointTrajectory(jt.time[:201], jt.q[:201], jt.qd[:201], jt.qdd[:201])
    pd = thesis_controllers(robot)["pdg"]
    a = simulate_step(robot, short, pd)
    b = simulate_step(robot, short, pd, integrator="scipy")
    # RK4 at the 1 kHz control step on the omega = 100 rad/s loop: measured 1.2e-7 rad.
    np.testing.assert_allclose(a.q, b.q, atol=1e-6)
    assert np.abs(a.q - b.q).max() > 0  # two different integrators, really


def test_log_round_trip(tmp_path, logs):
    log = logs["pid"]
    path = log.save(tmp_path / "step.npz")
    back = StepLog.load(path)
    assert back.controller == "PID"
    np.testing.assert_array_equal(back.q, log.q)
    np.testing.assert_array_equal(back.zmp_margin, log.zmp_margin)
    assert [p.name for p in tmp_path.iterdir()] == ["step.npz"]


def test_perturbed_model_degrades_computed_torque(robot, step):
    _, jt = step
    wrong = robot.model.copy()
    wrong.inertias[4].mass = 8.0 * 1.2  # the torso 20 % heavier than the plant
    log = simulate_step(robot, jt, ComputedTorque(wrong, 1e4, 200.0))
    exact = simulate_step(robot, jt, ComputedTorque(robot.model, 1e4, 200.0))
    assert np.abs(log.tracking_error()).max() > 3 * np.abs(exact.tracking_error()).max()


def test_pd_gravity_uses_the_given_model(robot):
    pdg = PDGravity(1.0, 1.0, robot.model)
    tau = pdg.torque(0.0, robot.q0, np.zeros(7), JointReference(robot.q0, np.zeros(7), np.zeros(7)))
    np.testing.assert_allclose(tau, pin.computeGeneralizedGravity(robot.model, robot.data, robot.q0))


def test_bad_gains_are_refused():
    from biped_pin import InvalidParameter

    with pytest.raises(InvalidParameter, match="kp"):
        PD(-1.0, 1.0)
    with pytest.raises(InvalidParameter, match="ki"):
        PID(1.0, 1.0, -1.0)


def test_chapter_4_figures_and_table(logs, tmp_path, robot):
    from biped_pin.plots.walk import chapter_4_figures, tracking_table

    paths = chapter_4_figures(logs, tmp_path, robot.params)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted([f"fig_4_{i}.png" for i in range(4, 12)] + ["tracking.md"])
    assert all(p.stat().st_size > 10_000 for p in paths if p.suffix == ".png")
    table = tracking_table(logs)
    assert table.count("\n") == 2 + 4
    e = logs["pd"].tracking_error()
    assert f"{np.sqrt((e[:, 1] ** 2).mean()) * 1e3:.2f}" in table.splitlines()[3]
