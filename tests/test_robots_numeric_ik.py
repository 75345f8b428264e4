"""Numerical IK on frame and CoM tasks: damped least squares and pink."""


import numpy as np
import pinocchio as pin
import pytest

from biped_pin import UnreachableTarget
from biped_pin.kinematics.closed_form import solve_ik
from biped_pin.kinematics.numeric import solve_numeric_ik
from biped_pin.kinematics.tasks import single_support_tasks, thesis_tasks
from biped_pin.robot.pendulum import com_height
from biped_pin.robot.registry import load_robot as load_biped
from tests.helpers import require_extension

pytest.importorskip("example_robot_data")
FLOATING = ["talos_legs", "g1"]


@pytest.fixture(scope="module", params=FLOATING)
def biped(request):
    return load_biped(request.param)


def test_numeric_ik_reaches_planned_references(biped):
    """A middle step's references (CoM swept over the stance foot at a walking height
    5 cm below standing, swing sole on the parabola) are reached to 1e-6, sample by
    sample. (At the standing height G1's nearly straight legs cannot carry the CoM
    over one foot: the IK says so, with the task and the residual.)"""
    from biped_pin.planners import line, swing_height

    m, d = biped.robot.model, biped.robot.data
    pin.framesForwardKinematics(m, d, biped.q0)
    sw0 = d.oMf[m.getFrameId(biped.spec.left_sole)].copy()
    h = com_height(biped) - 0.05
    t = np.linspace(0, 2.0, 21)
    cx = line(t, 2.0, -0.05, 0.05)[0]
    fx = line(t, 2.0, -0.1, 0.1)[0]
    fz = swing_height(t, 2.0, 0.0, 0.0, 0.04)[0]
    q = biped.q0
    for k in range(t.size):
        target = pin.SE3(sw0.rotation, np.array([fx[k], sw0.translation[1], fz[k]]))
        q, _ = solve_numeric_ik(biped.robot, single_support_tasks(biped, [cx[k], 0.0, h], target), q, tol=1e-9)
        pin.framesForwardKinematics(m, d, q)
        np.testing.assert_allclose(pin.centerOfMass(m, d, q), [cx[k], 0.0, h], atol=1e-6)
        np.testing.assert_allclose(d.oMf[m.getFrameId(biped.spec.left_sole)].translation, target.translation, atol=1e-6)
        assert np.all(q[7:] >= m.lowerPositionLimit[7:] - 1e-12) and np.all(q[7:] <= m.upperPositionLimit[7:] + 1e-12)


def test_numeric_ik_reports_unreachable(biped):
    m, d = biped.robot.model, biped.robot.data
    pin.framesForwardKinematics(m, d, biped.q0)
    far = d.oMf[m.getFrameId(biped.spec.left_sole)].copy()
    far.translation = far.translation + np.array([3.0, 0, 0])
    # Which task is left with the largest residual depends on the floating-point
    # path the iterations take (another CPU, another BLAS); what must hold on any
    # machine is the typed error, a task named with its residual, and the reason.
    with pytest.raises(UnreachableTarget, match=r"task '.+' still misses by .* out of reach"):
        solve_numeric_ik(biped.robot, single_support_tasks(biped, [0.0, 0.0, com_height(biped)], far), biped.q0,
                         max_iter=60)


def test_thesis_robot_generic_ik_equals_closed_form(robot):
    """The thesis step's references solved by DLS give the closed form's joints."""
    from biped_pin.sim.welded import thesis_step

    refs, jt = thesis_step(robot)
    b = load_biped("thesis")
    q = robot.q0.copy()
    for k in range(0, refs.time.size, 100):
        c, f = refs.cog[0][k], refs.foot[0][k]
        q, _ = solve_numeric_ik(b.robot, thesis_tasks(c[:3], c[3], f[:2], f[2]), q, tol=1e-12)
        np.testing.assert_allclose(q, jt.q[k], atol=1e-9)
    closed = solve_ik(refs.cog[0][-1, :3], refs.foot[0][-1, :2]).q
    np.testing.assert_allclose(q, closed, atol=1e-9)


def test_pink_provider_gives_the_dls_plan_on_talos():
    """Talos's legs with the stance sole, the swing sole, the CoM and the base
    orientation as tasks are exactly determined: both IK providers must find the
    same joints (each to its 1e-7 tolerance)."""
    pytest.importorskip("pink")
    from dataclasses import replace

    from biped_pin.gait.engine import plan

    b = load_biped("talos_legs")
    ours, _ = plan(b, 1)
    theirs, _ = plan(replace(b, ik="pink"), 1)
    for a, c in zip(ours, theirs):
        np.testing.assert_allclose(c.reference.q, a.reference.q, atol=1e-6)


def _step_tasks(biped, n=41):
    """The task lists of a middle step, sample by sample (as the planner builds them)."""
    from biped_pin.planners import line, swing_height

    m, d = biped.robot.model, biped.robot.data
    pin.framesForwardKinematics(m, d, biped.q0)
    sw0 = d.oMf[m.getFrameId(biped.spec.left_sole)].copy()
    h = com_height(biped) - 0.05
    t = np.linspace(0, 2.0, n)
    cx, fx = line(t, 2.0, -0.05, 0.05)[0], line(t, 2.0, -0.1, 0.1)[0]
    fz = swing_height(t, 2.0, 0.0, 0.0, 0.04)[0]
    return [single_support_tasks(biped, [cx[k], 0.0, h],
                                 pin.SE3(sw0.rotation, np.array([fx[k], sw0.translation[1], fz[k]])))
            for k in range(n)]


@pytest.fixture(scope="module")
def compiled_ik():
    from biped_pin.kinematics.numeric import compiled_ik

    require_extension(compiled_ik())


def test_the_compiled_ik_sequence_is_the_python_solvers(biped, compiled_ik):
    """The extension's damped least squares over a step's samples, warm-started sample
    after sample, against solve_numeric_ik called in turn: the same configurations to
    1e-12 (the same iterations; LAPACK's and Eigen's LU round differently)."""
    from biped_pin.kinematics.numeric import solve_numeric_ik_sequence

    tasks = _step_tasks(biped)
    ref = solve_numeric_ik_sequence(biped.robot, tasks, biped.q0, tol=1e-9, compiled=False)
    out = solve_numeric_ik_sequence(biped.robot, tasks, biped.q0, tol=1e-9, compiled=True)
    assert out.shape == ref.shape
    assert np.abs(out - ref).max() <= 1e-12


def test_the_compiled_ik_sequence_reports_the_sample_it_cannot_reach(biped, compiled_ik):
    from biped_pin.kinematics.numeric import solve_numeric_ik_sequence

    tasks = _step_tasks(biped, 5)
    m, d = biped.robot.model, biped.robot.data
    far = d.oMf[m.getFrameId(biped.spec.left_sole)].copy()
    far.translation = far.translation + np.array([3.0, 0, 0])
    tasks[3] = single_support_tasks(biped, [0.0, 0.0, com_height(biped)], far)
    with pytest.raises(UnreachableTarget, match=r"in 60 iterations: task '.+' still misses by .* out of reach"):
        solve_numeric_ik_sequence(biped.robot, tasks, biped.q0, max_iter=60, compiled=True)
