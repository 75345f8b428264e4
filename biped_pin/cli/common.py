"""Shared pieces of the command line: one-line errors, number parsers, staged outputs, progress."""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import secrets
import shutil
import signal
import sys
from pathlib import Path


class Terminated(KeyboardInterrupt):
    """SIGTERM (or SIGHUP, SIGQUIT: ``signum``), handled like Ctrl-C: the run unwinds and
    leaves no partial output; the exit code is 128 + signum.
    """

    def __init__(self, signum: int = signal.SIGTERM) -> None:
        super().__init__(signum)
        self.signum = int(signum)


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``biped-pin: error: ...`` and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        usage(message)  # the same prefix as every other refusal, whichever verb


def usage(message: str) -> None:
    """A bad value found after parsing: one line, exit code 2."""
    sys.stderr.write(f"biped-pin: error: {message}\n")
    raise SystemExit(2)


MAX_COUNT = 100_000
"""The largest count a flag takes (steps, workers, samples): more is no study but a runaway."""


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if v < 1 or v > MAX_COUNT:
        raise argparse.ArgumentTypeError(f"{v} must be from 1 to {MAX_COUNT}")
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


MANIFEST = ".biped-pin-{verb}-outputs"
"""The list of files a verb's last run wrote into an output folder, one per verb (the
next run of the same verb removes those it does not write again, so no stale output is
left beside fresh ones; it never touches another verb's files, or any other file)."""


def output_folder(path: str, flag: str) -> Path:
    """``path`` as an output folder, checked before any work: exit 2 naming ``flag`` when
    it is a file, lies under a file, or cannot be written.
    """
    if not path.strip():
        usage(f"argument {flag}: an empty path, expected a folder (. for this one)")
    p = Path(path)
    if p.is_symlink() and not p.exists():
        usage(f"argument {flag}: {path!r} is a symbolic link to nothing, expected a folder")
    if p.exists() and not p.is_dir():
        usage(f"argument {flag}: {path!r} is a file, expected a folder")
    probe = p
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        usage(f"argument {flag}: {path!r} lies under the file {str(probe)!r}, expected a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        usage(f"argument {flag}: {str(probe)!r} is not writable")
    return p


def output_file(path: str, flag: str) -> Path:
    """``path`` as an output file, checked before any work (exit 2 naming ``flag``)."""
    if not path.strip():
        usage(f"argument {flag}: an empty path, expected a file name")
    p = Path(path)
    if p.is_dir():
        usage(f"argument {flag}: {path!r} is a folder, expected a file name")
    output_folder(str(p.parent) if str(p.parent) else ".", flag)
    return p


STOPPING = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT)
"""The signals that stop a run (Ctrl-C, kill, a closed terminal, Ctrl-\\); held while a
run's outputs move into place (delivered right after)."""

LOCK = ".biped-pin.lock"
"""The file a run holds in its output folder while it writes there (its pid inside)."""


@contextlib.contextmanager
def signals_held():
    """Hold :data:`STOPPING` for the block (a commit or an abort is all or nothing): one
    that comes meanwhile is recorded and delivered, to the handler it would have met,
    when the block ends. Python runs signal handlers in the main thread whatever thread
    the signal reaches, so the handlers are swapped (a no-op off the main thread). The
    block gets the list of the signals held so far.
    """
    import threading

    pending: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield pending
        return
    previous = {s: signal.signal(s, lambda signum, frame: pending.append(signum)) for s in STOPPING}
    try:
        yield pending
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if pending:
            signal.raise_signal(pending[0])


@contextlib.contextmanager
def signals_handled(handler, signals: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM)):
    """For the block, ``handler`` handles ``signals``; the previous handlers come back after."""
    previous = {s: signal.signal(s, handler) for s in signals}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


