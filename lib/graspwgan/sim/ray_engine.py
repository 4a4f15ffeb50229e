"""Ray as the trial engine's scale-out backend (`engine.backend: ray`).

The local pool stops at one machine. With Ray, each chunk of trials is one Ray task, so the
same stage spreads over every CPU of a cluster (`ray start --head` on one machine, `ray start
--address <head>:6379` on the others, `engine.ray_address: auto`; docs/benchmarks.md). Each
trial is a pure function of its inputs and the records are sorted by trial index, so they are
the same, bit for bit, as the local pool's for any number of workers (tests/test_ray.py).

A task whose worker process dies is retried by Ray up to `simulation.max_retries` times and
then recorded as `worker_died`, as the local pool does; an exception inside a trial is a bug
and stops the run. Without an address a private Ray instance with `simulation.workers` CPUs
is started on first use and stopped when the process exits; if the stage is killed, a reaper
ends what Ray leaves running (graspwgan.core.lifetime.reap_when_gone). Every node needs
graspwgan installed with the same lock (`make install`), as the workers import it.
"""

from __future__ import annotations

import atexit
from collections.abc import Callable

from graspwgan.core.errors import UsageError, WorkerPoolError
from graspwgan.core.lifetime import reap_when_gone
from graspwgan.core.params import EngineConfig, HandConfig, SimulationConfig

Chunk = list  # list of engine tasks (index, object, grasp, yaw)


def _ray():
    try:
        import ray
    except ImportError:  # pragma: no cover - ray is in the lock; a trimmed install may lack it
        raise UsageError("engine.backend: ray needs the `ray` package (pip install ray)") from None
    return ray


def connect(engine: EngineConfig, workers: int):
    """The `ray` module, initialised once per process: joined to `engine.ray_address`, or a
    private instance with `workers` CPUs (shut down at exit)."""
    ray = _ray()
    if not ray.is_initialized():
        if engine.ray_address:
            ray.init(address=engine.ray_address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
            reap_when_gone()
        atexit.register(ray.shutdown)
    return ray


def run_on_ray(chunks: list[Chunk], run_chunk: Callable, died: Callable, hand_cfg: HandConfig,
               cfg: SimulationConfig, engine: EngineConfig, workers: int,
               advance: Callable[[int], None]) -> list[dict]:
    """The records of every chunk, run as Ray tasks (`run_chunk(chunk, hand_cfg, cfg)`);
    `died(chunk, why)` gives the records of a chunk whose worker died past its retries."""
    ray = connect(engine, workers)
    task = ray.remote(num_cpus=1, max_retries=cfg.max_retries)(run_chunk)
    hand_ref, cfg_ref = ray.put(hand_cfg), ray.put(cfg)
    pending = {task.remote(chunk, hand_ref, cfg_ref): k for k, chunk in enumerate(chunks)}
    records: list[dict] = []
    lost = 0
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            k = pending.pop(done[0])
            try:
                records += ray.get(done[0])
            except ray.exceptions.WorkerCrashedError as exc:
                lost += 1
                records += died(chunks[k], f"worker died {cfg.max_retries + 1} times: "
                                           f"{type(exc).__name__}")
            advance(len(chunks[k]))
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    if chunks and lost == len(chunks):
        raise WorkerPoolError(f"no Ray task of the {len(chunks)} finished: every worker died "
                              "(can the nodes import graspwgan?)")
    return records
