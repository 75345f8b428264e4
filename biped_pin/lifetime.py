"""Helper processes that never outlive the process that started them."""

from __future__ import annotations

import os
import threading
import time

POLL = 0.2  # [s] how often a helper looks for its parent


def exit_with_parent(parent: int) -> None:
    """End this process as soon as ``parent`` (the pid that started it) is gone, whatever
    killed it (kill -9 included): a daemon thread polls the parent pid every :data:`POLL` s.
    """

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(POLL)
        os._exit(0)

    threading.Thread(target=watch, daemon=True, name="parent-watch").start()


__all__ = ["POLL", "exit_with_parent"]
