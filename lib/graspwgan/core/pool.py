"""A process pool for independent, CPU-bound jobs whose workers die with the stage.

For work outside the trial engine (which has its own pool with retries): e.g. the convex
decomposition of many meshes, one C++ call per mesh that holds one core. Spawn, not fork (MuJoCo,
torch and CoACD hold threads a fork would copy half-way); each worker dies with its parent
(`graspwgan.core.lifetime`); an interrupt terminates the workers instead of waiting for them,
while a caller that stops iterating early lets the jobs already running finish (so nothing is
written after it returns) and drops the rest.
Results come back in the order of the items, so the caller's output does not depend on the
worker count.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

from graspwgan.core.lifetime import pool_worker_init

Item = TypeVar("Item")
Result = TypeVar("Result")


def map_in_processes(fn: Callable[[Item], Result], items: Iterable[Item], workers: int
                     ) -> Iterator[Result]:
    """`fn(item)` for every item, in item order, on `workers` spawned processes (in this
    process when `workers` is 1). `fn` must be a module-level function."""
    items = list(items)
    if workers <= 1 or len(items) <= 1:
        yield from map(fn, items)
        return
    before = set(mp.active_children())
    pool = ProcessPoolExecutor(min(workers, len(items)), mp_context=mp.get_context("spawn"),
                               initializer=pool_worker_init, initargs=(os.getpid(),))
    try:
        yield from pool.map(fn, items)
    except GeneratorExit:  # the caller took what it needed: finish the running jobs, drop the rest
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    except BaseException:  # an error, Ctrl-C or SIGTERM: stop now
        for process in set(mp.active_children()) - before:
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
