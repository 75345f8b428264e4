"""A verdict you can trust: blow-ups end the run at their time and are named, a failure
while standing is reported before the walk, nothing after a failure is reported as the
walk, and the actuators' limits are enforced and judged."""

import os

import numpy as np
import pytest

pytest.importorskip("mujoco")

from biped_pin import load_robot, walk  # noqa: E402
from biped_pin.control.base import Controller  # noqa: E402
from biped_pin.control.gains import thesis_controllers  # noqa: E402
from biped_pin.gait.engine import actuator_limits, plan  # noqa: E402
from biped_pin.sim.contact import ContactPlant  # noqa: E402
from biped_pin.sim.contact_floating import FloatingContactPlant  # noqa: E402
from biped_pin.sim.motor import Motor, MotorBank  # noqa: E402
from biped_pin.sim.mujoco_watch import Watch  # noqa: E402
from tests.helpers import SAGITTAL  # noqa: E402

G = 9.81  # [m/s^2] the thesis's gravity


@pytest.fixture(scope="module")
def thesis():
    return load_robot()


@pytest.fixture(scope="module")
def talos():
    return load_robot("talos_legs")


class BreaksAt(Controller):
    """A law that returns NaN torques from time ``at`` [s] of the walk's first phase on (the
    contact plant resets the law before it stands and at each phase): a constructed blow-up."""

    def __init__(self, law: Controller, at: float):
        self.law, self.at, self.resets = law, at, 0
        self.name, self.compensates_motor_inertia = law.name, law.compensates_motor_inertia

    def reset(self) -> None:
        self.resets += 1
        self.law.reset()

    def torque(self, t, q, qd, ref):
        tau = self.law.torque(t, q, qd, ref)
        return np.full_like(tau, np.nan) if self.resets >= 3 and t >= self.at else tau

    def expected_acceleration(self):
        return self.law.expected_acceleration()


def test_the_watch_names_mujocos_warning_and_writes_no_log_file(tmp_path, monkeypatch):
    """MuJoCo warns of a NaN control once and, with its reset disabled, keeps the bad state:
    the watch names the warning; nothing is printed to MUJOCO_LOG.TXT where the user runs."""
    import mujoco

    monkeypatch.chdir(tmp_path)
    m = mujoco.MjModel.from_xml_string(
        '<mujoco><option><flag autoreset="disable"/></option><worldbody><body><joint type="hinge"/>'
        '<geom size="0.1" mass="1"/></body></worldbody><actuator><motor joint="unnamed_joint_0"/></actuator></mujoco>'
        .replace('joint="unnamed_joint_0"', 'joint="j"').replace('<joint type', '<joint name="j" type'))
    d = mujoco.MjData(m)
    with Watch() as watch:
        assert watch.check(d) is None
        d.ctrl[0] = np.nan
        mujoco.mj_step(m, d)
        what = watch.check(d)
    assert what is not None and "mjWARN_BADCTRL" in what, what
    assert os.listdir(tmp_path) == []


def test_a_blow_up_in_the_walk_ends_it_at_its_time_with_mujocos_warning(thesis, tmp_path, monkeypatch):
    """The law's torques turn NaN 0.3 s into the first step: MuJoCo warns of a bad control in
    the very next MuJoCo step; the verdict is diverged at that time, it names the warning,
    and the log ends there (no sample after it, the last one's acceleration unknown)."""
    monkeypatch.chdir(tmp_path)
    law = BreaksAt(thesis_controllers(thesis)["pdg"], 0.3)
    log = walk(thesis, 1, controller=law, plant="contact-planar", criteria=SAGITTAL)
    assert log.verdict == "diverged" and "mjWARN_BADCTRL" in log.verdict_detail, log.verdict_line()
    assert 0.3 < log.verdict_time <= 0.3 + 1e-3
    assert log.time[-1] <= log.verdict_time and log.time[-1] == pytest.approx(0.3)
    assert np.isnan(log.qdd[-1]).all() and np.isfinite(log.qdd[:-1]).all()
    assert os.listdir(tmp_path) == []


def test_a_law_too_stiff_for_the_period_fails_while_standing_and_says_so(thesis):
    """PD + gravity at 3000 rad/s (30 times the thesis's) with no supply limit, at 1 kHz:
    the loop is unstable and the robot leaves the floor while it stands, before the walk:
    the verdict's time is negative and names the standing phase; the log holds the start."""
    free = MotorBank(Motor(max_voltage=None))
    law = thesis_controllers(thesis, free, omega=3000.0)["pdg"]
    log = walk(thesis, 1, controller=law, motors=free, plant="contact-planar", criteria=SAGITTAL)
    assert log.verdict == "diverged" and "while standing before the walk" in log.verdict_detail, log.verdict_line()
    assert -0.5 <= log.verdict_time < 0.0
    assert log.time.size == 1 and log.time[0] == -0.5