@contextlib.contextmanager
def first_signal_only():
    """For the block: the first :data:`STOPPING` signal interrupts it (KeyboardInterrupt
    for SIGINT, else Terminated), and any after it is ignored, so that a repeated Ctrl-C
    cannot break the shutdown that the first one started. A block inside it that installs
    handlers of its own and restores these gives back the same, already fired, handler.
    """
    fired = False

    def once(signum: int, frame: object) -> None:
        nonlocal fired
        if fired:
            return
        fired = True
        raise KeyboardInterrupt if signum == signal.SIGINT else Terminated(signum)

    with signals_handled(once, STOPPING):
        yield


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def refuse_overwriting_inputs(out: Path, verb: str, names: set[str], inputs: list[str], flag: str) -> None:
    """Exit 2 (before any work) if an input lies in ``out`` under a name the verb writes
    there (``names``) or wrote there last time (its manifest): its run would replace
    or remove its own input.
    """
    listed = out / MANIFEST.format(verb=verb)
    owned = names | set(read_manifest(listed))
    for path in inputs:
        p = Path(path).resolve()  # through a symbolic link too: the file it names is the input
        if p.name in owned and p.parent == out.resolve():
            usage(f"argument {flag}: {path!r} holds this run's input, which {verb} would overwrite or remove there "
                  f"(its outputs: {sorted(names)}); choose another --out")


def refuse_foreign_files(out: Path, verb: str, names: set[str], flag: str) -> None:
    """Exit 2 (before any work) if a file the verb is about to write into ``out`` is there
    and is not as the verb's last run left it (not in its manifest, or changed since):
    writing would replace a file the verb did not write.
    """
    listed = read_manifest(out / MANIFEST.format(verb=verb))
    for name in sorted(names):
        p = out / name
        if p.exists() and (name not in listed or (listed[name] is not None and listed[name] != stamp(p))):
            usage(f"argument {flag}: {str(p)!r} is there and not as {verb}'s last run left it (another's file, or "
                  "changed since); this run would replace it: move it, or choose another --out")


def take_lock(lock: Path, where: Path) -> None:
    """Create ``lock`` holding this process's pid, or refuse (one line) while a live
    process holds it; a lock left by a process that no longer exists is taken over.
    """
    from biped_pin.errors import InvalidInput

    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                holder = int(lock.read_text(encoding="utf-8").strip() or "0")
            except (OSError, ValueError):
                holder = 0
            if holder and _alive(holder):
                raise InvalidInput(f"{where}: another biped-pin run (pid {holder}) is writing there; wait "
                                   "for it or choose another --out") from None
            lock.unlink(missing_ok=True)  # left by a run that was killed
            continue
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(f"{os.getpid()}\n")
        return
    raise InvalidInput(f"{where}: could not take {lock.name} there")


def release_lock(lock: Path) -> None:
    """Remove ``lock`` if this process holds it."""
    with contextlib.suppress(OSError):
        if lock.read_text(encoding="utf-8").strip() == str(os.getpid()):
            lock.unlink()


def stamp(path: Path) -> str:
    """A file's size and modification time [ns], as a manifest records them."""
    st = path.stat()
    return f"{st.st_size}\t{st.st_mtime_ns}"


def read_manifest(path: Path) -> dict[str, str | None]:
    """A manifest's names and each one's stamp (None in a manifest of names alone)."""
    if not path.is_file():
        return {}
    out: dict[str, str | None] = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        name, _, rest = line.partition("\t")
        if name.strip():
            out[name.strip()] = rest or None
    return out


