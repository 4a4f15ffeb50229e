"""No process outlives its parent: pool workers die with the stage that started them, and a
stage run by DVC dies with DVC.

Linux gets the kernel's parent-death signal (`prctl(PR_SET_PDEATHSIG)`); everywhere a daemon
thread also polls the parent id once a second, for systems without prctl. DVC starts a stage
through `$SHELL -c`, and a shell that does not `exec` its last command (dash, DVC's default when
`SHELL` is unset) stays in between and outlives DVC; so a stage watches its nearest ancestor
that is not a shell (`die_with_owner`). A stage turns SIGTERM
into a normal exit (`SystemExit`), so its `finally` blocks run: temporary outputs are removed
and the worker pool is shut down, and nothing half-written is left behind.

Some libraries start processes built to outlive a crash of their starter, out of reach of
the parent-death signal: Ray's private instance leaves its dashboard and runtime-env agents
running after the stage that started it is SIGKILLed (still alive 47 s later). For those,
`reap_when_gone` starts a reaper that follows this process's descendants and kills the ones
still alive once it has ended, however it ended.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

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


def pool_worker_init(owner: int) -> None:
    """Initializer of a spawned pool worker: killed at once when the pool's owner `owner`
    dies, so a killed stage leaves no workers (SIGKILL: a worker has nothing to clean up)."""
    die_with_parent(signal.SIGKILL, owner)


def _watch(parent: int, sig: int) -> None:
    while os.getppid() == parent:
        time.sleep(1.0)
    os.kill(os.getpid(), sig)


SHELLS = frozenset({"sh", "ash", "dash", "bash", "zsh", "ksh", "mksh", "fish", "busybox"})


def die_with_owner(sig: int = signal.SIGTERM) -> None:
    """`die_with_parent`, and also `sig` when the first ancestor that is not a shell dies: the
    process that ran `sh -c <this command>` (DVC, for a stage), not the shell in between."""
    die_with_parent(sig)
    owner = _owner_through_shells(os.getppid())
    if owner is None or owner == os.getppid():
        return
    started = _proc_stat(owner)
    if started is None or started[1] in ENDED:  # the owner died before the watch began
        os.kill(os.getpid(), sig)
        return
    threading.Thread(target=_watch_owner, args=(owner, started[3], sig), daemon=True,
                     name="owner-watch").start()


ENDED = ("Z", "X")  # states of a process that has ended but is not yet reaped


def _proc_stat(pid: int) -> tuple[str, str, int, str] | None:
    """(name, state, parent pid, start time in clock ticks) from /proc; None without it."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    name, fields = stat[stat.index("(") + 1:stat.rindex(")")], stat[stat.rindex(")") + 2:].split()
    return name, fields[0], int(fields[1]), fields[19]


def _owner_through_shells(pid: int) -> int | None:
    """The first process from `pid` upwards whose name is not a shell's (None without /proc)."""
    while pid > 1:
        stat = _proc_stat(pid)
        if stat is None:
            return None
        if stat[0] not in SHELLS:
            return pid
        pid = stat[2]
    return None


def _watch_owner(owner: int, started: str, sig: int) -> None:
    """`sig` once `owner` has ended; the start time tells a reused pid from the owner."""
    while _alive(owner, started):
        time.sleep(1.0)
    os.kill(os.getpid(), sig)


def exit_on_sigterm() -> None:
    """Turn SIGTERM into SystemExit(143) in the main thread, so cleanup code runs."""
    def handler(signum: int, frame: object) -> None:
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, handler)


def reap_when_gone(poll_s: float = 0.5) -> None:
    """Start a reaper process: once this process has ended, it kills every process it saw
    descend from it that is still alive (Linux only: it reads /proc)."""
    if _proc_stat(os.getpid()) is None:
        return
    subprocess.Popen([sys.executable, "-m", "graspwgan.core.lifetime", str(os.getpid()),
                      str(poll_s)], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL, start_new_session=True)


def _descendants(root: int) -> dict[int, str]:
    """pid -> start time of every live process below `root`."""
    children: dict[int, list[int]] = {}
    starts: dict[int, str] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (stat := _proc_stat(int(entry.name))) is not None:
            children.setdefault(stat[2], []).append(int(entry.name))
            starts[int(entry.name)] = stat[3]
    found, todo = {}, list(children.get(root, []))
    while todo:
        pid = todo.pop()
        found[pid] = starts[pid]
        todo += children.get(pid, [])
    return found


def _alive(pid: int, started: str) -> bool:
    """Is `pid` running, and still the process that started at `started` (not a reused pid)?"""
    stat = _proc_stat(pid)
    return stat is not None and stat[1] not in ENDED and stat[3] == started


def _reap(root: int, poll_s: float) -> None:
    """The reaper's loop: follow `root`'s descendants while it lives, then kill them."""
    stat = _proc_stat(root)
    if stat is None:
        return
    seen: dict[int, str] = {}
    while _alive(root, stat[3]):
        seen.update(_descendants(root))
        time.sleep(poll_s)
    seen.pop(os.getpid(), None)
    for pid, started in seen.items():
        if _alive(pid, started):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


if __name__ == "__main__":
    _reap(int(sys.argv[1]), float(sys.argv[2]))
