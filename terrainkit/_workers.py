"""What every worker process of the core's pools (``validate``'s files, ``generate``'s
terrains) does first: leave Ctrl-C to its parent and end with it.

A pool's workers wait for work on a pipe whose other end they hold themselves, so a parent
killed outright (``kill -9``, a test's ``Popen.kill``) would leave them waiting for ever. On
Linux the kernel kills a worker when its parent dies (``prctl(PR_SET_PDEATHSIG)``); on every
system a watchdog thread ends it within a second once its parent has changed.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

__all__ = ["start_worker"]

#: Seconds between the watchdog's looks at the parent.
_WATCH_INTERVAL = 0.5
_PR_SET_PDEATHSIG = 1


def start_worker() -> None:
    """Initialise a pool worker (``ProcessPoolExecutor(initializer=start_worker)``)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog remains
            pass
    if os.getppid() != parent:  # pragma: no cover - the parent died before this
        os._exit(1)
    threading.Thread(target=_watch, args=(parent,), name="terrainkit-watchdog", daemon=True).start()


def _watch(parent: int) -> None:
    while True:
        time.sleep(_WATCH_INTERVAL)
        if os.getppid() != parent:
            os._exit(1)