class Staging:
    """Write a run's outputs into a hidden folder, then move them into place.

    An interrupted or failed run removes the folder (and the output folder, if
    the run made it and it is empty): the output folder gets all of a run's files
    or none, signals being held while the files move (or are removed). A run's
    files replace the previous run's of the same ``verb``; files that run wrote (its
    manifest, :data:`MANIFEST`, with each file's size and time) that this one does not
    are removed, unless changed since (then the file is the user's). Another verb's
    files, and files no verb wrote, are never touched. A run holds :data:`LOCK` in
    the folder while it writes: a second run into the same folder at once is refused
    (one line, before any work); staging folders left by a run that was killed
    (kill -9) are removed by the next.
    """

    def __init__(self, out: Path, verb: str):
        self.out, self.manifest = out, MANIFEST.format(verb=verb)
        self.written: list[Path] = []
        self.made = not out.exists()
        self.lock = out / LOCK
        self.dir = out / f".staging-{os.getpid()}-{secrets.token_hex(4)}"
        OPEN_STAGINGS.add(self)  # from here on an interrupt, even before the with block, is undone
        try:
            out.mkdir(parents=True, exist_ok=True)
            self._take_lock()
            for stale in out.glob(".staging-*-*"):  # .staging-<pid>-<random> of runs that no longer exist
                pid = stale.name.split("-")[1]
                if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)):
                    shutil.rmtree(stale, ignore_errors=True)
            self.dir.mkdir(mode=0o700)
        except BaseException:
            self.abort()
            raise

    def _take_lock(self) -> None:
        take_lock(self.lock, self.out)

    def _release(self) -> None:
        release_lock(self.lock)

    def commit(self) -> list[Path]:
        with signals_held() as pending:
            manifest = self.out / self.manifest
            before = read_manifest(manifest)
            names = sorted(p.name for p in self.dir.iterdir())
            stamps = [f"{n}\t{stamp(self.dir / n)}" for n in names]
            (self.dir / self.manifest).write_text("\n".join(stamps) + "\n", encoding="utf-8")
            moved = []
            for name in names + [self.manifest]:
                target = self.out / name
                (self.dir / name).replace(target)
                if name != self.manifest:
                    moved.append(target)
            self.dir.rmdir()
            for stale in sorted(set(before) - set(names) - {self.manifest}):
                path = self.out / stale
                # only as the last run left it: a file changed since (the user's now) stays
                if "/" not in stale and path.is_file() and before[stale] in (None, stamp(path)):
                    path.unlink(missing_ok=True)
            self._release()
            OPEN_STAGINGS.discard(self)
            if pending:  # the signal is delivered as the block ends: the outputs are whole, and say so
                COMMITTED_UNDER_SIGNAL.append(self.out)
        return moved

    def abort(self) -> None:
        with signals_held():
            shutil.rmtree(self.dir, ignore_errors=True)
            self._release()
            if self.made:
                with contextlib.suppress(OSError):
                    self.out.rmdir()  # only if empty
            OPEN_STAGINGS.discard(self)

    def __enter__(self) -> Path:
        return self.dir

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.written = self.commit()
        else:
            self.abort()
            if isinstance(exc, OSError):  # name the output, not the staging folder it no longer has
                staged = str(exc.filename) if exc.filename else ""
                if not staged:
                    exc.filename = str(self.out)  # a full disk names no file: name the folder
                elif staged.startswith(str(self.dir)):
                    exc.filename = str(self.out / Path(staged).relative_to(self.dir))


COMMITTED_UNDER_SIGNAL: list[Path] = []
"""The output folders whose outputs were moved into place whole while a stopping signal
was held (it is delivered right after): the run was stopped, but not before them."""

OPEN_STAGINGS: set[Staging] = set()
"""The stagings of this process not yet committed or aborted (see :func:`abort_open_stagings`)."""


def abort_open_stagings() -> None:
    """Undo every staging not yet committed: for an interrupt that came between a
    :class:`Staging`'s creation and its ``with`` block (or during its creation), which
    the block's own clean-up never sees.
    """
    for stage in list(OPEN_STAGINGS):
        stage.abort()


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


__all__ = ["COMMITTED_UNDER_SIGNAL", "LOCK", "MANIFEST", "MAX_COUNT", "OPEN_STAGINGS", "STOPPING", "Parser", "Staging",
           "Terminated", "abort_open_stagings", "first_signal_only", "nonnegative_float", "number", "output_file",
           "output_folder", "positive_float", "positive_int", "progress_bar", "read_manifest", "refuse_foreign_files",
           "refuse_overwriting_inputs", "release_lock", "report", "signals_handled", "signals_held", "stamp",
           "take_lock", "usage"]
