"""One 2 s step and a 4-step (8 s) run at 1 kHz, computed torque, motors, RK4.

Run: ``.venv/bin/python benchmarks/bench_step.py`` (MuJoCo's row needs
``pip install mujoco`` in the same environment; it is skipped otherwise).
Prints medians of wall time per simulated second and the ratios.
"""

from __future__ import annotations

import platform

import numpy as np
import pinocchio as pin
from _timing import median_time

from biped_pin import load_robot
from biped_pin.control import ComputedTorque
from biped_pin.kinematics.closed_form import joint_rates, solve_ik
from biped_pin.robot.urdf import urdf_string
from biped_pin.sim.motor import MotorBank
from biped_pin.sim.welded import simulate_step, thesis_step

KP, KV = 1e4, 200.0


def ours(robot, jt, steps, engine):
    ct = ComputedTorque(robot.model, KP, KV)
    for _ in range(steps):
        simulate_step(robot, jt, ct, engine=engine)


def naive(robot, refs, jt, steps):
    """Per tick: scalar IK and rates, CRBA + Coriolis matrix + gravity, a linear solve."""
    bank = MotorBank()
    m, d = robot.model, robot.data
    arm, drag = bank.armature, bank.reflected_damping
    gV = bank.voltage_gain
    cog, foot = refs.cog, refs.foot
    dt = float(jt.time[1] - jt.time[0])

    def acc(q, v, V):
        H = pin.crba(m, d, q)
        H = np.triu(H) + np.triu(H, 1).T + np.diag(arm)
        C = pin.computeCoriolisMatrix(m, d, q, v)
        g = pin.computeGeneralizedGravity(m, d, q)
        return np.linalg.solve(H, gV * V - drag * v - C @ v - g)

    for _ in range(steps):
        q, v = jt.q[0].copy(), jt.qd[0].copy()
        for k in range(jt.time.size - 1):
            qd_ = solve_ik(cog[0][k, :3], foot[0][k, :2]).q
            xd = np.concatenate([cog[1][k, :4], foot[1][k, :3]])
            xdd = np.concatenate([cog[2][k, :4], foot[2][k, :3]])
            vd, ad = joint_rates(qd_, xd, xdd)
            y = ad - KV * (v - vd) - KP * (q - qd_)
            H = pin.crba(m, d, q)
            H = np.triu(H) + np.triu(H, 1).T
            tau = H @ y + pin.computeCoriolisMatrix(m, d, q, v) @ v + pin.computeGeneralizedGravity(m, d, q)
            V = bank.voltage(tau, v, y)
            a1 = acc(q, v, V)
            q2, v2 = q + dt / 2 * v, v + dt / 2 * a1
            a2 = acc(q2, v2, V)
            q3, v3 = q + dt / 2 * v2, v + dt / 2 * a2
            a3 = acc(q3, v3, V)
            q4, v4 = q + dt * v3, v + dt * a3
            a4 = acc(q4, v4, V)
            q, v = q + dt / 6 * (v + 2 * v2 + 2 * v3 + v4), v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)


def mujoco_runner(jt):
    try:
        import mujoco
    except ImportError:
        return None
    # MuJoCo refuses a massless-inertia moving body: the point-mass torso gets 1e-9 kg m^2.
    xml = urdf_string().replace('ixx="0.0" ixy="0" ixz="0" iyy="0.0" iyz="0" izz="0.0"',
                                'ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"')
    xml = xml.replace('<robot name="biped7">',
                      '<robot name="biped7"><mujoco><compiler discardvisual="true" balanceinertia="false"/></mujoco>')
    model = mujoco.MjModel.from_xml_string(xml)
    bank = MotorBank()
    model.dof_armature[:] = bank.armature
    model.dof_damping[:] = bank.reflected_damping
    model.opt.timestep = float(jt.time[1] - jt.time[0])
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.gravity[:] = [0, 0, -9.8]
    data = mujoco.MjData(model)
    M = np.zeros((model.nv, model.nv))

    def run(steps):
        for _ in range(steps):
            mujoco.mj_resetData(model, data)
            data.qpos[:], data.qvel[:] = jt.q[0], jt.qd[0]
            for k in range(jt.time.size - 1):
                mujoco.mj_forward(model, data)
                mujoco.mj_fullM(model, data, M)
                y = jt.qdd[k] - KV * (data.qvel - jt.qd[k]) - KP * (data.qpos - jt.q[k])
                data.qfrc_applied[:] = M @ y + data.qfrc_bias + model.dof_damping * data.qvel
                mujoco.mj_step(model, data)
        return np.abs(data.qpos - jt.q[-2]).max()

    return run


