"""The sweep verb."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from concurrent.futures import BrokenExecutor
from pathlib import Path
from typing import NoReturn

from biped_pin.cli.common import Terminated, output_file, release_lock, signals_handled, take_lock, usage

WORKERS_PER_CORE = 2  # a sweep's local workers at most: more only share the cores and the memory
SECONDS_PER_PHASE = 1.0  # [s] a 2 s single support of the thesis walk at 1 kHz on one core, measured (docs/performance.md)


def sweep_verb(args: argparse.Namespace) -> int:
    from biped_pin.errors import InvalidParameter
    from biped_pin.study.files import load_space, plot_metric, write_table
    from biped_pin.study.space import PARAMETERS, expand
    from biped_pin.study.store import foreign_rows
    from biped_pin.study.sweep import METRICS, sample_id, sweep

    out = output_file(args.out, "--out")
    if out.suffix not in (".parquet", ".csv"):
        usage(f"argument --out: {args.out!r} must end in .parquet or .csv")
    if (args.x or args.y) and not args.plot:
        usage("arguments --x/--y: they choose the axes of --plot METRIC, which is not given")
    if args.plot:  # every option is checked before any work
        numeric = [m for m in METRICS if m not in ("completed", "verdict", "reason")]
        if args.plot not in numeric:
            usage(f"argument --plot: unknown metric {args.plot!r}; expected one of {numeric}")
        if not (args.x and args.y):
            usage("argument --plot: needs --x and --y, the two parameters to plot over")
        for flag, name in (("--x", args.x), ("--y", args.y)):
            if name not in PARAMETERS:
                usage(f"argument {flag}: unknown parameter {name!r}; expected one of {sorted(PARAMETERS)}")
    if args.scheduler and not args.scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
        usage(f"argument --scheduler: {args.scheduler!r} is not a scheduler address, expected tcp://HOST:PORT")
    try:  # a bad space is a usage error, found before any walk: the same checks walk() makes
        space, fixed = load_space(args.space)
        samples = expand(space, fixed, args.max_samples)
    except InvalidParameter as exc:
        usage(f"argument SPACE: {args.space}: {exc}")
    if args.plot:  # the two axes: parameters this space sets, and not the same one
        given = set().union(*(s.keys() for s in samples))
        for flag, name in (("--x", args.x), ("--y", args.y)):
            if name not in given:
                usage(f"argument {flag}: {name!r} is not set by {args.space}; expected one of {sorted(given)}")
        if args.x == args.y:
            usage(f"arguments --x/--y: both are {args.x!r}; the plot needs two parameters")
    cores = os.cpu_count() or 1
    workers = 1 if args.workers == 1 else min(args.workers or cores, WORKERS_PER_CORE * cores, len(samples))
    if args.workers and workers < args.workers and not args.scheduler:
        print(f"biped-pin: note: --workers {args.workers}: {workers} local worker(s), at most {WORKERS_PER_CORE} per "
              f"core ({cores}) and no more than the {len(samples)} walks", file=sys.stderr)
    if len(samples) > 1000:
        phases = sum(int(s["n_steps"]) + 1 for s in samples)
        hours = phases * SECONDS_PER_PHASE / workers / 3600
        print(f"biped-pin: note: {len(samples)} walks, about {hours:.1f} h on {workers} local worker(s) "
              f"(at about {SECONDS_PER_PHASE} s a phase of a thesis walk)", file=sys.stderr)
    client = None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            usage("argument --scheduler: Dask's 'distributed' is not installed (pip install 'biped-pin[dask]')")
        try:
            client = Client(args.scheduler, timeout=30)
        except (OSError, ValueError, TypeError) as exc:
            print(f"biped-pin: error: cannot reach the Dask scheduler at {args.scheduler}: {exc}", file=sys.stderr)
            return 1
        executor = client.get_executor()
    else:
        from biped_pin.study.sweep import default_executor

        executor = default_executor(workers) if workers != 1 else "serial"
    store = Path(args.store) if args.store else out.with_suffix(out.suffix + ".partial.jsonl")
    if store.resolve() == out.resolve():
        usage(f"argument --store: {args.store!r} is --out itself; the resume file and the table must differ")
    if store.exists() and store.stat().st_size and not _is_store(store):
        usage(f"argument --store: {str(store)!r} exists and is not a sweep's resume file (JSON lines); not appended to")
    lock = out.with_name(f".{out.name}.biped-pin.lock")
    take_lock(lock, out)  # a second sweep into the same table at once is refused
    finished = False
    try:
        with stopped_at_once_by_signals(store, lock):
            table = sweep(samples, executor=executor, progress=sys.stderr.isatty(), store=store)
        finished = True
    except BrokenExecutor as exc:
        print(f"biped-pin: error: a worker process died ({type(exc).__name__}); the walks finished so far are kept "
              f"in {store}; run the same command again to resume", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM (Terminated): no table, the resume file stays
        if client is not None:
            client.close()
        stop_now(store, isinstance(exc, Terminated))
    finally:
        if client is not None:
            client.close()
        elif not isinstance(executor, str):
            executor.shutdown(wait=finished, cancel_futures=True)
        if not finished:
            release_lock(lock)
    try:
        write_table(table, out)
        others = foreign_rows(store, {sample_id(s) for s in samples})
        if others:  # rows of another space's sweep: not this run's to remove
            print(f"biped-pin: note: kept {store}: it also holds {others} rows of other samples", file=sys.stderr)
        elif not args.store:
            store.unlink(missing_ok=True)  # the results are whole: the resume file has done its job
    finally:
        release_lock(lock)
    ok = int(table["completed"].sum())
    print(f"{len(table)} walks ({table.attrs['computed']} computed now), {ok} completed; wrote {out}")
    if args.plot:
        if not (args.x and args.y):
            usage("argument --plot: needs --x and --y, the two parameters to plot over")
        png = plot_metric(table, args.plot, args.x, args.y, out.with_suffix(".png"))
        print(f"wrote {png}")
    return 0


def _is_store(path: Path) -> bool:
    """Whether ``path`` reads as a resume file: its first line a JSON object with a sample id."""
    import json

    try:
        with open(path, encoding="utf-8") as fh:
            first = json.loads(fh.readline())
    except (OSError, UnicodeDecodeError, ValueError):
        return False
    return isinstance(first, dict) and "sample_id" in first


def stopped_at_once_by_signals(store: Path, lock: Path):
    """For the block: the first SIGINT or SIGTERM ends the sweep right in its handler
    (:func:`stop_now`), so no exception has to travel up through code that may swallow
    it (a callback, a finaliser) and no second signal can break the shutdown.
    """
    return signals_handled(lambda signum, frame: stop_now(store, signum == signal.SIGTERM, lock))


def stop_now(store: Path, terminated: bool, lock: Path | None = None) -> NoReturn:
    """End an interrupted sweep at once: its local workers terminated (their walks in
    flight are not waited for: those rows are not kept), one line saying how many
    finished walks the resume file really keeps, and the exit (130, or 143 for SIGTERM)
    without waiting for the pool's threads.
    """
    import multiprocessing

    from biped_pin.study.store import read_store

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)
    children = multiprocessing.active_children()
    for child in children:
        child.kill()  # a walk in flight has nothing to save: its row is written only when it ends
    for child in children:
        child.join(timeout=5)
    if lock is not None:
        release_lock(lock)
    n = len(read_store(store))
    kept = f"the {n} walks finished so far are kept in {store}" if n else "no walk had finished"
    sys.stderr.write(f"biped-pin: {'terminated' if terminated else 'interrupted'}; no table was written; {kept}; "
                     "run the same command again to resume\n")
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(143 if terminated else 130)


__all__ = ["stop_now", "stopped_at_once_by_signals", "sweep_verb"]
