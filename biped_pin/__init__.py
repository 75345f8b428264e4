"""biped-pin: gait studies of the seven-joint biped of Pliego Jiménez (UNAM, 2010)."""

from biped_pin.errors import (
    BipedError,
    InvalidInput,
    InvalidParameter,
    ModelLoadError,
    SingularConfiguration,
    UnreachableTarget,
)
from biped_pin.ik import IKSolution, solve_ik
from biped_pin.model import INITIAL_STATE, BipedRobot, load_robot
from biped_pin.params import JOINT_NAMES, THESIS_PARAMS, BipedParams, Link
from biped_pin.simulate import simulate_step, thesis_step
from biped_pin.urdf import URDF_PATH, urdf_string, write_urdf
from biped_pin.walk import WalkGait, WalkLog, walk, walk_to

__version__ = "0.1.0"

__all__ = [
    "INITIAL_STATE",
    "JOINT_NAMES",
    "THESIS_PARAMS",
    "URDF_PATH",
    "BipedError",
    "BipedParams",
    "BipedRobot",
    "IKSolution",
    "InvalidInput",
    "InvalidParameter",
    "Link",
    "ModelLoadError",
    "SingularConfiguration",
    "UnreachableTarget",
    "WalkGait",
    "WalkLog",
    "__version__",
    "load_robot",
    "simulate_step",
    "solve_ik",
    "thesis_step",
    "urdf_string",
    "walk",
    "walk_to",
    "write_urdf",
]
