"""Soft-contact creep and MuJoCo's noslip post-solver: how `hand.noslip_iterations` moves a held
object's slip, the planner's success by grasp type, and the trial rate.

MuJoCo's contacts are soft: its friction constraints give a little under a steady tangential
load, so a held object creeps out of a grip that Coulomb friction would hold. The noslip
post-solver (MuJoCo documentation, XML reference `option/noslip_iterations`) suppresses that
drift after the main solve. The iteration count is chosen from convergence, not success: the
smallest count whose median hold slip of the held objects is within 0.1 mm of the largest
count's. For each count this runs every planner top-2 grasp of the default primitives (the
trials of bench_simulation.py) on `--workers`, with the other params as they are:

    python benchmarks/bench_noslip.py [--iterations 0 --iterations 2 ...] [--workers 2]
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path
from typing import Annotated

import numpy as np
import pandas as pd
import typer

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_simulation import planner_trials  # noqa: E402

from graspwgan.core.grasp import GRASP_TYPES  # noqa: E402
from graspwgan.sim.engine import evaluate_trials  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def measure(pairs: list, hand, sim, iterations: int, workers: int) -> dict:
    """Success by grasp type, the held objects' median hold slip and final speed, trials/s."""
    objects, grasps = [o for o, _ in pairs], np.stack([g for _, g in pairs])
    t0 = time.perf_counter()
    rec = evaluate_trials(objects, grasps, None, sim,
                          dataclasses.replace(hand, noslip_iterations=iterations), workers=workers)
    seconds = time.perf_counter() - t0
    held = rec[rec.success | (rec.reason == "slipped")]
    row = {"noslip iterations": iterations, "trials": len(rec),
           "success %": 100 * rec.success.mean(), "with pushes %": 100 * rec.disturb_success.mean()}
    row |= {f"{t.split('_')[0]} %": 100 * rec[rec.grasp_type == t].success.mean()
            for t in GRASP_TYPES}
    row |= {"held: median hold slip mm": 1000 * held.hold_slip.median(),
            "median final speed mm/s": 1000 * held.final_speed.median(),
            "trials/s": len(rec) / seconds}
    return row


def main(iterations: Annotated[list[int] | None, typer.Option(help="noslip counts")] = None,
         workers: int = 2, params: Path = REPO / "params.yaml") -> None:
    hand, sim, _, pairs = planner_trials(str(params))
    rows = [measure(pairs, hand, sim, n, workers) for n in (iterations or [0, 2, 5, 10, 20, 50])]
    table = pd.DataFrame(rows).set_index("noslip iterations")
    print(table.round(2).to_markdown())
    slip = table["held: median hold slip mm"]
    close = ((slip - slip.iloc[-1]).abs() <= 0.1).to_numpy()
    first = next(i for i in range(len(close)) if close[i:].all())
    print(f"smallest count from which the median hold slip stays within 0.1 mm of "
          f"{slip.index[-1]} iterations': {slip.index[first]}; params.yaml: "
          f"{hand.noslip_iterations}")


if __name__ == "__main__":
    typer.run(main)
