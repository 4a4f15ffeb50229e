"""Parallel evaluation engine: many independent grasp trials across worker processes.

Trials are cut into chunks of `simulation.chunk_size` and sent to a pool of spawned worker
processes (`graspwgan.sim.pool`: its crash retries, its errors, and why its workers start
light). Each trial is a pure function of (object, grasp, yaw, configs), so the records are
identical for 1 and N workers; they are keyed and sorted by trial index. Inside a
`trial_engine` block, which every stage that simulates opens once around its work, the
workers stay up from the first call to the block's end; outside one, a call starts and stops
its own. With `engine.backend: ray` the same chunks run as Ray tasks
(`graspwgan.sim.ray_engine`), for a cluster of machines; the records are the same.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from graspwgan.core.params import EngineConfig, HandConfig, SimulationConfig
from graspwgan.core.progress import make_progress
from graspwgan.scene.spec import SceneObject
from graspwgan.sim.pool import WorkerPool
from graspwgan.sim.trial import TrialOutcome
from graspwgan.sim.worker import Task, died, run_chunk

COLUMNS = ["trial", "object_id", "shape", "grasp_type", *TrialOutcome.__dataclass_fields__]


@dataclass
class _Block:
    """One `trial_engine` block: where its trials run, and its local pools by worker count
    (None outside any block: each call then has a pool of its own)."""
    engine: EngineConfig
    pools: dict[int, WorkerPool] | None = field(default_factory=dict)


_BLOCKS = [_Block(EngineConfig(), pools=None)]  # the innermost last; local by default


@contextmanager
def trial_engine(engine: EngineConfig) -> Iterator[None]:
    """Run the trials of this block where `engine` says (`engine` params section), on
    workers kept up until the block ends. A context, not an argument, because where trials
    run changes no result: the stages set it once around their work instead of passing it
    through every function that simulates."""
    block = _Block(engine)
    _BLOCKS.append(block)
    try:
        yield
    finally:
        _BLOCKS.pop()
        for pool in block.pools.values():
            pool.close()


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


def _run_local(chunks: list[list[Task]], hand_cfg: HandConfig, cfg: SimulationConfig,
               workers: int, advance) -> list[dict]:
    """On this block's pool of `workers`, or on a pool for this call alone outside a block."""
    pools = _BLOCKS[-1].pools
    if pools is None:
        pool = WorkerPool(workers)
        try:
            return pool.run(chunks, hand_cfg, cfg, advance)
        finally:
            pool.close()
    if workers not in pools:
        pools[workers] = WorkerPool(workers)
    return pools[workers].run(chunks, hand_cfg, cfg, advance)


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
    engine = _BLOCKS[-1].engine
    with _progress(progress, len(tasks)) as advance:
        if engine.backend == "ray":
            from graspwgan.sim.ray_engine import run_on_ray

            records = run_on_ray(chunks, run_chunk, died, hand_cfg, cfg, engine, workers,
                                 advance)
        elif workers <= 1:
            records = []
            for c in chunks:
                records += run_chunk(c, hand_cfg, cfg)
                advance(len(c))
        else:
            records = _run_local(chunks, hand_cfg, cfg, workers, advance)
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
