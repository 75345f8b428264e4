"""Closed-form IK against Pinocchio damped least squares (CLIK), same accuracy.

Run: ``.venv/bin/python benchmarks/bench_ik.py``. Prints medians and ratios.
"""

from __future__ import annotations

import platform
import statistics

import numpy as np
import pinocchio as pin
from _timing import median_time

from biped_pin import load_robot
from biped_pin.kinematics.closed_form import solve_ik, task_position

TOL = 1e-12


def targets(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q0 = load_robot().q0
    Q = q0 + rng.uniform(-0.15, 0.15, (n, 7))
    return task_position(Q)


def make_dls(robot):
    m, d = robot.model, robot.data
    torso, sole = m.getFrameId("torso_cog"), m.getFrameId("swing_sole")
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def task(q):
        pin.forwardKinematics(m, d, q)
        c = pin.updateFramePlacement(m, d, torso).translation
        f = pin.updateFramePlacement(m, d, sole)
        return np.array([c[0], c[1], c[2], q[0] + q[1] + q[2], f.translation[0], f.translation[2],
                         np.arctan2(f.rotation[0, 2], f.rotation[0, 0])])

    def jac(q):
        pin.computeJointJacobians(m, d, q)
        Jc = pin.getFrameJacobian(m, d, torso, frame)
        Jf = pin.getFrameJacobian(m, d, sole, frame)
        return np.vstack([Jc[:3], [1, 1, 1, 0, 0, 0, 0], Jf[[0, 2, 4]]])

    def solve(x, q_start, damping=1e-10, max_iter=100):
        q = q_start.copy()
        for it in range(max_iter):
            e = x - task(q)
            if np.abs(e).max() < TOL:
                return q, it
            J = jac(q)
            q = q + J.T @ np.linalg.solve(J @ J.T + damping * np.eye(7), e)
        raise RuntimeError("DLS did not converge")

    return solve


def api_floor(cog, foot, torso_pitch=0.0, foot_pitch=0.0):
    """What any scalar call behind solve_ik's Python API costs before the closed form: read and
    check the numbers, build the IKSolution (no arithmetic of the IK itself)."""
    import math

    from biped_pin.kinematics.closed_form import WALKING, IKSolution

    a, b, c = map(float, cog.tolist() if isinstance(cog, np.ndarray) else cog)  # as solve_ik reads them
    d, e = map(float, foot.tolist() if isinstance(foot, np.ndarray) else foot)
    if not math.isfinite(a + b + c + d + e + float(torso_pitch) + float(foot_pitch)):
        raise ValueError("non-finite")
    return IKSolution(q=np.array([a, b, c, d, e, 0.0, 0.0]), branches=WALKING, reachable=np.bool_(True))


def main() -> None:
    robot = load_robot()
    dls = make_dls(robot)
    X = targets(100_000)
    cog, foot, phx, php = X[:, :3], X[:, 4:6], X[:, 3], X[:, 6]

    n_scalar = 2000
    t_scalar = median_time(lambda: [solve_ik(cog[i], foot[i], phx[i], php[i]) for i in range(n_scalar)], 5) / n_scalar
    t_floor = median_time(lambda: [api_floor(cog[i], foot[i], phx[i], php[i]) for i in range(n_scalar)], 5) / n_scalar
    t_batch = median_time(lambda: solve_ik(cog, foot, phx, php), 7)
    n_dls = 300
    iters = []

    def run_dls():
        iters.clear()
        for i in range(n_dls):
            _, it = dls(X[i], robot.q0)
            iters.append(it)

    t_dls = median_time(run_dls, 3) / n_dls
    sol = solve_ik(cog[:n_dls], foot[:n_dls], phx[:n_dls], php[:n_dls]).q
    err = np.abs(task_position(sol) - X[:n_dls]).max()

    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} "
          f"{platform.python_version()}, numpy {np.__version__}, pinocchio {pin.__version__}")
    print(f"closed-form IK, scalar call     : median {t_scalar * 1e6:9.2f} us per target")
    print(f"the Python API's floor per call : median {t_floor * 1e6:9.2f} us (checks and the result object)")
    print(f"closed-form IK, batch of 1e5    : median {t_batch * 1e3:9.2f} ms ({t_batch / 1e5 * 1e9:.0f} ns per target)")
    print(f"Pinocchio DLS (CLIK) to {TOL:g}  : median {t_dls * 1e6:9.2f} us per target "
          f"({statistics.median(iters)} iterations median)")
    print(f"closed-form max task error {err:.1e} (DLS stops at {TOL:g})")
    print(f"ratio DLS / closed-form scalar  : {t_dls / t_scalar:8.1f} x")
    print(f"ratio DLS / closed-form batched : {t_dls / (t_batch / 1e5):8.1f} x")
    print(f"ratio DLS / the API floor       : {t_dls / t_floor:8.1f} x (the most any scalar call could reach)")


if __name__ == "__main__":
    main()
