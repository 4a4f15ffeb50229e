"""What the judge and the physics do to the planner: its top grasp under judge variants.

The planner's top grasp on `--objects` seeded test primitives (drawn like the pipeline's test
split, seeded yaws) simulated under: the params judge and physics; the earlier lift judge and
physics (`params-lift-judge.yaml`); the firm judge with the earlier physics; the firm judge with
a 5 cm lag bound instead of 2 cm. Prints success under both protocols by grasp type and the
failure reasons, and the trial rate of each run.

    python benchmarks/bench_judge.py [--objects 90] [--workers 2]
"""

from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import typer
from bench_evaluate import seeded_test_primitives  # benchmarks/ is the script's path

from graspwgan.core.config import read_yaml
from graspwgan.core.grasp import rotate_grasps_about_z
from graspwgan.core.params import Params
from graspwgan.core.profiles import write_profile
from graspwgan.reports.baselines import planner_top_grasp
from graspwgan.scene.depth import object_yaws
from graspwgan.sim.engine import simulate_table

REPO = Path(__file__).resolve().parents[1]


def variants(params: Params) -> dict[str, Params]:
    with tempfile.TemporaryDirectory() as tmp:
        merged = Path(tmp) / "params.yaml"
        write_profile(REPO / "params.yaml", read_yaml(REPO / "params-lift-judge.yaml"), merged)
        old = Params.load(merged)
    earlier_physics = dataclasses.replace(
        params, hand=old.hand, prep_primitives=old.prep_primitives)
    loose = dataclasses.replace(
        params, simulation=dataclasses.replace(params.simulation, follow_fraction=0.5))
    return {"firm judge, params physics": params, "earlier lift judge and physics": old,
            "firm judge, earlier physics": earlier_physics,
            "firm judge, 5 cm lag bound": loose}


def planner_trials(params: Params, n: int) -> tuple[list, pd.DataFrame]:
    objects = seeded_test_primitives(params, n)
    yaws = object_yaws(len(objects), params.evaluate_primitives.seed)
    rows = [{"object_id": o.object_id, "yaw": float(y),
             "grasp": rotate_grasps_about_z(planner_top_grasp(o, params.planner), float(y))[0]}
            for o, y in zip(objects, yaws, strict=True)]
    return objects, pd.DataFrame(rows)


def main(objects: int = 90, workers: int = 2) -> None:
    base = Params.load(REPO / "params.yaml")
    for name, params in variants(base).items():
        sim = dataclasses.replace(params.simulation, workers=workers)
        objs, trials = planner_trials(params, objects)
        start = time.perf_counter()
        rec = simulate_table(trials, objs, sim, params.hand)
        rate = len(rec) / (time.perf_counter() - start)
        print(f"\n== {name}: planner top grasp, {len(rec)} objects: success "
              f"{100 * rec.success.mean():.1f}%, with pushes "
              f"{100 * rec.disturb_success.mean():.1f}% ({rate:.1f} trials/s)")
        by_type = rec.groupby("grasp_type")[["success", "disturb_success"]].agg(["mean", "size"])
        print((by_type * np.where(by_type.columns.get_level_values(1) == "mean", 100, 1))
              .round(1).to_string())
        print("outcomes:", rec["reason"].fillna("success").value_counts().to_dict())
        slipped = rec[rec.reason == "slipped"]
        if len(slipped):
            lag = (sim.lift_height - slipped.lift_height).median()
            print(f"slipped: median lag {100 * lag:.1f} cm, hold slip "
                  f"{1000 * slipped.hold_slip.median():.1f} mm, end speed "
                  f"{1000 * slipped.final_speed.median():.1f} mm/s")


if __name__ == "__main__":
    typer.run(main)
