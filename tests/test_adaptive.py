"""Slotine and Li's adaptive law, on a parameter table with the torso 30 % too heavy."""

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from biped_pin import load_robot, walk
from biped_pin.control.adaptive import SlotineLi
from biped_pin.control.computed_torque import ComputedTorque
from biped_pin.gait.verdict import Criteria
from biped_pin.ident.excitation import exciting_log
from biped_pin.ident.regressor import parameters
from biped_pin.robot.params import THESIS_PARAMS as P
from biped_pin.sim.motor import MotorBank
from biped_pin.sim.welded import simulate_step, thesis_step


@pytest.fixture(scope="module")
def wrong():
    """Table 2.1 with the torso's mass 30 % off (10.4 kg for 8 kg)."""
    return load_robot(params=dataclasses.replace(P, torso=dataclasses.replace(P.torso, mass=1.3 * P.torso.mass)))


class Recorded(SlotineLi):
    def torque(self, t, q, qd, ref):
        tau = super().torque(t, q, qd, ref)
        self.history.append((q.copy(), qd.copy(), ref, self.theta.copy()))
        return tau


def test_the_lyapunov_function_does_not_increase_along_the_thesis_step(robot, wrong):
    """V = 1/2 s^T H s + e^T Lambda K_D e + 1/2 theta~^T Gamma^-1 theta~ ((2.72) extended), with
    the plant's H (rotor inertias included) and the true base parameters, sampled at the law's
    1 kHz along the closed-loop thesis step with Table 4.1's motors: it never increases."""
    law = Recorded(wrong.model)
    law.history = []
    _, ref = thesis_step(robot)
    bank = MotorBank()
    simulate_step(robot, ref, law, bank)
    truth = law.base.of(parameters(robot.model))
    plant = bank.with_armature(robot.model)
    d = plant.createData()
    V = []
    for q, qd, r, th in law.history:
        H = pin.crba(plant, d, q)
        law.theta = th
        V.append(law.lyapunov(q, qd, r, truth, np.triu(H) + np.triu(H, 1).T))
    dV = np.diff(V)
    assert V[0] > 0.1  # the wrong table is a real parameter error
    assert dV.max() <= 1e-9 * V[0], dV.max()
    assert V[-1] < V[0]


def test_it_tracks_better_than_computed_torque_on_the_same_wrong_table(robot, wrong):
    _, ref = thesis_step(robot)
    adaptive = simulate_step(robot, ref, SlotineLi(wrong.model), MotorBank())
    ct = simulate_step(robot, ref, ComputedTorque(wrong.model, 100.0**2, 200.0), MotorBank())
    e_ad, e_ct = np.abs(adaptive.q - adaptive.q_d).max(), np.abs(ct.q - ct.q_d).max()
    assert e_ad < 0.6 * e_ct, (e_ad, e_ct)
    assert e_ad < 1e-3  # bounded: under a milliradian [rad]


def test_the_estimate_moves_toward_the_true_parameters_on_an_exciting_run(robot, wrong):
    """20 s of the stand's Fourier motion: the parameter error shrinks, the torso's first
    moment m4 l4 from 1.56 towards 1.2 kg m by more than half."""
    law = SlotineLi(wrong.model)
    truth = law.base.of(parameters(robot.model))
    exciting_log(robot, 20.0, controller=law)
    assert np.linalg.norm(law.theta - truth) < 0.8 * np.linalg.norm(law.theta0 - truth)
    k = law.base.names.index("pelvis_torso_roll.mc_z")
    i = int(np.flatnonzero(law.base.independent == k)[0])
    assert abs(law.theta[i] - truth[i]) < 0.5 * abs(law.theta0[i] - truth[i])


def test_the_adaptive_law_walks_on_the_wrong_table(robot, wrong):
    law = SlotineLi(wrong.model)
    log = walk(robot, 2, controller=law, criteria=Criteria(plane="sagittal"))
    assert log.verdict == "walks", log.verdict_line()
    assert log.controller == "adaptive (Slotine-Li)"
    assert np.abs(log.tracking_error()).max() < 1e-3
    assert not np.allclose(law.theta, law.theta0)  # it adapted over the walk's steps


FACTORS = (0.5, 0.8, 1.3, 1.6, 2.0, 3.0)  # the torso's mass in the law's table, x its true 8 kg
PLANTS = ("welded", "contact-planar")
LAWS = {
    "computed torque": lambda m: ComputedTorque(m, 100.0**2, 200.0),
    "Slotine-Li": lambda m: SlotineLi(m),
    "Slotine-Li, Γ = 0": lambda m: SlotineLi(m, gamma=0.0),
}


def _cell(log) -> str:
    if log.walks:
        return f"walks, {np.abs(log.tracking_error()).max() * 1e3:.2f} mrad"
    return f"{log.verdict} at {log.verdict_time:.3f} s"


@pytest.fixture(scope="module")
def comparison(robot):
    """Each law at its default gains, its table the torso's mass times each factor, two
    steps in the welded plant and on MuJoCo's floor, judged sagittally: 36 walks."""
    rows = {}
    for f in FACTORS:
        table = load_robot(params=dataclasses.replace(P, torso=dataclasses.replace(P.torso, mass=f * P.torso.mass)))
        for plant in PLANTS:
            rows[(f, plant)] = [walk(robot, 2, controller=make(table.model), plant=plant,
                                     criteria=Criteria(plane="sagittal")) for make in LAWS.values()]
    return rows


def _docs_rows() -> dict[tuple[float, str], list[str]]:
    import re
    from pathlib import Path

    text = (Path(__file__).parents[1] / "docs" / "identification.md").read_text(encoding="utf-8")
    rows = {}
    for m in re.finditer(r"^\| x(\d+(?:\.\d+)?) \| (welded|contact-planar) \| (.*) \|$", text, re.M):
        rows[(float(m.group(1)), m.group(2))] = [c.strip() for c in m.group(3).split("|")]
    return rows


def test_the_docs_comparison_table_is_what_the_walks_give(comparison):
    """docs/identification.md's table of the three laws on wrong tables, cell by cell:
    the same verdicts (and times), tracking errors within 0.02 mrad of the printed ones."""
    import re

    docs = _docs_rows()
    assert set(docs) == set(comparison)
    for key, logs in comparison.items():
        for printed, log in zip(docs[key], logs):
            mine = _cell(log)
            if log.walks:
                assert printed.startswith("walks, "), (key, printed, mine)
                value = float(re.search(r"([\d.]+) mrad", printed).group(1))
                assert abs(value - np.abs(log.tracking_error()).max() * 1e3) < 0.02, (key, printed, mine)
            else:
                assert printed == mine, (key, printed, mine)


def test_what_the_comparison_shows(comparison):
    """In the welded plant, where all three walk, the adaptation cuts the error of the
    same law on the same table by over a third, and computed torque's by over 40 %; on
    MuJoCo's floor, where a table lets Slotine-Li walk and computed torque not (torso
    x1.6, x2), Slotine-Li walks without its adaptation too: the difference is the law's
    structure (its torque-level feedback), not the adaptation."""
    for f in (0.5, 0.8, 1.3):
        ct, sl, sl0 = (np.abs(log.tracking_error()).max() for log in comparison[(f, "welded")])
        assert all(log.walks for log in comparison[(f, "welded")])
        assert sl < 0.65 * sl0 and sl < 0.6 * ct
    for f in (1.6, 2.0):
        ct, sl, sl0 = comparison[(f, "contact-planar")]
        assert not ct.walks and sl.walks and sl0.walks
