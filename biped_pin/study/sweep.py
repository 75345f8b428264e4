"""Gait studies at scale: parameter sweeps of full simulated walks.

A sample is a dict of named parameters; each runs one walk and yields one row
of metrics. The work goes to any :class:`concurrent.futures.Executor`: the
default is a process pool over all local cores (each worker process loads a
robot once per distinct set of robot parameters and keeps it), and a Dask
cluster is used through ``distributed.Client(address).get_executor()``. There
is no scheduler here: the executor is the engine.

Results do not depend on the executor: every walk is deterministic, so the
same space gives the same table (all columns but ``wall_time_s``) serially,
on a process pool and on Dask.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import itertools
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from biped_pin.errors import BipedError, InvalidParameter
from biped_pin.study.metrics import METRICS, walk_metrics
from biped_pin.study.sample_values import GAIT_KEYS, gait_values, push_value
from biped_pin.study.store import read_store, stored_line, trusted

PENDULUM_KEYS = {"spring_stiffness": "spring_stiffness", "pendulum_length": "length", "foot_inertia": "foot_inertia"}
ROBOT_KEYS = {"torso_mass": ("torso", "mass"), "shin_mass": ("shin", "mass"), "thigh_mass": ("thigh", "mass"),
              "pelvis_mass": ("pelvis", "mass"), "foot_mass": ("foot", "mass"), "shin_length": ("shin", "length"),
              "thigh_length": ("thigh", "length")}
CONTROL_KEYS = ("controller", "omega", "omega_i", "k_dcm")
RUN_KEYS = ("n_steps", "dt", "poles", "observer_poles", "plant", "friction", "judge", "robot", "planner", "engine",
            "push")
PARAMETERS = frozenset((*GAIT_KEYS, *PENDULUM_KEYS, *ROBOT_KEYS, *CONTROL_KEYS, *RUN_KEYS))
"""Every parameter a sample may set."""

DEFAULTS: dict[str, Any] = {"n_steps": 2, "dt": 1e-3, "controller": "ct"}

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
    from biped_pin.gait.engine import MAX_WALK_SAMPLES, check_double_supports, check_push_time, walk_samples
    from biped_pin.gait.params import BALANCED_GAITS, FLOATING_GAIT, WalkGait
    from biped_pin.sim.factory import CONTACT_PLANTS

    thesis = sample.get("robot", "thesis") == "thesis"
    if thesis and any(k in sample for k in ("first_ds", "last_ds")):
        raise InvalidParameter(f"sample {dict(sample)}: the thesis robot starts and ends standing on both feet; its "
                               "double supports are those at its changes of base (ds_duration), it takes no first_ds "
                               "or last_ds")
    wbc = sample.get("controller") == "wbc"
    if thesis and wbc:
        raise InvalidParameter(f"sample {dict(sample)}: controller 'wbc' balances a floating base, not the thesis robot")
    if "k_dcm" in sample and not wbc:
        raise InvalidParameter(f"sample {dict(sample)}: k_dcm is the gain of controller 'wbc'")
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
    if not thesis:
        check_double_supports(gait)
    else:  # the thesis robot's plan is sampled at the control period
        check_double_supports(gait, float(sample["dt"]))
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
        for name, value in full.items():
            _check_value(name, value)
        _check_size(full)
        out.append(full)
    return out


def sample_id(sample: Mapping[str, Any]) -> str:
    """A stable identifier of a sample (its parameters, canonically serialised)."""
    text = json.dumps({k: sample[k] for k in sorted(sample)}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(text.encode()).hexdigest()[:16]


# One robot per distinct robot-parameter set, kept for the life of the process
# (a worker process loads the model once, not once per sample).
_ROBOTS: dict[tuple, Any] = {}


def _robot_for(sample: Mapping[str, Any]):
    from biped_pin.robot.params import THESIS_PARAMS
    from biped_pin.robot.registry import load_robot

    name = str(sample.get("robot", "thesis"))
    key = tuple(sorted((k, sample[k]) for k in ROBOT_KEYS if k in sample))
    if name != "thesis":
        if key:
            raise InvalidParameter(f"parameters {[k for k, _ in key]} change the thesis robot's Table 2.1; "
                                   f"robot = {name!r} has its own")
        if name not in _ROBOTS:
            _ROBOTS[name] = load_robot(name)  # type: ignore[index]
        return _ROBOTS[name]  # type: ignore[index]
    if key not in _ROBOTS:
        params = THESIS_PARAMS
        for name, value in key:
            link, field = ROBOT_KEYS[name]
            params = replace(params, **{link: replace(getattr(params, link), **{field: float(value)})})
        _ROBOTS[key] = load_robot() if not key else load_robot(params=params)
    return _ROBOTS[key]


def run_sample(sample: Mapping[str, Any]) -> dict[str, Any]:
    """Run one sample's walk and return its row: the parameters, ``sample_id``
    and every metric. Never raises for a failing walk: the row says why.
    """
    from biped_pin.control.gains import OMEGA, OMEGA_I, thesis_controllers
    from biped_pin.errors import UnreachableStep, UnreachableTarget
    from biped_pin.gait.engine import walk
    from biped_pin.gait.verdict import Criteria
    from biped_pin.planners import THESIS_OBSERVER_POLES, THESIS_POLES, SpringFootPendulum

    t0 = time.perf_counter()
    row: dict[str, Any] = {"sample_id": sample_id(sample), **{k: (json.dumps(v) if isinstance(v, (list, tuple)) else v)
                                                              for k, v in sample.items()}}
    nan = float("nan")
    row.update({m: nan for m in METRICS})
    try:
        robot = _robot_for(sample)
        from biped_pin.gait.engine import default_gait

        gait = replace(default_gait(robot, str(sample["controller"])), **gait_values(sample))
        # The thesis's pendulum (Table 3.1) for the thesis robot; a floating robot's derived one unless set.
        pend = SpringFootPendulum(**{PENDULUM_KEYS[k]: float(sample[k]) for k in PENDULUM_KEYS if k in sample}) \
            if robot.base == "welded" or any(k in sample for k in PENDULUM_KEYS) else None
        law = thesis_controllers(robot, omega=float(sample.get("omega", OMEGA)),
                                 omega_i=float(sample.get("omega_i", OMEGA_I)))[sample["controller"]] \
            if robot.base == "welded" else sample["controller"]
        plant = sample.get("plant")
        if "engine" in sample and robot.base == "welded" and plant in (None, "welded"):
            from biped_pin.sim.held import WeldedPlant

            plant = WeldedPlant(str(sample["engine"]))  # the welded plant's loop: compiled or the Python reference
        elif "engine" in sample and robot.base == "floating" and plant in (None, "constrained"):
            from biped_pin.sim.held import ConstrainedPlant

            plant = ConstrainedPlant(friction=float(sample.get("friction", 1.0)), engine=str(sample["engine"]))
        with np.errstate(all="ignore"):
            log = walk(robot, int(sample["n_steps"]), gait, controller=law, dt=float(sample["dt"]), pendulum=pend,
                       poles=tuple(sample.get("poles", THESIS_POLES)),
                       observer_poles=tuple(sample.get("observer_poles", THESIS_OBSERVER_POLES)),
                       plant=plant, criteria=Criteria(friction=float(sample.get("friction", 1.0)),
                                                                    plane=str(sample.get("judge", "3d"))),
                       planner=sample.get("planner"), push=push_value(sample),
                       k_dcm=None if "k_dcm" not in sample else float(sample["k_dcm"]))
        row.update(walk_metrics(log, float(sample["dt"])))
        row.update(completed=log.walks, verdict=log.verdict, verdict_time_s=log.verdict_time,
                   reason="" if log.walks else log.verdict_line())
    except (UnreachableTarget, UnreachableStep) as exc:
        row.update(completed=False, verdict="unreachable", reason=f"unreachable: {exc}")
    except BipedError as exc:
        row.update(completed=False, verdict="refused", reason=f"{type(exc).__name__}: {exc}")
    except (FloatingPointError, np.linalg.LinAlgError, RuntimeError) as exc:
        row.update(completed=False, verdict="diverged", reason=f"diverged: {type(exc).__name__}: {exc}")
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def _worker_start(parent: int) -> None:
    """In each pool worker: leave Ctrl-C to the parent (it cancels the sweep), and
    end this worker as soon as the parent is gone, whatever killed it (kill -9 included).
    """
    import signal

    from biped_pin.lifetime import exit_with_parent

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler, which a fork copies
    # A worker reports through its futures (a walk's failure is its row, a lost worker the
    # parent's one line); its own stderr would only add a traceback of the pipe to a parent
    # that an interruption already ended.
    os.dup2(os.open(os.devnull, os.O_WRONLY), 2)
    exit_with_parent(parent)


def default_executor(workers: int | None = None) -> cf.Executor:
    """A process pool over ``workers`` processes (all cores by default) whose workers
    never outlive the process that made them.
    """
    return cf.ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1, initializer=_worker_start,
                                  initargs=(os.getpid(),))


def sweep(
    space: Mapping[str, Sequence[Any]] | Iterable[Mapping[str, Any]],
    metrics: Sequence[str] | None = None,
    executor: cf.Executor | str | None = None,
    progress: bool | Callable[[int, int], None] = True,
    store: str | os.PathLike[str] | None = None,
    fixed: Mapping[str, Any] | None = None,
):
    """Run every sample of ``space`` and return a pandas DataFrame, one row per sample.

    Args:
        space: A grid (name -> list of values) or a list of samples.
        metrics: The metric columns to keep (default all of :data:`METRICS`).
        executor: Any ``concurrent.futures.Executor`` (a Dask cluster through
            ``distributed.Client(...).get_executor()``), ``"serial"`` for this
            process, or None for a process pool over all cores.
        progress: True for a tqdm bar on stderr, False for none, or a callable(done, total).
        store: A JSON-lines file: every finished row is appended at once, and a
            sweep given the same store skips the samples already in it (resume).
        fixed: Values set in every sample.

    Raises:
        InvalidParameter: A bad space (before any walk runs).
    """
    import pandas as pd

    samples = expand(space, fixed)
    keep = list(METRICS) if metrics is None else list(metrics)
    bad = set(keep) - set(METRICS)
    if bad:
        raise InvalidParameter(f"unknown metric(s) {sorted(bad)}; expected some of {list(METRICS)}")
    ids = [sample_id(s) for s in samples]
    path = Path(store) if store is not None else None
    done = read_store(path) if path is not None else {}
    by_id = dict(zip(ids, samples))
    done = {k: r for k, r in done.items() if k in by_id and trusted(r, by_id[k])}  # anything else runs again
    todo = [(i, s) for i, s in zip(ids, samples) if i not in done]
    total = len(samples)

    bar = None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=total, initial=total - len(todo), desc="sweep", unit="walk")
        report = lambda n, _t: bar.update(n - bar.n)  # noqa: E731
    elif callable(progress):
        report = progress
    else:
        report = lambda n, _t: None  # noqa: E731

    fh = open(path, "a", encoding="utf-8") if path is not None else None
    if fh is not None and path is not None and path.stat().st_size > 0:
        with open(path, "rb") as check:
            check.seek(-1, os.SEEK_END)
            if check.read(1) != b"\n":
                fh.write("\n")  # close a line an interruption cut, so the next row parses
    own = executor is None
    ex: cf.Executor | None = None if executor == "serial" else (default_executor() if own else executor)  # type: ignore[assignment]
    computed = 0
    finished = False
    try:
        count = total - len(todo)
        failure: BaseException | None = None

        def record(row: dict[str, Any]) -> None:
            nonlocal computed, count
            done[row["sample_id"]] = row
            computed += 1
            count += 1
            if fh is not None:
                fh.write(stored_line(row))
                fh.flush()
            report(count, total)

        if ex is None:
            for _, s in todo:
                record(run_sample(s))
        else:
            futures = [ex.submit(run_sample, s) for _, s in todo]
            # Keep every finished row even if another task failed (a lost worker):
            # the store then lets the sweep resume from there.
            for f in cf.as_completed(futures):
                exc = f.exception()
                if exc is not None:
                    failure = failure or exc
                    continue
                record(f.result())
        if failure is not None:
            raise failure
        finished = True
    finally:
        if fh is not None:
            fh.close()
        if own and ex is not None:
            # Interrupted: do not wait for the walks still running (the workers end
            # with this process); finished: wait for the pool to wind down.
            ex.shutdown(wait=finished, cancel_futures=True)
        if bar is not None:
            bar.close()
    table = pd.DataFrame([done[i] for i in ids])
    params = [c for c in table.columns if c not in METRICS and c != "sample_id"]
    table = table[["sample_id", *params, *keep]]
    table.attrs["computed"] = computed
    return table


