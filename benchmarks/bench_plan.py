"""Table 1's planning and fitting (the planner's top grasp and the planner on the superquadric
fitted to each depth image) on 1 and on 2 worker processes, side by side in one run.

evaluate_primitives ran this part in its main process, on one core, before the trials (6 min
18 s of the paper-scale run's 3,000 objects); it now runs on `simulation.workers` processes.
The rows must be the same for any count; the script checks that and prints the wall times
(process start included) and their ratio:

    python benchmarks/bench_plan.py [--objects 600] [--repeats 2]
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
import typer
from bench_evaluate import PARAMS, seeded_test_primitives  # benchmarks/ is the script's path

from graspwgan.core.params import Params
from graspwgan.reports.table1 import method_grasps
from graspwgan.scene.depth import object_yaws, render_at_yaws


def timed_rows(params: Params, objects: list, yaws: np.ndarray, images: np.ndarray,
               workers: int) -> tuple[pd.DataFrame, float]:
    none = {"gan": np.full((len(objects), 11), np.nan)}
    start = time.perf_counter()
    rows = method_grasps(objects, yaws, images, none, params.camera, params.fitting,
                         params.planner, False, workers)
    return rows, time.perf_counter() - start


def main(objects: int = 600, repeats: int = 2) -> None:
    params = Params.load(PARAMS)
    test = seeded_test_primitives(params, objects)
    yaws = object_yaws(len(test), params.evaluate_primitives.seed)
    images = render_at_yaws(test, yaws, params.camera)
    times: dict[int, list[float]] = {1: [], 2: []}
    rows: dict[int, pd.DataFrame] = {}
    for _ in range(repeats):
        for workers in (1, 2):
            rows[workers], seconds = timed_rows(params, test, yaws, images, workers)
            times[workers].append(seconds)
    same = (np.array_equal(np.stack(rows[1]["grasp"]), np.stack(rows[2]["grasp"]),
                           equal_nan=True)
            and rows[1]["estimated_shape"].tolist() == rows[2]["estimated_shape"].tolist())
    one, two = (float(np.median(times[w])) for w in (1, 2))
    print(f"plan + fit, {len(test)} objects: 1 worker {one:.1f} s, 2 workers {two:.1f} s "
          f"(medians of {repeats}); speed-up {one / two:.2f}x; rows identical: {same}")


if __name__ == "__main__":
    typer.run(main)
