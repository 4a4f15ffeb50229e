"""No process outlives its parent: pool workers die with the stage that started them, and a
stage run by DVC dies with DVC.

Linux gets the kernel's parent-death signal (`prctl(PR_SET_PDEATHSIG)`); everywhere a daemon
thread also polls the parent id once a second, for systems without prctl. A stage turns SIGTERM
into a normal exit (`SystemExit`), so its `finally` blocks run: temporary outputs are removed
and the worker pool is shut down, and nothing half-written is left behind.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

PR_SET_PDEATHSIG = 1


def die_with_parent(sig: int = signal.SIGTERM, parent: int | None = None) -> None:
    """Send this process `sig` when its parent dies (at once on Linux, else within 1 s).

    `parent` is the pid the caller expects as its parent; a pool worker gets it from the pool's
    owner, since that owner may already have died while the worker was still starting."""
    parent = os.getppid() if parent is None else parent
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(sig))
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the signal was armed
        os.kill(os.getpid(), sig)
    threading.Thread(target=_watch, args=(parent, sig), daemon=True, name="parent-watch").start()


def _watch(parent: int, sig: int) -> None:
    while os.getppid() == parent:
        time.sleep(1.0)
    os.kill(os.getpid(), sig)


def exit_on_sigterm() -> None:
    """Turn SIGTERM into SystemExit(143) in the main thread, so cleanup code runs."""
    def handler(signum: int, frame: object) -> None:
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, handler)
