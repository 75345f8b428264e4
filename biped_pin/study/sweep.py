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
import json
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from biped_pin.errors import BipedError, InvalidParameter, ModelLoadError
from biped_pin.study.metrics import METRICS, walk_metrics
from biped_pin.study.sample_values import gait_values, push_value
from biped_pin.study.space import PENDULUM_KEYS, ROBOT_KEYS, expand
from biped_pin.study.store import read_store, stored_line, trusted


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
        if plant is None and robot.base == "floating" and "engine" in sample:  # the plant walk() takes for the law
            from biped_pin.gait.engine import check_floating_law

            plant = check_floating_law(sample["controller"], None)
        if "engine" in sample and robot.base == "welded" and plant in (None, "welded"):
            from biped_pin.sim.held import WeldedPlant

            plant = WeldedPlant(str(sample["engine"]))  # the welded plant's loop: compiled or the Python reference
        elif "engine" in sample and robot.base == "floating" and plant == "constrained":
            from biped_pin.sim.held import ConstrainedPlant

            plant = ConstrainedPlant(friction=float(sample.get("friction", 1.0)), engine=str(sample["engine"]))
        push, k_dcm = push_value(sample), None if "k_dcm" not in sample else float(sample["k_dcm"])
        if "engine" in sample and robot.base == "welded" and plant in ("contact-planar", "contact-3d"):
            from biped_pin.sim.contact import ContactPlant

            plant = ContactPlant(str(plant).split("-")[1], float(sample.get("friction", 1.0)), push=push,
                                 engine=str(sample["engine"]))  # the thesis robot's loop: compiled or Python
            push = None  # the plant's own
        if "engine" in sample and robot.base == "floating" and plant == "contact-3d":
            from biped_pin.sim.contact_floating import FloatingContactPlant

            plant = FloatingContactPlant(float(sample.get("friction", 1.0)), push=push, engine=str(sample["engine"]),
                                         k_dcm=3.0 if k_dcm is None else k_dcm)  # its loop: compiled or Python
            push, k_dcm = None, None  # the plant's own
        with np.errstate(all="ignore"):
            log = walk(robot, int(sample["n_steps"]), gait, controller=law, dt=float(sample["dt"]), pendulum=pend,
                       poles=tuple(sample.get("poles", THESIS_POLES)),
                       observer_poles=tuple(sample.get("observer_poles", THESIS_OBSERVER_POLES)),
                       plant=plant, criteria=Criteria(friction=float(sample.get("friction", 1.0)),
                                                                    plane=str(sample.get("judge", "3d"))),
                       planner=sample.get("planner"), push=push, k_dcm=k_dcm)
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
        ModelLoadError: pandas is not installed.
    """
    try:
        import pandas as pd
    except ImportError:
        raise ModelLoadError("the sweep's table needs pandas, which is not installed "
                             "(pip install 'biped-pin[study]')") from None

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