def test_a_stiff_floating_law_fails_while_standing_in_3d(talos):
    """Talos under contact-consistent computed torque at Kp = 4e6 / s^2 on MuJoCo's floor:
    its standing phase blows up, and is reported as such."""
    log = walk(talos, 1, controller="ct", plant=FloatingContactPlant(kp=4e6, kv=4e3))
    assert log.verdict == "diverged" and "while standing before the walk" in log.verdict_detail, log.verdict_line()
    assert log.verdict_time < 0.0


def test_a_ground_force_past_ten_weights_is_diverged_at_its_first_sample(thesis):
    """A 2.5 kN downward push on the torso for 20 ms at t = 1 s: the floor's force passes 10
    times the robot's weight. Independently of the verdict, the plant's own run (which does
    not judge) says at which sample the force first passes it; the verdict is that sample."""
    push = (1.0, 1.02, (0.0, 0.0, -2500.0))
    law = thesis_controllers(thesis)["pdg"]
    log = walk(thesis, 1, controller=law, plant=ContactPlant("planar", push=push), criteria=SAGITTAL)
    phases, _ = plan(thesis, 1)
    run = ContactPlant("planar", push=push).run(thesis, phases, law, None, 1e-3)
    force = np.linalg.norm(run.ground_force, axis=1)
    first = int(np.argmax(force > 10 * thesis.mass * G))
    assert force[first] > 10 * thesis.mass * G and run.time[first] > 1.0
    assert log.verdict == "diverged" and "times the robot's weight" in log.verdict_detail, log.verdict_line()
    assert log.verdict_time == run.time[first] and log.time[-1] == run.time[first]


def test_the_thesis_motors_saturate_at_their_supply_and_the_walk_says_so(thesis):
    """Table 4.1's motors on a 2 V supply cannot give the thesis walk's few volts: the
    welded plant clips the voltage at 2 V in all three engines alike (to 1e-12), and the
    walk is judged saturates (the joint named), not walks."""
    from biped_pin.sim.held import WeldedPlant

    weak = MotorBank(Motor(max_voltage=2.0))
    logs = {e: walk(thesis, 1, controller=thesis_controllers(thesis, weak)["ct"], motors=weak,
                    plant=WeldedPlant(e), criteria=SAGITTAL) for e in ("python", "compiled", "closed-form")}
    ref = logs["python"]
    assert ref.verdict == "saturates" and "motor voltage 2 V, at its limit 2 V" in ref.verdict_detail, ref.verdict_line()
    assert np.abs(ref.voltage).max() == pytest.approx(2.0, abs=1e-12)
    for e in ("compiled", "closed-form"):
        out = logs[e]
        assert out.verdict_line() == ref.verdict_line()
        np.testing.assert_allclose(out.voltage, ref.voltage, atol=1e-12, rtol=0)
        np.testing.assert_allclose(out.q, ref.q, atol=1e-12, rtol=0)
    # The default 24 V supply: the same walk never reaches it and walks.
    assert walk(thesis, 1, criteria=SAGITTAL).walks


def _weak_talos(fraction: float):
    robot = load_robot("talos_legs")
    robot.robot.model.effortLimit[6:] *= fraction
    return robot


def test_a_floating_robot_saturates_at_its_effort_limits_in_both_loops():
    """Talos with its URDF's effort limits cut to 5 %: the constrained plant's compiled and
    Python loops clip the law's torques at the limits alike (1e-9 N m) and the walk is
    saturates; the ideal plant, which tracks the plan exactly, says by how much it needs
    more (past its limit)."""
    from biped_pin.sim.held import ConstrainedPlant

    robot = _weak_talos(0.05)
    limit = np.asarray(robot.robot.model.effortLimit[6:])
    runs = {e: walk(robot, 1, plant=ConstrainedPlant(engine=e)) for e in ("python", "compiled")}
    ref, out = runs["python"], runs["compiled"]
    assert ref.verdict == "saturates" and "at its limit" in ref.verdict_detail, ref.verdict_line()
    assert (np.abs(ref.tau) <= limit * (1 + 1e-12)).all()
    assert out.verdict_line() == ref.verdict_line() and out.time.size == ref.time.size
    np.testing.assert_allclose(out.tau, ref.tau, atol=1e-9, rtol=0)
    ideal = walk(robot, 1, plant="ideal")
    assert ideal.verdict == "saturates" and "past its limit" in ideal.verdict_detail, ideal.verdict_line()
    assert walk(load_robot("talos_legs"), 1, plant="ideal").walks  # at its real limits it walks


