"""Shared pieces of the command line: one-line errors, number parsers, staged outputs, progress."""

from __future__ import annotations

import argparse
import math
import shutil
import sys
import tempfile
from pathlib import Path


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: the run unwinds and leaves no partial output."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``biped-pin: error: ...`` and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def usage(message: str) -> None:
    """A bad value found after parsing: one line, exit code 2."""
    sys.stderr.write(f"biped-pin: error: {message}\n")
    raise SystemExit(2)


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{v} must be >= 1")
    return v


def number(text: str, minimum: float, strict: bool) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v) or v < minimum or (strict and v == minimum):
        raise argparse.ArgumentTypeError(f"{v} must be a finite number {'>' if strict else '>='} {minimum:g}")
    return v


def positive_float(text: str) -> float:
    return number(text, 0.0, strict=True)


def nonnegative_float(text: str) -> float:
    return number(text, 0.0, strict=False)


class Staging:
    """Write a run's outputs into a hidden folder, then move them into place.

    An interrupted or failed run removes the folder: the output folder gets all
    of a run's files or none.
    """

    def __init__(self, out: Path):
        self.out = out
        self.written: list[Path] = []
        out.mkdir(parents=True, exist_ok=True)
        self.dir = Path(tempfile.mkdtemp(dir=out, prefix=".staging-"))

    def commit(self) -> list[Path]:
        moved = []
        for p in sorted(self.dir.iterdir()):
            target = self.out / p.name
            p.replace(target)
            moved.append(target)
        self.dir.rmdir()
        return moved

    def abort(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self) -> Path:
        return self.dir

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.written = self.commit()
        else:
            self.abort()


def progress_bar(total: int, desc: str):
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="phase", file=sys.stderr, disable=not sys.stderr.isatty())

    def update(done: int, _total: int) -> None:
        bar.n = done
        bar.refresh()
        if done == _total:
            bar.close()

    return update


def report(written: list[Path], replay: Path | None = None) -> None:
    for p in written:
        print(f"wrote {p}")
    if replay is not None:
        print(f"open the replay in a browser: file://{replay.resolve()}")



__all__ = ["Parser", "Staging", "Terminated", "nonnegative_float", "number", "positive_float", "positive_int",
           "progress_bar",
           "report", "usage"]