def main() -> None:
    from biped_pin import walk
    from biped_pin.sim import native
    from biped_pin.sim.held import WeldedPlant

    robot = load_robot()
    refs, jt = thesis_step(robot)
    compiled = native.extension() is not None
    rows = []  # (name, median [s], simulated [s])
    mj = mujoco_runner(jt)
    tm = None
    if mj is not None:  # the end-to-end walk and MuJoCo interleaved: a slower spell hits both alike
        pairs = [(median_time(lambda: walk(robot, 4), 1), median_time(lambda: mj(5), 1)) for _ in range(7)]
        te, tm = (float(np.median([p[i] for p in pairs])) for i in (0, 1))
        ratios = sorted(p[0] / p[1] for p in pairs)
    else:
        te = median_time(lambda: walk(robot, 4), 5)
    rows.append(("walk(load_robot(), 4) end to end (plan, IK, sim, log), 10 s", te, 10.0))
    tep = median_time(lambda: walk(robot, 4, plant=WeldedPlant("python")), 3)
    rows.append(("the same walk, Python loop (engine='python')", tep, 10.0))
    tc = tcf = None
    if compiled:
        tcf = median_time(lambda: ours(robot, jt, 5, "closed-form"), 5)
        rows.append(("simulation loop alone, compiled, closed form: five 2 s steps", tcf, 10.0))
        tc = median_time(lambda: ours(robot, jt, 5, "compiled"), 5)
        rows.append(("simulation loop alone, compiled, libpinocchio ABA: five 2 s steps", tc, 10.0))
    else:
        print("the biped-pin-native extension is not installed: no compiled rows (pip install ./native)")
    tp = median_time(lambda: ours(robot, jt, 5, "python"), 3)
    rows.append(("simulation loop alone, Python reference: five 2 s steps (10 s)", tp, 10.0))
    if mj is not None:
        rows.append(("MuJoCo mj_step RK4, the same law from Python, 10 s", tm, 10.0))
        print(f"MuJoCo run tracks the references: final joint error {mj(1):.1e} rad")
    tn = median_time(lambda: naive(robot, refs, jt, 1), 3)
    rows.append(("naive Pinocchio loop (per-tick IK, C matrix, solve), 2 s", tn, 2.0))
    print(f"machine: {platform.machine()} {platform.processor() or ''}, CPython {platform.python_version()}, "
          f"pinocchio {pin.__version__}, compiled loop {'yes' if compiled else 'no'}")
    ref = tm / 10.0 if tm is not None else tp / 10.0
    what = "MuJoCo" if tm is not None else "Python loop"
    for name, t, sim in rows:
        print(f"{name:<66}: median {t * 1e3:8.1f} ms  ({t / sim * 1e3:7.2f} ms per simulated s, "
              f"{(t / sim) / ref:6.3f} x {what})")
    if tm is not None:
        print(f"end to end / MuJoCo-from-Python, the same 10 s: {te / tm:.3f} (issue 25's target 0.25); "
              f"per interleaved pair {ratios[0]:.3f} to {ratios[-1]:.3f}")
        if tc is not None and tcf is not None:
            print(f"compiled simulation loop / MuJoCo-from-Python: closed form {tcf / tm:.3f}, ABA {tc / tm:.3f} "
                  "(issue target 0.25)")
    if tc is not None and tcf is not None:
        print(f"Python loop / compiled loop: {tp / tcf:.1f}x (closed form), {tp / tc:.1f}x (ABA); "
              f"end to end, Python / compiled: {tep / te:.1f}x")


if __name__ == "__main__":
    main()
