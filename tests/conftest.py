import numpy as np
import pytest

from biped_pin import BipedParams, Link, load_robot
from biped_pin.planners import SpringFootPendulum, observer_gains, plan_cog_x, state_feedback_gains

N_CONFIGS = 200


def random_params(rng: np.random.Generator) -> BipedParams:
    """Generic parameters: every link different, so index and mass slips show."""

    def link(name: str, length: float) -> Link:
        a, b = rng.uniform(0.001, 0.03, 2)
        return Link(name, rng.uniform(0.3, 4.0), length, rng.uniform(0.1, 0.9) * length,
                    a, b, rng.uniform(abs(a - b), a + b))

    return BipedParams(
        shin=link("shin", rng.uniform(0.2, 0.45)),
        thigh=link("thigh", rng.uniform(0.2, 0.45)),
        pelvis=link("pelvis", rng.uniform(0.05, 0.12)),
        torso=Link("torso", rng.uniform(3.0, 12.0), 0.2, 0.2, 0.0, 0.0, 0.0),
        foot=link("foot", rng.uniform(0.03, 0.08)),
        gravity=rng.uniform(5.0, 12.0),
    )


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def generic_params():
    return random_params(np.random.default_rng(20100))


@pytest.fixture(scope="session")
def generic_robot(generic_params):
    return load_robot(params=generic_params)


@pytest.fixture(scope="session")
def configs():
    rng = np.random.default_rng(7)
    return rng.uniform(-np.pi, np.pi, (N_CONFIGS, 7)), rng.uniform(-3.0, 3.0, (N_CONFIGS, 7))


@pytest.fixture(scope="session")
def pendulum():
    return SpringFootPendulum()


@pytest.fixture(scope="session")
def design(pendulum):
    return state_feedback_gains(pendulum), observer_gains(pendulum)


@pytest.fixture(scope="session")
def plan(pendulum, design):
    return plan_cog_x(pendulum, *design)


@pytest.fixture(scope="session")
def walk4(robot):
    """The default 4-step thesis walk (computed torque, welded plant, judged sagittally), computed once."""
    from biped_pin import walk
    from tests.helpers import SAGITTAL

    return walk(robot, 4, criteria=SAGITTAL)
