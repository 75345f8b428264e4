"""The sample space of a sweep: its parameters, their checks, and its expansion into samples.

Every value is checked as :func:`~biped_pin.gait.engine.walk` would check it, and each
sample's size, double supports, push and law against its robot and plant, before any
walk runs (:func:`expand`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace
from typing import Any

from biped_pin.errors import InvalidParameter
from biped_pin.study.sample_values import GAIT_KEYS, gait_values, push_value

PENDULUM_KEYS = {"spring_stiffness": "spring_stiffness", "pendulum_length": "length", "foot_inertia": "foot_inertia"}
ROBOT_KEYS = {"torso_mass": ("torso", "mass"), "shin_mass": ("shin", "mass"), "thigh_mass": ("thigh", "mass"),
              "pelvis_mass": ("pelvis", "mass"), "foot_mass": ("foot", "mass"), "shin_length": ("shin", "length"),
              "thigh_length": ("thigh", "length")}
CONTROL_KEYS = ("controller", "omega", "omega_i", "k_dcm")
RUN_KEYS = ("n_steps", "dt", "poles", "observer_poles", "plant", "friction", "judge", "robot", "planner", "engine",
            "push")
PARAMETERS = frozenset((*GAIT_KEYS, *PENDULUM_KEYS, *ROBOT_KEYS, *CONTROL_KEYS, *RUN_KEYS))
"""Every parameter a sample may set."""

DEFAULTS: dict[str, Any] = {"n_steps": 2, "dt": 1e-3}
"""What a sample takes when its space does not say; its ``controller`` when unset is the
walk's default (:func:`~biped_pin.gait.engine.default_controller`: ``"ct"`` for the thesis
robot, ``"wbc"`` for a floating robot on MuJoCo's floor, ``"ct"`` in the plants that hold
its soles)."""

def _choices(name: str) -> list[str] | None:
    """The values a named-choice parameter takes (None: not such a parameter)."""
    if name == "robot":
        from biped_pin.robot.registry import REGISTRY

        return sorted(REGISTRY)
    if name == "planner":
        from biped_pin.gait.floating import PLANNERS

        return list(PLANNERS)
    if name == "plant":
        from biped_pin.sim.factory import CONTACT_PLANTS, PLANTS

        return [*PLANTS, *CONTACT_PLANTS]
    if name == "engine":
        from biped_pin.sim.native import ENGINES

        return list(ENGINES)
    return {"judge": ["3d", "sagittal"], "controller": ["ct", "pd", "pdg", "pid", "wbc"]}.get(name)


def _check_value(name: str, value: Any) -> None:
    """The checks :func:`~biped_pin.gait.engine.walk` makes of the same value, before any walk."""
    from biped_pin.gait.engine import MAX_STEPS

    choices = _choices(name)
    if choices is not None:
        if value not in choices:
            raise InvalidParameter(f"parameter {name} = {value!r}, expected one of {choices}")
        if name == "robot":
            from biped_pin.robot.registry import REGISTRY

            spec = REGISTRY[value][0]
            if not spec.walkable:
                raise InvalidParameter(f"parameter robot = {value!r} cannot walk here: {spec.why}")
        return
    if name in ("poles", "observer_poles"):
        if not (isinstance(value, (list, tuple)) and len(value) == 4
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v < 0
                        for v in value)):
            raise InvalidParameter(f"parameter {name} = {value!r}, expected 4 finite negative numbers (stable "
                                   "poles) [1/s]")
        return
    if name == "push":
        push_value({"push": value})
        return
    if name == "n_steps":
        if not isinstance(value, int) or isinstance(value, bool) or not 1 <= value <= MAX_STEPS:
            raise InvalidParameter(f"parameter n_steps = {value!r}, expected a whole number from 1 to {MAX_STEPS}")
        return
    if name == "ds_duration":  # 0: the thesis robot's instantaneous change of base
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) or value < 0:
            raise InvalidParameter(f"parameter ds_duration = {value!r} s, expected a finite number >= 0")
        return
    if name == "k_dcm":
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) or value < 0:
            raise InvalidParameter(f"parameter k_dcm = {value!r} 1/s, expected a finite number >= 0")
        return
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) or value <= 0:
        raise InvalidParameter(f"parameter {name} = {value!r}, expected a finite number > 0")
    if name == "dt" and value > 0.1:
        raise InvalidParameter(f"parameter dt = {value!r} s, expected a control period in (0, 0.1] s")


def _check_size(sample: Mapping[str, Any]) -> None:
    """A sample's walk logs no more than a walk accepts, its double supports and its push are
    ones its robot and plant take (before any walk runs).
    """
    from biped_pin.gait.engine import (
        CONTROLLERS,
        FLOATING_CONTROLLERS,
        MAX_WALK_SAMPLES,
        check_push_time,
        check_support_durations,
        walk_samples,
    )
    from biped_pin.gait.params import BALANCED_GAITS, FLOATING_GAIT, WalkGait
    from biped_pin.sim.factory import CONTACT_PLANTS, get_plant

    thesis = sample.get("robot", "thesis") == "thesis"
    if thesis and any(k in sample for k in ("first_ds", "last_ds")):
        raise InvalidParameter(f"sample {dict(sample)}: the thesis robot starts and ends standing on both feet; its "
                               "double supports are those at its changes of base (ds_duration), it takes no first_ds "
                               "or last_ds")
    wbc = sample.get("controller") == "wbc"
    laws = CONTROLLERS if thesis else FLOATING_CONTROLLERS
    if sample.get("controller") not in laws and not (thesis and wbc):
        raise InvalidParameter(f"sample {dict(sample)}: the {sample.get('robot', 'thesis')} robot's laws are "
                               f"{list(laws)}")
    if "plant" in sample:
        try:
            get_plant(str(sample["plant"]), "welded" if thesis else "floating")  # a plant of the robot's base
        except InvalidParameter as exc:
            raise InvalidParameter(f"sample {dict(sample)}: {exc}") from None
    if thesis and sample.get("planner") == "preview":
        raise InvalidParameter(f"sample {dict(sample)}: the thesis robot's steps must end at rest where the next "
                               "begins, which preview control does not guarantee; planner = 'thesis' or 'mpc'")
    if thesis and wbc:
        raise InvalidParameter(f"sample {dict(sample)}: controller 'wbc' balances a floating base, not the thesis robot")
    if "k_dcm" in sample and not wbc:
        raise InvalidParameter(f"sample {dict(sample)}: k_dcm is the gain of controller 'wbc'")
    if wbc and sample.get("planner") == "thesis":
        raise InvalidParameter(f"sample {dict(sample)}: controller 'wbc' balances a continuous walk from a LIPM "
                               "planner, planner = 'mpc' or 'preview'")
    if wbc and sample.get("plant", "contact-3d") != "contact-3d":
        raise InvalidParameter(f"sample {dict(sample)}: controller 'wbc' balances on MuJoCo's floor, plant = "
                               "'contact-3d'")
    if "push" in sample and sample.get("plant") not in CONTACT_PLANTS and not wbc:
        raise InvalidParameter(f"sample {dict(sample)}: a push needs a MuJoCo contact plant, plant = one of "
                               f"{list(CONTACT_PLANTS)}")
    gait = WalkGait() if thesis else BALANCED_GAITS.get(str(sample.get("robot")), FLOATING_GAIT) if wbc \
        else FLOATING_GAIT
    timing = ("duration", "stride", "ds_duration", "first_ds", "last_ds")
    gait = replace(gait, **{k: v for k, v in gait_values(sample).items() if k in timing})
    if not thesis and gait.ds_duration <= 0:
        raise InvalidParameter(f"sample {dict(sample)}: a floating robot needs double supports, ds_duration > 0")
    try:  # a floating robot's plan steps are 0.01 s; the thesis robot's plan is sampled at the control period
        check_support_durations(gait) if not thesis else check_support_durations(gait, float(sample["dt"]))
    except InvalidParameter as exc:
        raise InvalidParameter(f"sample {dict(sample)}: {exc}") from None
    n = walk_samples(int(sample["n_steps"]), gait, float(sample["dt"]), not thesis)
    if n > MAX_WALK_SAMPLES:
        raise InvalidParameter(f"sample {dict(sample)}: its walk logs {n:.3g} samples, more than {MAX_WALK_SAMPLES:.0e}")
    check_push_time(push_value(sample), int(sample["n_steps"]), gait, float(sample["dt"]), not thesis)


MAX_SAMPLES = 100_000
"""The most samples a sweep takes unless ``max_samples`` says otherwise (each row is
about 1 kB; a 1-step thesis walk takes about 2 s of one core)."""


def expand(space: Mapping[str, Sequence[Any]] | Iterable[Mapping[str, Any]],
           fixed: Mapping[str, Any] | None = None, max_samples: int = MAX_SAMPLES) -> list[dict[str, Any]]:
    """The samples of a space: a grid (name -> values, their Cartesian product)
    or an explicit list of samples; ``fixed`` values go into every sample.

    Raises:
        InvalidParameter: An unknown parameter, an empty range, a bad value,
            before any walk runs.
    """
    fixed = dict(fixed or {})
    if isinstance(space, Mapping):
        for name, values in space.items():
            if isinstance(values, (str, bytes)) or not isinstance(values, Sequence):
                raise InvalidParameter(f"grid parameter {name!r} must list its values, got {values!r}")
            if len(values) == 0:
                raise InvalidParameter(f"grid parameter {name!r} has an empty range")
        names = list(space)
        size = math.prod(len(space[n]) for n in names)
        if size > max_samples:
            raise InvalidParameter(f"the grid has {size:.3g} samples, more than {max_samples} (max_samples, "
                                   "or --max-samples, raises the limit)")
        samples = [dict(zip(names, combo)) for combo in itertools.product(*(space[n] for n in names))]
    else:
        samples = [dict(s) for s in itertools.islice(space, max_samples + 1)]
        if len(samples) > max_samples:
            raise InvalidParameter(f"more than {max_samples} samples (max_samples, or --max-samples, raises the limit)")
    if not samples:
        raise InvalidParameter("the space has no samples")
    out = []
    for s in samples:
        full = {**DEFAULTS, **fixed, **s}
        unknown = set(full) - PARAMETERS
        if unknown:
            raise InvalidParameter(f"unknown parameter(s) {sorted(unknown)}; expected some of {sorted(PARAMETERS)}")
        if "controller" not in full:
            from biped_pin.gait.engine import default_controller

            full["controller"] = default_controller("welded" if full.get("robot", "thesis") == "thesis" else "floating",
                                                    full.get("plant"))
        for name, value in full.items():
            _check_value(name, value)
        _check_size(full)
        out.append(full)
    return out


