"""The MuJoCo contact plant for floating-base robots (Talos legs, G1), against Pinocchio and physics."""

import numpy as np
import pinocchio as pin
import pytest

mujoco = pytest.importorskip("mujoco")
pytest.importorskip("example_robot_data")

from biped_pin import Criteria, InvalidParameter, load_robot, walk  # noqa: E402
from biped_pin.sim.contact_floating import FloatingContactPlant, StateMap  # noqa: E402
from biped_pin.sim.factory import get_plant  # noqa: E402


@pytest.fixture(scope="module")
def talos():
    return load_robot("talos_legs")


@pytest.fixture(scope="module")
def g1():
    return load_robot("g1")


def random_state(b, rng):
    q = pin.randomConfiguration(b.model, -np.ones(b.model.nq), np.ones(b.model.nq))
    q[:3] = rng.uniform(-0.5, 0.5, 3)
    return q, rng.uniform(-1, 1, b.model.nv)


@pytest.mark.parametrize("name", ["talos_legs", "g1"])
def test_the_state_map_puts_every_sole_where_pinocchio_does(name, request):
    """At random states, MuJoCo's sole sites (position, orientation) and their velocities
    are Pinocchio's forward kinematics of the mapped state: the free flyer's quaternion
    order and velocity frames, and the joints matched by name."""
    b = request.getfixturevalue("talos" if name == "talos_legs" else "g1")
    model, data = FloatingContactPlant().build(b, 1e-3)
    smap = StateMap(b.model, model)
    d = b.model.createData()
    rng = np.random.default_rng(3)
    for _ in range(4):
        q, v = random_state(b, rng)
        smap.to_mujoco(q, data.qpos)
        R = pin.Quaternion(q[3:7]).toRotationMatrix()
        data.qvel[:3] = R @ v[:3]  # MuJoCo: world linear velocity, body angular velocity
        data.qvel[3:6] = v[3:6]
        data.qvel[smap.mj_v] = v[smap.pin_v]
        mujoco.mj_forward(model, data)
        q2, v2 = smap.to_pin(data.qpos, data.qvel, data.xmat[model.body("base").id].reshape(3, 3))
        np.testing.assert_allclose(q2, q, atol=1e-15)
        np.testing.assert_allclose(v2, v, atol=1e-14)
        pin.forwardKinematics(b.model, d, q, v)
        for leg in ("right", "left"):
            fid = b.model.getFrameId(b.sole_frame(leg))
            P = pin.updateFramePlacement(b.model, d, fid)
            s = model.site(f"{leg}_sole").id
            np.testing.assert_allclose(data.site_xpos[s], P.translation, atol=1e-12)
            np.testing.assert_allclose(data.site_xmat[s].reshape(3, 3), P.rotation, atol=1e-12)
            vel = np.zeros(6)
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, s, vel, 0)  # world frame
            lin = pin.getFrameVelocity(b.model, d, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).linear
            np.testing.assert_allclose(vel[3:], lin, atol=1e-11)


def test_same_mass_matrix_as_pinocchio(talos):
    """The joint block of MuJoCo's mass matrix is Pinocchio's CRBA, both with the SRDF's
    rotor inertias (Pinocchio's CRBA adds ``model.armature``, MuJoCo its ``dof_armature``)."""
    assert talos.model.armature[6:].min() > 0
    model, data = FloatingContactPlant().build(talos, 1e-3)
    smap = StateMap(talos.model, model)
    q, _ = random_state(talos, np.random.default_rng(4))
    smap.to_mujoco(q, data.qpos)
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    H = pin.crba(talos.model, talos.model.createData(), q)
    H = np.triu(H) + np.triu(H, 1).T
    np.testing.assert_allclose(M[np.ix_(smap.mj_v, smap.mj_v)], H[np.ix_(smap.pin_v, smap.pin_v)], atol=1e-9)
    assert model.body_mass.sum() == pytest.approx(talos.mass, rel=1e-12)


