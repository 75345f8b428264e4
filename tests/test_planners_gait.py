"""One step's references from the plan and the gait."""



import numpy as np
import pytest

from biped_pin.planners import (
    Gait,
    InvalidDesign,
    UnreachableStep,
    step_references,
)


def test_step_references(plan):
    refs = step_references(Gait(), plan)
    cog, foot = refs.cog, refs.foot
    assert cog[0].shape == (plan.time.size, 4) and foot[0].shape == (plan.time.size, 3)
    np.testing.assert_allclose(foot[0][[0, -1], 0], [-0.15, 0.15], atol=1e-15)
    assert foot[0][:, 1].max() == pytest.approx(0.04, abs=1e-9)
    np.testing.assert_array_equal(cog[2][:, 0], plan.xdd_cg)


def test_step_longer_than_the_legs_is_refused(plan):
    with pytest.raises(UnreachableStep, match="leg reaches"):
        step_references(Gait(step_length=1.0, foot_start=-0.5), plan)


def test_bad_gait_value_is_named():
    with pytest.raises(InvalidDesign, match="duration"):
        Gait(duration=-2.0)
