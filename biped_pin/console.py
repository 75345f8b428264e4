"""The command line's entry point: a Ctrl-C while it loads ends it cleanly.

Loading the command line imports numpy, Pinocchio and the rest (about a second on a
slow machine). A SIGINT in that window would raise KeyboardInterrupt wherever the
import happens to be, and CPython swallows one raised inside an import-lock callback
("Exception ignored in ..."), so the run would go on or fail with exit code 1. While
loading, SIGINT is therefore only recorded; once loaded it ends the run with exit
code 130 and one line, before anything is written.

What this cannot cover: the interpreter's own start-up (``site``, ``runpy``) before
this module runs; a Ctrl-C there gets Python's own behaviour.
"""

from __future__ import annotations

import signal
import sys
from typing import NoReturn


def run() -> NoReturn:
    """Load the command line with SIGINT deferred, then run it; exits with its code."""
    pending: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: pending.append(signum))
    try:
        from biped_pin.cli import main
    finally:
        signal.signal(signal.SIGINT, previous)
    if pending:
        sys.stderr.write("biped-pin: interrupted; no partial output was left\n")
        raise SystemExit(130)
    raise SystemExit(main())