def test_g1s_soles_are_its_collision_spheres(g1):
    """Four sphere geoms per foot, whose lowest points are the support polygon's corners."""
    model, data = FloatingContactPlant().build(g1, 1e-3)
    smap = StateMap(g1.model, model)
    smap.to_mujoco(g1.q0, data.qpos)
    mujoco.mj_forward(model, data)
    s = model.site("right_sole").id
    R, p = data.site_xmat[s].reshape(3, 3), data.site_xpos[s]
    spheres = [g for g in range(model.ngeom) if model.geom(g).name.startswith("right_sole_")]
    assert len(spheres) == 4
    low = np.array([R.T @ (data.geom_xpos[g] - p) - [0, 0, model.geom_size[g, 0]] for g in spheres])
    np.testing.assert_allclose(low[:, 2], 0.0, atol=1e-3)
    poly = g1.support_polygon("right")
    for corner in poly:
        assert np.min(np.linalg.norm(low[:, :2] - corner, axis=1)) < 1e-9


def test_a_floating_robot_has_no_planar_contact_plant():
    with pytest.raises(InvalidParameter, match="contact-3d"):
        get_plant("contact-planar", "floating")
    assert isinstance(get_plant("contact-3d", "floating", 0.6), FloatingContactPlant)


def test_talos_walks_on_a_real_floor(talos):
    """Two steps of Talos legs with MuJoCo's contacts: the verdict is walks, its CoP
    margins positive, and in double support each foot's own CoP lies in its sole."""
    log = walk(talos, 2, controller="ct", plant="contact-3d")
    assert log.verdict == "walks", log.verdict_line()
    assert log.plant == "contact-3d"
    assert log.min_margin("zmp")[0] > 0.002
    ds = (log.phase == "ds") & np.isfinite(log.sole_cop).all(axis=(1, 2))
    assert ds.sum() > 1000
    for j, leg in enumerate(("right", "left")):
        T = log.sole_placement[ds, j]
        local = np.einsum("ni,nij->nj", log.sole_cop[ds, j] - T[:, :3, 3], T[:, :3, :3])
        poly = talos.support_polygon(leg)
        # 0.1 mm: MuJoCo's soft floor lets a landing sole's corner sink a fraction of a
        # millimetre below z = 0, the plane the CoP is taken on (seen: 7 um past a corner).
        assert np.all(np.abs(local[:, 0]) <= poly[:, 0].max() + 1e-4)
        assert np.all(np.abs(local[:, 1]) <= poly[:, 1].max() + 1e-4)
        assert np.percentile(np.abs(local[:, 0]), 50) < 0.5 * poly[:, 0].max()  # mostly well inside
    # Both feet carry load in double support, each somewhere else: a real split, not one foot.
    assert np.median(log.sole_force[ds, :, 2].min(axis=1)) > 0.1 * talos.mass * 9.81
    # The per-foot CoPs reassemble the ZMP: sum of F_z p over the feet / total F_z.
    fz = log.sole_force[ds, :, 2]
    zmp = (fz[:, :, None] * log.sole_cop[ds]).sum(axis=1) / fz.sum(axis=1)[:, None]
    np.testing.assert_allclose(zmp[:, :2], log.zmp[ds, :2], atol=1e-9)


def test_g1_tips_over_the_heel_the_plan_passes(g1):
    """G1's plan passes its sole hull's heel at the start of single support (-4.4 mm, the
    constrained plant's inference): on MuJoCo's floor the right foot really rolls over it.
    Before that the left sole, unloading in the 2 s double support, turns on the floor
    (27 mrad, 5 mm at a corner by 1.754 s): the walk's verdict; the heel is seen with the
    slip's distance lifted."""
    first = walk(g1, 1, controller="ct", plant="contact-3d")
    assert first.verdict == "slips" and first.verdict_detail.startswith("left sole in double support"), \
        first.verdict_line()
    assert 1.5 < first.verdict_time < 2.0
    log = walk(g1, 1, controller="ct", plant="contact-3d", criteria=Criteria(slip_distance=0.05))
    assert log.verdict in ("tips", "diverged")
    assert "right sole, heel" in log.verdict_detail
    t_tip = float(log.verdict_detail.split("tips at t = ")[1].split(" s")[0]) if log.verdict == "diverged" \
        else log.verdict_time
    assert 2.0 < t_tip < 2.5  # after the first double support (2 s), in the single support
