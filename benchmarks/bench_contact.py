"""The MuJoCo contact plants (contact-3d, the thesis robot's contact-planar) against MuJoCo's own stepping from Python.

Run from the project folder: .venv/bin/python benchmarks/bench_contact.py [--steps N]

For Talos's legs and G1 at their default gait (the whole-body QP with the DCM stabiliser,
1 kHz control, four MuJoCo steps per control period), in one run, medians:

- the walk end to end, ``walk(robot, N)``, with the compiled loop (the default) and with
  the Python reference loop (``FloatingContactPlant(engine="python")``);
- the plant's loop alone (its stand and walk on a plan made once), both ways;
- the baseline: MuJoCo stepping the very model the plant builds over the same simulated
  time (the stand and the walk) from Python, on the walk's own states: at each control
  period the compiled walk's logged state is written into ``mjData``, a PD law in Python
  on the joints is added to the torque the walk applied (issue 25's baseline has a PD law
  in Python), then ``mj_step(model, data, nstep=4)``; and the same without the PD ("bare":
  MuJoCo's stepping and the state's writing alone). Writing the walk's states makes MuJoCo
  solve the walk's own contacts tick by tick (no law in Python keeps a floating biped up by
  joint PD: replayed open loop with a PD round the logged joints, both robots fall within
  about 2 s, and a fallen robot has other contacts).

For the thesis robot in ``contact-planar`` (4 steps under computed torque, Table 4.1's
motors, ``ContactPlant``: compiled by default, ``engine="python"`` the reference) the
baseline is the same kind: MuJoCo's state and controls as the Python loop gave them to
``mj_step`` at each control period (recorded once), written into ``mjData``, a PD in Python
added (or not: bare), ``mj_step(model, data, nstep=4)``.

The baseline and the compiled rows run interleaved, ``--repeat`` times each (medians); the
Python rows once. Ratios are against both baselines, measured in the same run.
"""

from __future__ import annotations

import argparse
import platform
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._timing import median_time  # noqa: E402
from biped_pin import load_robot, walk  # noqa: E402
from biped_pin.gait.engine import plan  # noqa: E402
from biped_pin.sim import native_contact  # noqa: E402
from biped_pin.sim.contact_floating import FloatingContactPlant, StateMap  # noqa: E402

DT = 1e-3  # [s] the control period
KP, KV = 10.0, 0.1  # [N m/rad], [N m s/rad] the baseline's PD around the walk's own torques


def mujoco_states(robot, run, smap: StateMap) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's (qpos, qvel) of every logged state of a walk ``run`` (a PlantRun)."""
    import pinocchio as pin

    qpos, qvel = np.zeros((run.q.shape[0], run.q.shape[1])), np.zeros(run.qd.shape)
    for k, (q, v) in enumerate(zip(run.q, run.qd)):
        smap.to_mujoco(q, qpos[k])
        R = pin.Quaternion(q[6], *q[3:6]).normalized().matrix()
        qvel[k, :3], qvel[k, 3:6] = R @ v[:3], v[3:6]
        qvel[k, smap.mj_v] = v[smap.pin_v]
    return qpos, qvel


def mujoco_baseline(model, data, smap: StateMap, qpos, qvel, tau, stand: int, substeps: int, pd: bool) -> float:
    """MuJoCo's own stepping from Python over the stand and the walk, on the walk's own
    states: at each control period the logged state is written into ``data``, the logged
    torque applied (with ``pd``, plus a PD law in Python, :data:`KP`, :data:`KV`, on the
    joints towards the next logged state: the cost of a law computed in Python; the state
    written next period makes its effect moot), and ``mj_step(model, data, nstep=substeps)`` runs; so MuJoCo solves the
    walk's own contacts, tick by tick. Returns the simulated time [s] (the timing is the caller's).
    """
    import mujoco

    mq, mv, act = smap.mj_q, smap.mj_v, smap.act
    order = np.concatenate([np.zeros(stand, dtype=int), np.arange(qpos.shape[0])])
    for i, k in enumerate(order):
        data.qpos[:], data.qvel[:] = qpos[k], qvel[k]
        nxt = order[min(i + 1, order.size - 1)]
        if pd:
            data.ctrl[act] = tau[k] + KP * (qpos[nxt, mq] - data.qpos[mq]) - KV * data.qvel[mv]
        else:
            data.ctrl[act] = tau[k]
        mujoco.mj_step(model, data, nstep=substeps)
    return order.size * DT


def bench(name: str, steps: int, repeat: int, compiled: bool) -> None:
    """Print one robot's rows."""
    robot = load_robot(name)
    phases, _ = plan(robot, steps)
    plant = FloatingContactPlant()
    run = plant.run(robot, phases, "wbc", None, DT)
    model, data = plant.build(robot, DT)
    smap = StateMap(robot.model, model)
    qpos, qvel = mujoco_states(robot, run, smap)
    stand = int(round(plant.settle / DT))
    out = [0.0]
    timed = {"base": lambda: out.__setitem__(0, mujoco_baseline(model, data, smap, qpos, qvel, run.tau, stand,
                                                                plant.substeps, True)),
             "bare": lambda: mujoco_baseline(model, data, smap, qpos, qvel, run.tau, stand, plant.substeps, False)}
    if compiled:
        timed["walk"] = lambda: walk(robot, steps)
        timed["loop"] = lambda: FloatingContactPlant(engine="compiled").run(robot, phases, "wbc", None, DT)
    medians = interleaved(timed, repeat)  # (the baseline's runs set the simulated time, out[0])
    report(f"{name}: {out[0]:.2f} s simulated (stand and walk), {run.time.size} walk ticks", out[0],
           medians, lambda: walk(robot, steps, plant=FloatingContactPlant(engine="python")),
           lambda: FloatingContactPlant(engine="python").run(robot, phases, "wbc", None, DT), "torque")


