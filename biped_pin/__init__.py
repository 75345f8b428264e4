"""biped-pin: gait studies of the seven-joint biped of Pliego Jiménez (UNAM, 2010), and of other bipeds.

The public API is re-exported here and loaded on first use (PEP 562), so that
``import biped_pin.planners`` stays pure numerics (no Pinocchio) and the
command line starts fast.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

_EXPORTS: dict[str, str] = {
    # exceptions
    "BipedError": "biped_pin.errors",
    "InvalidDesign": "biped_pin.errors",
    "InvalidInput": "biped_pin.errors",
    "InvalidParameter": "biped_pin.errors",
    "ModelLoadError": "biped_pin.errors",
    "SingularConfiguration": "biped_pin.errors",
    "UnreachableStep": "biped_pin.errors",
    "UnreachableTarget": "biped_pin.errors",
    # the robot
    "BipedParams": "biped_pin.robot.params",
    "JOINT_NAMES": "biped_pin.robot.params",
    "Link": "biped_pin.robot.params",
    "THESIS_PARAMS": "biped_pin.robot.params",
    "URDF_PATH": "biped_pin.robot.urdf",
    "urdf_string": "biped_pin.robot.urdf",
    "write_urdf": "biped_pin.robot.urdf",
    "INITIAL_STATE": "biped_pin.robot.thesis",
    "BipedRobot": "biped_pin.robot.thesis",
    "load_robot": "biped_pin.robot.registry",
    "list_robots": "biped_pin.robot.registry",
    "FloatingBiped": "biped_pin.robot.registry",
    "Biped": "biped_pin.robot.interface",
    "BipedSpec": "biped_pin.robot.interface",
    # kinematics
    "IKSolution": "biped_pin.kinematics.closed_form",
    "solve_ik": "biped_pin.kinematics.closed_form",
    # control and simulation
    "ComputedTorque": "biped_pin.control",
    "PD": "biped_pin.control",
    "PDGravity": "biped_pin.control",
    "PID": "biped_pin.control",
    "Controller": "biped_pin.control",
    "thesis_controllers": "biped_pin.control",
    "MotorBank": "biped_pin.sim.motor",
    "IdealActuators": "biped_pin.sim.motor",
    "simulate": "biped_pin.sim.welded",
    "simulate_step": "biped_pin.sim.welded",
    "thesis_step": "biped_pin.sim.welded",
    "PLANTS": "biped_pin.sim.factory",
    "WeldedPlant": "biped_pin.sim.held",
    "ConstrainedPlant": "biped_pin.sim.held",
    "IdealPlant": "biped_pin.sim.held",
    "ContactPlant": "biped_pin.sim.contact",
    "FloatingContactPlant": "biped_pin.sim.contact_floating",
    "SlotineLi": "biped_pin.control.adaptive",
    "Criteria": "biped_pin.gait.verdict",
    # identification
    "identify": "biped_pin.ident.identify",
    "Identification": "biped_pin.ident.identify",
    "base_parameters": "biped_pin.ident.base",
    "exciting_log": "biped_pin.ident.excitation",
    "optimise_excitation": "biped_pin.ident.optimal_excitation",
    # walks and studies
    "plan": "biped_pin.gait.engine",
    "expand": "biped_pin.study.space",
    "sweep": "biped_pin.study.sweep",
    "largest_push": "biped_pin.study.push_limit",
    "PushLimit": "biped_pin.study.push_limit",
    "WalkGait": "biped_pin.gait.params",
    "WalkLog": "biped_pin.gait.log",
    "walk": "biped_pin.gait.engine",
    "default_gait": "biped_pin.gait.engine",
    "default_controller": "biped_pin.gait.engine",
    "walk_to": "biped_pin.gait.engine",
}

__all__ = sorted([*_EXPORTS, "__version__"])


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'biped_pin' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__


if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from biped_pin.errors import (  # noqa: F401
        BipedError,
        InvalidDesign,
        InvalidInput,
        InvalidParameter,
        ModelLoadError,
        SingularConfiguration,
        UnreachableStep,
        UnreachableTarget,
    )
