"""Ray backend against the local pool: the same planner trials on 2 local workers each way,
alternated in one run (the machine is noisy), records compared bit for bit.

    python benchmarks/bench_ray.py [--trials 400] [--workers 2] [--rounds 2] [--address ADDR]

Ray's start-up (a private instance, or joining `--address`) is timed apart and once: a stage
pays it once per process however many trials it runs.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pandas as pd
from bench_simulation import timed as timed_trials  # benchmarks/ is the script's path

from graspwgan.baselines.planner import plan_grasps
from graspwgan.core.params import EngineConfig, Params
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from graspwgan.sim.engine import trial_engine
from graspwgan.sim.ray_engine import connect


def planner_trials(params: Params, n: int) -> tuple[list, np.ndarray]:
    """The first `n` of the training primitives' top-2 planner grasps."""
    objects = objects_from_table(sample_primitives(params.prep_primitives))
    pairs = [(o, g) for o in objects for g in plan_grasps(o, params.planner, 2)][:n]
    return [o for o, _ in pairs], np.stack([g for _, g in pairs])


def timed(objs, grasps, params: Params, workers: int, engine: EngineConfig
          ) -> tuple[pd.DataFrame, float]:
    """bench_simulation's timed trials, run where `engine` says."""
    with trial_engine(engine):
        return timed_trials(objs, grasps, params.simulation, params.hand, workers)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--params", default="params.yaml")
    ap.add_argument("--trials", type=int, default=400)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--address", default="", help="a Ray cluster to join (default: private)")
    args = ap.parse_args()
    params = Params.load(args.params)
    objs, grasps = planner_trials(params, args.trials)
    ray_engine = EngineConfig("ray", args.address)
    start = time.perf_counter()
    connect(ray_engine, args.workers)
    print(f"Ray start-up ({args.address or 'private instance'}): "
          f"{time.perf_counter() - start:.1f} s, once per process")
    timed(objs[:8], grasps[:8], params, args.workers, ray_engine)  # workers up, imports done
    local_rates, ray_rates = [], []
    for k in range(args.rounds):
        local, t_local = timed(objs, grasps, params, args.workers, EngineConfig())
        remote, t_ray = timed(objs, grasps, params, args.workers, ray_engine)
        pd.testing.assert_frame_equal(local, remote)
        local_rates.append(len(objs) / t_local)
        ray_rates.append(len(objs) / t_ray)
        print(f"round {k + 1}: {len(objs)} trials, local pool {local_rates[-1]:.1f} trials/s "
              f"(process start included), Ray {ray_rates[-1]:.1f} trials/s; records identical")
    ratio = np.median(ray_rates) / np.median(local_rates)
    print(f"median over {args.rounds} rounds: local {np.median(local_rates):.1f}, Ray "
          f"{np.median(ray_rates):.1f} trials/s on {args.workers} workers: Ray/local {ratio:.2f}")


if __name__ == "__main__":
    main()