def interleaved(timed: dict, repeat: int) -> dict[str, float]:
    """Each row's median over ``repeat`` rounds, the rows interleaved in each round, so that a
    slower spell of the machine hits every row alike."""
    samples: dict[str, list[float]] = {k: [] for k in timed}
    for _ in range(repeat):
        for key, fn in timed.items():
            samples[key].append(median_time(fn, 1))
    return {k: float(np.median(v)) for k, v in samples.items()}


def report(title: str, simulated: float, medians: dict[str, float], walk_python, loop_python, applied: str) -> None:
    """Print a robot's rows: the compiled ones (where ``medians`` has them), the Python loop's
    (timed once here), the baselines, each against both baselines."""
    base, bare = medians["base"], medians["bare"]
    rows = [(what, medians[key]) for key, what in (("walk", "walk end to end, compiled loop (default)"),
                                                   ("loop", "the plant's loop alone, compiled")) if key in medians]
    rows.append(("walk end to end, Python loop", median_time(walk_python, 1)))
    rows.append(("the plant's loop alone, Python loop", median_time(loop_python, 1)))
    rows.append(("MuJoCo from Python: PD in Python, mj_step x4 per period (baseline)", base))
    rows.append((f"MuJoCo from Python: the walk's {applied} only, mj_step x4 (bare)", bare))
    print(f"\n{title}")
    for what, t in rows:
        print(f"  {what:<70}: median {t * 1e3:8.1f} ms  ({t / simulated * 1e3:6.2f} ms per simulated s)"
              f"  {t / base:6.2f}x the baseline, {t / bare:6.2f}x bare")


def thesis_inputs(steps: int):
    """The thesis walk's MuJoCo model and, per control period of its stand and walk, the
    state and controls the Python loop handed to ``mj_step`` (recorded from one run)."""
    from biped_pin.control.gains import thesis_controllers
    from biped_pin.sim.contact import ContactPlant

    robot = load_robot()
    phases, _ = plan(robot, steps)
    seen: list = []
    step = ContactPlant._step

    def spy(model, data, watch, substeps):
        seen.append((model, data.qpos.copy(), data.qvel.copy(), data.ctrl.copy()))
        return step(model, data, watch, substeps)

    ContactPlant._step = staticmethod(spy)
    try:
        ContactPlant(engine="python").run(robot, phases, thesis_controllers(robot)["ct"], None, DT)
    finally:
        ContactPlant._step = staticmethod(step)
    return robot, phases, seen[0][0], [s[1:] for s in seen]


def thesis_baseline(model, data, seen, substeps: int, pd: bool) -> float:
    """MuJoCo from Python over the thesis walk's periods (see the module docstring)."""
    import mujoco

    for i, (qpos, qvel, ctrl) in enumerate(seen):
        data.qpos[:], data.qvel[:] = qpos, qvel
        if pd:
            nxt = seen[min(i + 1, len(seen) - 1)][0]
            data.ctrl[:] = ctrl + KP * (nxt[3:] - data.qpos[3:]) - KV * data.qvel[3:]
        else:
            data.ctrl[:] = ctrl
        mujoco.mj_step(model, data, nstep=substeps)
    return len(seen) * DT


def bench_thesis(steps: int, repeat: int) -> None:
    """Print the thesis robot's rows (contact-planar)."""
    import mujoco

    from biped_pin.control.gains import thesis_controllers
    from biped_pin.sim import native_planar
    from biped_pin.sim.contact import SUBSTEPS, ContactPlant

    robot, phases, model, seen = thesis_inputs(steps)
    data = mujoco.MjData(model)
    law = thesis_controllers(robot)["ct"]
    timed = {"base": lambda: thesis_baseline(model, data, seen, SUBSTEPS, True),
             "bare": lambda: thesis_baseline(model, data, seen, SUBSTEPS, False)}
    compiled = native_planar.extension() is not None
    if compiled:
        timed["walk"] = lambda: walk(robot, steps, plant="contact-planar")
        timed["loop"] = lambda: ContactPlant(engine="compiled").run(robot, phases, law, None, DT)
    simulated = len(seen) * DT
    report(f"biped7 (the thesis robot), contact-planar, computed torque: {simulated:.2f} s simulated (stand and walk)",
           simulated, interleaved(timed, repeat), lambda: walk(robot, steps, plant=ContactPlant(engine="python")),
           lambda: ContactPlant(engine="python").run(robot, phases, law, None, DT), "controls")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4, help="steps of each walk (default 4)")
    parser.add_argument("--repeat", type=int, default=5,
                        help="runs of the baseline and the compiled rows, interleaved (default 5)")
    args = parser.parse_args()
    import mujoco
    import pinocchio as pin

    compiled = native_contact.extension() is not None
    print(f"machine: {platform.machine()} {platform.processor() or ''}, CPython {platform.python_version()}, "
          f"pinocchio {pin.__version__}, mujoco {mujoco.__version__}, compiled contact plant "
          f"{'yes' if compiled else 'no'}; {args.steps} steps, 1 kHz control, 4 MuJoCo steps per period")
    bench_thesis(args.steps, args.repeat)
    for name in ("talos_legs", "g1"):
        bench(name, args.steps, args.repeat, compiled)

if __name__ == "__main__":
    main()
