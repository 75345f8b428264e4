"""The registry's robots: loading, masses, standing posture, support polygons."""


import numpy as np
import pinocchio as pin
import pytest

from biped_pin import ModelLoadError
from biped_pin.robot.registry import REGISTRY, list_robots
from biped_pin.robot.registry import load_robot as load_biped

pytest.importorskip("example_robot_data")
FLOATING = ["talos_legs", "g1"]


@pytest.fixture(scope="module", params=FLOATING)
def biped(request):
    return load_biped(request.param)


def test_registry_lists_the_thesis_robot_and_others():
    names = [s.name for s in list_robots()]
    assert names[0] == "thesis" and {"talos_legs", "g1", "bolt"} <= set(names)
    assert not REGISTRY["bolt"][0].walkable and "point feet" in REGISTRY["bolt"][0].why


def test_unknown_robot():
    with pytest.raises(ModelLoadError, match="unknown robot"):
        load_biped("atlas")


@pytest.mark.parametrize("name", ["g1", "bolt"])
def test_mass_agrees_with_an_independent_urdf_parser(name):
    """The registry's model against yourdfpy's reading of the same URDF file: every
    link's mass summed (talos_legs is example-robot-data's reduction of the whole
    Talos file, so it has no file of its own to compare with)."""
    import yourdfpy
    from example_robot_data.robots_loader import ROBOTS

    b = load_biped(name)
    urdf = yourdfpy.URDF.load(ROBOTS[name]().df_path, load_meshes=False, build_scene_graph=False)
    total = sum(link.inertial.mass for link in urdf.robot.links if link.inertial is not None)
    assert b.mass == pytest.approx(total, rel=1e-12)


def test_standing_posture_puts_the_right_sole_flat_at_the_origin(biped):
    m, d = biped.robot.model, biped.robot.data
    pin.framesForwardKinematics(m, d, biped.q0)
    sole = d.oMf[m.getFrameId(biped.spec.right_sole)]
    np.testing.assert_allclose(sole.translation, 0.0, atol=1e-12)
    np.testing.assert_allclose(sole.rotation[2], [0, 0, 1], atol=1e-12)


def test_support_polygons_follow_the_contact_geometry():
    """Talos: its sole rectangle. G1: the hull of the points below its four contact
    spheres' centres, which lie on the sole plane in the standing posture."""
    from biped_pin.robot.erd import foot_spheres

    talos = load_biped("talos_legs")
    np.testing.assert_allclose(np.sort(talos.support_polygon("left")[:, 0]), [-0.1, -0.1, 0.1, 0.1])
    g1 = load_biped("g1")
    m = g1.robot.model
    for leg in ("right", "left"):
        poly = g1.support_polygon(leg)
        assert len(poly) == 4
        centres, radius = foot_spheres(g1.robot, m.frames[m.getFrameId(g1.sole_frame(leg))].parentFrame)
        # The polygon spans the sphere centres, not centres plus a diameter.
        np.testing.assert_allclose(np.ptp(poly, axis=0), np.ptp(centres[:, :2], axis=0), atol=1e-9)
        assert g1.spec.foot_length == pytest.approx(np.ptp(centres[:, 0]), abs=1e-9)


def test_polygon_margin():
    from biped_pin.robot.support import convex_hull, directional_margins, polygon_margin, rectangle

    square = convex_hull(rectangle(0.2, 0.1))
    assert polygon_margin(np.zeros(2), square) == pytest.approx(0.05)
    assert polygon_margin(np.array([0.15, 0.0]), square) == pytest.approx(-0.05)
    sag, lat = directional_margins(np.array([0.02, -0.03]), square)
    assert sag == pytest.approx(0.08) and lat == pytest.approx(0.02)
    # A triangle: the distance to its hypotenuse x + y = 1 from (0.25, 0.25) is 0.5 / sqrt(2).
    tri = convex_hull([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.2, 0.2]])
    assert len(tri) == 3
    assert polygon_margin(np.array([0.25, 0.25]), tri) == pytest.approx(0.25)
    assert polygon_margin(np.array([0.45, 0.45]), tri) == pytest.approx(0.1 / np.sqrt(2))
