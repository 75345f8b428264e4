import math

import pytest

from biped_pin import THESIS_PARAMS, BipedError, BipedParams, InvalidParameter, Link


def test_table_2_1_values():
    p = THESIS_PARAMS
    assert (p.shin.mass, p.shin.length, p.shin.com, p.shin.iyy) == (1.25, 0.3, 0.143, 0.0136)
    assert (p.pelvis.mass, p.pelvis.length, p.pelvis.ixx, p.pelvis.iyy, p.pelvis.izz) == (3.0, 0.0835, 0.014, 0.0114, 0.024)
    assert p.torso.is_point_mass and p.torso.mass == 8.0 and p.torso.length == 0.15
    assert (p.foot.length, p.foot.com) == (0.0545, 0.0241)
    assert p.gravity == 9.8
    # Table 3.1: M = 16.5 kg is the whole robot, both feet included.
    assert math.isclose(p.total_mass, 16.5, rel_tol=1e-15)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(mass=0.0), "mass = 0.0 kg, expected mass > 0"),
        (dict(mass=-1.0), "expected mass > 0"),
        (dict(length=0.0), "expected length > 0"),
        (dict(com=0.5), "outside the link"),
        (dict(com=-0.01), "outside the link"),
        (dict(ixx=-1e-3), "negative moment"),
        (dict(ixx=0.1, iyy=0.01, izz=0.01), "triangle inequality"),
        (dict(mass=float("nan")), "not a finite number"),
    ],
)
def test_bad_link_is_a_typed_error_naming_link_and_rule(kwargs, words):
    base = dict(name="thigh", mass=1.0, length=0.3, com=0.1, ixx=0.01, iyy=0.01, izz=0.001)
    base.update(kwargs)
    with pytest.raises(InvalidParameter) as err:
        Link(**base)
    assert "'thigh'" in str(err.value) and words in str(err.value)
    assert isinstance(err.value, ValueError) and isinstance(err.value, BipedError)


def test_point_mass_is_allowed():
    assert Link("torso", 8.0, 0.15, 0.15, 0.0, 0.0, 0.0).is_point_mass


@pytest.mark.parametrize("field, value", [("gravity", -1.0), ("foot_length", 0.0), ("foot_width", -0.1)])
def test_bad_robot_level_parameter(field, value):
    with pytest.raises(InvalidParameter, match=field):
        BipedParams(**{field: value})


def test_params_are_frozen():
    with pytest.raises(AttributeError):
        THESIS_PARAMS.gravity = 1.0  # type: ignore[misc]
