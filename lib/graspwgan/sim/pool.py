"""The local pool of trial workers: spawned once, kept for a stage, rerun past crashes.

Spawn, not fork: MuJoCo and torch hold threads and GL state a fork would copy half-way. Spawn
would also rerun the parent's main module in every worker (for a stage, its imports: torch and
the whole library, about 5 s and 380 MB a worker); the workers here start without it, since
they run only `graspwgan.sim.worker` and need nothing from `__main__`. So a script without an
`if __name__ == "__main__":` guard works too.

If a worker dies (segfault, OOM kill), the executor breaks: the finished chunks are kept and a
fresh one reruns only the unfinished chunks, up to `simulation.max_retries` times each. A chunk
that still cannot finish is recorded as `worker_died` with the reason; if no chunk ever
finished, the workers cannot start at all and the run stops with a `WorkerPoolError`. Workers
die with the process that started them (`graspwgan.core.lifetime`), and an interrupted run
stops them instead of waiting for their chunks.
"""

from __future__ import annotations

import contextlib
import os
import sys
import types
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import popen_spawn_posix
from multiprocessing.context import SpawnContext, SpawnProcess

from graspwgan.core.errors import WorkerPoolError
from graspwgan.core.lifetime import pool_worker_init
from graspwgan.core.params import HandConfig, SimulationConfig
from graspwgan.sim.worker import Task, died, run_chunk


@contextlib.contextmanager
def _bare_main() -> Iterator[None]:
    """While a worker is launched, `__main__` is an empty module: spawn then records no main
    module to rerun in the child (it reads `__main__.__spec__` and `__file__`)."""
    main = sys.modules["__main__"]
    sys.modules["__main__"] = types.ModuleType("__main__")
    try:
        yield
    finally:
        sys.modules["__main__"] = main


class _BarePopen(popen_spawn_posix.Popen):
    def _launch(self, process_obj) -> None:
        with _bare_main():
            super()._launch(process_obj)


class _BareProcess(SpawnProcess):
    @staticmethod
    def _Popen(process_obj):
        return _BarePopen(process_obj)


class _BareSpawnContext(SpawnContext):
    Process = _BareProcess


def _never_ran(attempts: int) -> WorkerPoolError:
    return WorkerPoolError(
        f"the trial worker pool finished no trial in {attempts} attempts: the workers die "
        "before any trial ends (can they import graspwgan? is memory short?)")


class WorkerPool:
    """`workers` spawned processes that run chunks of trials; started on first use and kept
    until `close`, so the calls of one stage pay the start (about 0.5 s a worker) once."""

    def __init__(self, workers: int):
        self.workers = workers
        self._executor: ProcessPoolExecutor | None = None

    def _started(self) -> ProcessPoolExecutor:
        if self._executor is None:
            self._executor = ProcessPoolExecutor(
                self.workers, mp_context=_BareSpawnContext(),
                initializer=pool_worker_init, initargs=(os.getpid(),))
        return self._executor

    def close(self, terminate: bool = False) -> None:
        """Stop the workers: once idle, or at once with `terminate` (an interrupted run)."""
        if self._executor is None:
            return
        if terminate:
            # The executor has no public way to stop a worker in the middle of a chunk.
            for process in list(getattr(self._executor, "_processes", {}).values()):
                process.terminate()
        self._executor.shutdown(wait=True, cancel_futures=True)
        self._executor = None

    def _attempt(self, pending: dict[int, list[Task]], hand_cfg: HandConfig,
                 cfg: SimulationConfig, done: Callable[[int, list[dict]], None]) -> set[int]:
        """Submit every pending chunk once; `done(k, records)` for each that finishes. The
        chunks whose worker died are returned (the executor is then broken and dropped)."""
        executor = self._started()
        futures: dict[Future, int] = {
            executor.submit(run_chunk, chunk, hand_cfg, cfg): k for k, chunk in pending.items()}
        broken = set()
        for future, k in futures.items():
            try:
                records = future.result()
            except BrokenProcessPool:
                broken.add(k)
                continue
            done(k, records)
        if broken:
            self.close()
        return broken

    def run(self, chunks: list[list[Task]], hand_cfg: HandConfig, cfg: SimulationConfig,
            advance: Callable[[int], None]) -> list[dict]:
        """The records of every chunk; `advance(n)` as each chunk of n trials ends."""
        records: list[dict] = []
        pending = dict(enumerate(chunks))
        attempts = dict.fromkeys(pending, 0)

        def done(k: int, chunk_records: list[dict]) -> None:
            records.extend(chunk_records)
            del pending[k]
            advance(len(chunks[k]))

        try:
            while pending:
                for k in self._attempt(dict(pending), hand_cfg, cfg, done):
                    attempts[k] += 1
                if len(pending) == len(chunks) and max(attempts.values()) > cfg.max_retries:
                    raise _never_ran(max(attempts.values()))
                for k in [k for k in pending if attempts[k] > cfg.max_retries]:
                    records.extend(died(pending.pop(k), f"worker died {attempts[k]} times"))
                    advance(len(chunks[k]))
        except BaseException:  # Ctrl-C, SIGTERM, a bug: stop the workers, do not wait for them
            self.close(terminate=True)
            raise
        return records