def test_the_ideal_plants_torques_are_the_constrained_plants_at_zero_error(talos):
    """The ideal plant's joint torques (contact-consistent inverse dynamics of the plan) are
    what the constrained plant's law applies while it tracks the plan to 0.2 mrad: the two
    agree to 1 % of the peak torque at the plan's samples."""
    ideal, sim = walk(talos, 1, plant="ideal"), walk(talos, 1, plant="constrained")
    k = np.searchsorted(sim.time, ideal.time - 1e-9)
    k = k[k < sim.time.size]
    err = np.abs(sim.tau[k] - ideal.tau[:k.size]).max()
    assert err < 0.01 * np.abs(ideal.tau).max(), err


def test_the_limits_come_from_the_motors_and_the_model(thesis, talos):
    lim = actuator_limits(thesis)
    assert lim.voltage is not None and (lim.voltage == 24.0).all() and lim.torque is None
    lim = actuator_limits(talos)
    np.testing.assert_array_equal(lim.torque, talos.robot.model.effortLimit[6:])
    np.testing.assert_array_equal(lim.speed, talos.robot.model.velocityLimit[6:])


def test_a_failing_walks_outputs_read_only_the_walk(thesis):
    """PD in the contact plant lifts its new stance sole 57 ms after the first change of
    base (t = 2.0 s): the sweep row's metrics equal those of the plant's own samples up to
    that moment (computed here from the plant's run, which does not stop), and the summary
    line names 1 of the 2 steps asked for."""
    from biped_pin.cli.walk import summary_line
    from biped_pin.study.sweep import run_sample

    row = run_sample({"n_steps": 2, "dt": 1e-3, "controller": "pd", "plant": "contact-planar", "judge": "sagittal"})
    assert row["verdict"] == "lifts" and 2.0 < row["verdict_time_s"] < 2.1, row["reason"]
    law = thesis_controllers(thesis)["pd"]
    phases, _ = plan(thesis, 2)
    run = ContactPlant("planar").run(thesis, phases, law, None, 1e-3)
    upto = run.time <= row["verdict_time_s"]
    assert run.time.size > upto.sum() + 1000  # the plant ran on well past the failure
    assert row["peak_torque_Nm"] == pytest.approx(np.abs(run.tau[upto]).max(), rel=1e-12)
    assert row["peak_voltage_V"] == pytest.approx(np.abs(run.voltage[upto]).max(), rel=1e-12)
    assert row["peak_torque_Nm"] < np.abs(run.tau).max()  # what came after was larger: not reported
    assert row["steps_completed"] == 1
    log = walk(thesis, 2, controller="pd", plant="contact-planar", criteria=SAGITTAL)
    assert log.time[-1] == row["verdict_time_s"]
    line = summary_line("thesis", 2, log)
    assert line.startswith("thesis walked 1 of 2 steps until its verdict at t = 2.0"), line


def test_halving_the_mujoco_step_changes_no_verdict_and_moves_the_joints_little(thesis):
    """The convergence study's tolerance (docs/contact.md): at the default 250 us MuJoCo step
    and at 125 us the thesis walk with computed torque has the same verdict, and its joints
    differ by less than 0.1 mrad (measured: 0.017 mrad)."""
    a = walk(thesis, 2, controller="ct", plant=ContactPlant("planar"), criteria=SAGITTAL)
    b = walk(thesis, 2, controller="ct", plant=ContactPlant("planar", substeps=8), criteria=SAGITTAL)
    assert a.verdict_line() == b.verdict_line() == "walks"
    assert np.abs(a.q - b.q).max() < 1e-4


def test_a_blow_up_of_a_floating_robot_in_3d_is_named_at_its_time(talos, tmp_path, monkeypatch):
    """A NaN force on Talos's base from t = 1 s (a constructed blow-up, set past the push's
    own check, which refuses it): MuJoCo reports a bad acceleration in the next MuJoCo step,
    and the walk is diverged then, the warning named."""
    monkeypatch.chdir(tmp_path)
    plant = FloatingContactPlant(push=(1.0, 2.0, (1.0, 0.0, 0.0)))
    plant.push = (1.0, 2.0, (float("nan"), 0.0, 0.0))
    log = walk(talos, 1, controller="ct", plant=plant)
    assert log.verdict == "diverged" and "mjWARN_BAD" in log.verdict_detail, log.verdict_line()
    assert 1.0 < log.verdict_time <= 1.0 + 1e-3 and log.time[-1] == pytest.approx(1.0)
    assert os.listdir(tmp_path) == []
