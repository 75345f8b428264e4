import os
import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from biped_pin import JOINT_NAMES, URDF_PATH, ModelLoadError, load_robot, urdf_string, write_urdf
from biped_pin.kinematics.forward import cog_position, swing_foot_pose
from biped_pin.robot.thesis import INITIAL_STATE_AS_PRINTED


def test_committed_urdf_is_what_the_generator_writes():
    assert URDF_PATH.read_text(encoding="utf-8") == urdf_string()


def test_urdf_validates_with_yourdfpy():
    robot = yourdfpy.URDF.load(str(URDF_PATH), load_meshes=False, build_scene_graph=True)
    assert robot.validate()
    assert [j for j in robot.actuated_joint_names] == list(JOINT_NAMES)


def _check_urdf_binary() -> Path:
    prefix = Path(pin.__file__).resolve()
    for parent in prefix.parents:
        candidate = parent / "cmeel.prefix" / "bin" / "check_urdf"
        if candidate.is_file():
            return candidate
    pytest.fail("check_urdf not found in the pin wheel's cmeel.prefix")


def test_urdf_validates_with_urdfdom_check_urdf():
    exe = _check_urdf_binary()
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = f"{exe.parent.parent / 'lib'}:{env.get('LD_LIBRARY_PATH', '')}"
    out = subprocess.run([str(exe), str(URDF_PATH)], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert "Successfully Parsed XML" in out.stdout
    assert "root Link: stance_foot" in out.stdout


def test_model_has_the_thesis_joints_and_masses(robot):
    m = robot.model
    assert tuple(m.names[1:]) == JOINT_NAMES and m.nq == m.nv == 7
    masses = [inertia.mass for inertia in m.inertias]
    assert masses == pytest.approx([0.25, 1.25, 1.25, 3.0, 8.0, 1.25, 1.25, 0.25], rel=1e-15)
    assert sum(masses) == pytest.approx(16.5, rel=1e-15)
    np.testing.assert_allclose(m.gravity.linear, [0, 0, -9.8])


def test_generated_and_committed_models_agree(robot):
    other = load_robot(params=robot.params)
    q = np.random.default_rng(1).uniform(-1, 1, 7)
    np.testing.assert_allclose(pin.crba(other.model, other.data, q), pin.crba(robot.model, robot.data, q), atol=1e-15)


def test_initial_state_reading():
    """(4.15) as printed violates (2.38); read with q4 last it satisfies (2.37), (2.38)."""
    robot = load_robot()
    qp = INITIAL_STATE_AS_PRINTED
    assert abs(qp[4] + qp[5] + qp[6]) == pytest.approx(0.22)  # (2.38) broken as printed
    q = robot.q0
    assert q[4] + q[5] + q[6] == 0.0  # (2.38)
    assert abs(q[2] + q[0] + q[1]) < 0.005  # (2.37), to the printed 2-digit rounding
    foot = swing_foot_pose(robot, q)
    assert abs(foot.translation[2]) < 1e-3  # swing sole on the floor: double support
    # Flat but for the 2-digit rounding of q3: its pitch is q1 + q2 + q3 = -0.003 rad.
    pitch = q[0] + q[1] + q[2] + q[4] + q[5] + q[6]
    assert pitch == pytest.approx(-0.003, abs=1e-12)
    np.testing.assert_allclose(foot.rotation, pin.utils.rotate("y", pitch), atol=1e-15)
    assert foot.translation[0] == pytest.approx(-0.088, abs=1e-3)
    cog = cog_position(robot, q)
    assert cog[1] == pytest.approx(0.0835)  # torso over the pelvis centre (q4 = 0)
    # As printed, the swing sole would be tilted by 0.22 rad and off the floor.
    tilted = swing_foot_pose(robot, qp)
    assert abs(tilted.translation[2]) > 0.01


def test_missing_urdf_is_a_typed_error(tmp_path):
    with pytest.raises(ModelLoadError, match="does not exist"):
        load_robot(tmp_path / "nope.urdf")


def test_malformed_urdf_is_a_typed_error(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>", encoding="utf-8")
    with pytest.raises(ModelLoadError, match="not a valid URDF"):
        load_robot(bad)


def test_wrong_robot_is_a_typed_error(tmp_path):
    other = tmp_path / "other.urdf"
    other.write_text(urdf_string().replace("swing_knee", "left_knee"), encoding="utf-8")
    with pytest.raises(ModelLoadError, match="expected the thesis's seven joints"):
        load_robot(other)


def test_write_urdf_is_whole_and_loadable(tmp_path, generic_params):
    path = write_urdf(tmp_path / "sub" / "variant.urdf", generic_params)
    assert [p.name for p in path.parent.iterdir()] == ["variant.urdf"]  # no temp file left
    robot = load_robot(path)
    assert sum(i.mass for i in robot.model.inertias) == pytest.approx(generic_params.total_mass)


def test_summary_command_runs():
    from tests.helpers import run_cli

    out = run_cli("summary")
    assert out.returncode == 0, out.stderr
    assert "total mass 16.500 kg" in out.stdout
