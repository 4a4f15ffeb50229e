"""Parallel evaluation engine: many independent grasp trials across worker processes.

Trials are cut into chunks of `simulation.chunk_size` and sent to a spawn-context process pool
(spawn, not fork: MuJoCo and torch hold threads and GL state a fork would copy half-way). Each
trial is a pure function of (object, grasp, yaw, configs), so the records are identical for 1
and N workers; they are keyed and sorted by trial index. If a worker dies (segfault, OOM kill),
the pool breaks: the finished chunks are kept, a fresh pool reruns only the unfinished ones, up
to `simulation.max_retries` times per chunk, so no trial is lost or counted twice. A chunk that
still cannot finish is recorded as `worker_died` with the reason, never silently dropped; if no
chunk ever finished, the pool itself is broken (a script without an `if __name__ ==
"__main__":` guard under spawn, workers that cannot import graspwgan) and the run stops with a
`WorkerPoolError` instead of recording every trial as a failure. Workers
die with the process that started them (`graspwgan.core.lifetime`), and an interrupted run
drops its queued chunks instead of waiting for them. Inside `trial_engine` with
`engine.backend: ray` the same chunks run as Ray tasks (`graspwgan.sim.ray_engine`), for a
cluster of machines; the records are the same.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager

import numpy as np
import pandas as pd

from graspwgan.core.errors import WorkerPoolError
from graspwgan.core.grasp import GRASP_DIM, TYPE
from graspwgan.core.lifetime import die_with_parent
from graspwgan.core.params import EngineConfig, HandConfig, SimulationConfig
from graspwgan.core.progress import make_progress
from graspwgan.scene.spec import SceneObject
from graspwgan.sim.trial import TrialOutcome, failed, grasp_type_name, run_trial

COLUMNS = ["trial", "object_id", "shape", "grasp_type", *TrialOutcome.__dataclass_fields__]
Task = tuple[int, SceneObject, np.ndarray, float]

# Tests set this to a file path: the first worker to see the path missing creates it and dies,
# which exercises the retry path exactly once.
CRASH_ONCE_ENV = "GRASPWGAN_TEST_CRASH_ONCE"


_ENGINE = [EngineConfig()]  # the innermost `trial_engine`; local by default


@contextmanager
def trial_engine(engine: EngineConfig) -> Iterator[None]:
    """Run the trials of this block where `engine` says (`engine` params section). A context,
    not an argument, because where trials run changes no result: the stages set it once
    around their work instead of passing it through every function that simulates."""
    _ENGINE.append(engine)
    try:
        yield
    finally:
        _ENGINE.pop()


NO_GRASP = "none"  # the grasp_type of a method's "no grasp" (a NaN stand-in), never a type


def type_label(grasp: np.ndarray) -> str:
    """The grasp type's name; `NO_GRASP` when the type part is not finite (the NaN grasp a
    method stands in when it proposes nothing), so such a trial never counts for a type
    (argmax of NaNs would call it two_finger_precision); "invalid" for a malformed vector."""
    g = np.asarray(grasp, dtype=np.float64).ravel()
    if g.shape != (GRASP_DIM,):
        return "invalid"
    if not np.all(np.isfinite(g[TYPE])):
        return NO_GRASP
    return grasp_type_name(g)


def _record(index: int, obj: SceneObject, grasp: np.ndarray, out: TrialOutcome) -> dict:
    return {"trial": index, "object_id": obj.object_id, "shape": obj.shape,
            "grasp_type": type_label(grasp), **out.as_dict()}


def _run_chunk(tasks: list[Task], hand_cfg: HandConfig, cfg: SimulationConfig) -> list[dict]:
    marker = os.environ.get(CRASH_ONCE_ENV)
    if marker and mp.parent_process() is not None and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(17)
    return [_record(i, obj, g, run_trial(obj, g, hand_cfg, cfg, yaw)) for i, obj, g, yaw in tasks]


def _chunks(tasks: list[Task], size: int) -> list[list[Task]]:
    return [tasks[i:i + size] for i in range(0, len(tasks), size)]


def by_scene(tasks: list[Task]) -> list[Task]:
    """The tasks with those of one scene (object and yaw) next to each other, scenes in the
    order first seen: a worker then compiles a scene once for its trials there
    (`compiled_model` caches it) instead of once per trial, as when the methods of a table
    take turns. The records are keyed by trial index, so the order changes none of them."""
    scenes: dict[tuple[SceneObject, float], list[Task]] = {}
    for task in tasks:
        scenes.setdefault((task[1], task[3]), []).append(task)
    return [task for scene in scenes.values() for task in scene]


def _died(chunk: list[Task], why: str) -> list[dict]:
    return [_record(i, obj, g, failed("worker_died", why))
            for i, obj, g, _ in chunk]


def _pool_never_ran(attempts: int) -> WorkerPoolError:
    return WorkerPoolError(
        f"the trial worker pool finished no trial in {attempts} attempts: a script that runs "
        "trials needs an `if __name__ == '__main__':` guard (spawn start method), and the "
        "workers must be able to import graspwgan")


def _run_pool(chunks: list[list[Task]], hand_cfg: HandConfig, cfg: SimulationConfig,
              workers: int, advance) -> list[dict]:
    records: list[dict] = []
    pending = dict(enumerate(chunks))
    attempts = dict.fromkeys(pending, 0)
    while pending:
        before = set(mp.active_children())
        pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"),
                                   initializer=_worker_init, initargs=(os.getpid(),))
        try:
            futures: dict[Future, int] = {
                pool.submit(_run_chunk, c, hand_cfg, cfg): k for k, c in pending.items()}
            for fut, k in futures.items():
                try:
                    records += fut.result()
                except BrokenProcessPool:
                    attempts[k] += 1
                    continue
                del pending[k]
                advance(len(chunks[k]))
        except BaseException:  # Ctrl-C, SIGTERM: stop the workers, do not wait for their chunks
            for process in set(mp.active_children()) - before:
                process.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
        if len(pending) == len(chunks) and max(attempts.values()) > cfg.max_retries:
            raise _pool_never_ran(max(attempts.values()))
        for k in [k for k in pending if attempts[k] > cfg.max_retries]:
            records += _died(pending.pop(k), f"worker died {attempts[k]} times")
            advance(len(chunks[k]))
    return records


def _worker_init(owner: int) -> None:
    """A worker ends with the process that started it (a killed stage leaves no workers)."""
    die_with_parent(signal.SIGKILL, owner)


def evaluate_trials(objects: Sequence[SceneObject], grasps: np.ndarray,
                    yaws: np.ndarray | None, cfg: SimulationConfig, hand_cfg: HandConfig,
                    workers: int | None = None, progress: bool = False) -> pd.DataFrame:
    """Run trial i = (objects[i], grasps[i], yaws[i]) for all i; one row per trial, by index.

    `workers` defaults to `cfg.workers`; 1 runs in this process (same records, no spawn cost).
    Inside `trial_engine` with the ray backend, the chunks run as Ray tasks instead.
    """
    grasps = np.asarray(grasps, dtype=np.float64).reshape(len(objects), -1)
    yaws = np.zeros(len(objects)) if yaws is None else np.asarray(yaws, dtype=np.float64)
    if len(yaws) != len(objects):
        raise ValueError(f"{len(objects)} objects but {len(yaws)} yaws")
    tasks: list[Task] = [(i, o, grasps[i], float(yaws[i])) for i, o in enumerate(objects)]
    workers = cfg.workers if workers is None else workers
    chunks = _chunks(by_scene(tasks), cfg.chunk_size)
    engine = _ENGINE[-1]
    with _progress(progress, len(tasks)) as advance:
        if engine.backend == "ray":
            from graspwgan.sim.ray_engine import run_on_ray

            records = run_on_ray(chunks, _run_chunk, _died, hand_cfg, cfg, engine, workers,
                                 advance)
        elif workers <= 1:
            records = []
            for c in chunks:
                records += _run_chunk(c, hand_cfg, cfg)
                advance(len(c))
        else:
            records = _run_pool(chunks, hand_cfg, cfg, workers, advance)
    df = pd.DataFrame(records, columns=COLUMNS).sort_values("trial", kind="stable")
    if not df["trial"].is_unique or len(df) != len(tasks):
        raise RuntimeError("evaluation lost or duplicated trials")  # guard; should not happen
    return df.reset_index(drop=True)


class _progress:
    """A rich progress bar (or nothing) exposing `advance(n)`."""

    def __init__(self, enabled: bool, total: int):
        self.enabled, self.total = enabled, total

    def __enter__(self):
        if not self.enabled:
            return lambda n: None

        self.bar = make_progress()
        self.bar.start()
        task = self.bar.add_task("grasp trials", total=self.total)
        return lambda n: self.bar.advance(task, n)

    def __exit__(self, *exc) -> None:
        if self.enabled:
            self.bar.stop()


def simulate_table(table: pd.DataFrame, objects: Sequence[SceneObject], cfg: SimulationConfig,
                   hand_cfg: HandConfig, progress: bool = False) -> pd.DataFrame:
    """`table` (columns object_id, grasp, yaw) joined with the simulated record of each row."""
    by_id = {o.object_id: o for o in objects}
    sim = evaluate_trials([by_id[i] for i in table["object_id"]],
                          np.stack(table["grasp"].to_numpy()), table["yaw"].to_numpy(),
                          cfg, hand_cfg, progress=progress)
    return pd.concat([table.reset_index(drop=True), sim.drop(columns=["object_id", "shape"])],
                     axis=1)
