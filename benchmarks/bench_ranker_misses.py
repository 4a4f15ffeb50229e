"""Where does the success ranker's pick miss? From train_success's own simulated samples
(`data/evaluation/success_trials.parquet`) and its ranker (`models/success/primitives.pt`),
no new simulation: on the held-out training images where some sample holds, the ranker's
pick against the samples that hold, by the picked sample's type and failure, and by the
object's shape and narrower footprint width. Run after `dvc repro train_success`:

    python benchmarks/bench_ranker_misses.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.params import Params
from graspwgan.gan.success import held_out_objects, score_samples
from graspwgan.objects.datasets import load_split
from graspwgan.scene.depth import render_at_yaws

PARAMS = Path("params.yaml")


def picks(trials: pd.DataFrame) -> pd.DataFrame:
    """Each scene's top-scored sample (`_score`), with whether any sample of it holds."""
    top = trials.sort_values(["scene", "_score"], ascending=[True, False]).groupby("scene").head(1)
    any_hold = trials.groupby("scene")["success"].any()
    return top.assign(any_hold=top["scene"].map(any_hold).to_numpy())


def main() -> None:
    p = Params.load(PARAMS)
    trials = pd.read_parquet("data/evaluation/success_trials.parquet")
    objects = {o.object_id: o for o in load_split("primitives", "train")}
    held = held_out_objects(trials["object_id"].tolist(), p.train_success.validation_share,
                            p.train_success.seed)
    part = trials[trials["object_id"].isin(held)].reset_index(drop=True)
    scenes = part.groupby("scene").first()
    images = np.zeros((int(trials["scene"].max()) + 1, 32, 32), dtype=np.float32)
    images[scenes.index.to_numpy()] = render_at_yaws(
        [objects[i] for i in scenes["object_id"]], scenes["yaw"].to_numpy(), p.camera)
    part["_score"] = score_samples(load_ranker("models/success/primitives.pt"), images, part)
    width = {i: min(o.size[:2]) for i, o in objects.items()}
    top = picks(part)
    top = top.assign(width_cm=100 * top["object_id"].map(width))
    can = top[top["any_hold"]]
    print(f"{len(top)} held-out images; some sample holds on {len(can)}; the pick holds on "
          f"{int(can['success'].sum())} of those ({can['success'].mean():.1%})")
    missed = can[~can["success"]]
    print("missed picks by type:", missed["grasp_type"].value_counts().to_dict())
    print("missed picks by failure:", missed["reason"].value_counts().to_dict())
    holds = part[part["success"]]
    print("the samples that hold on those images, by type:",
          holds[holds["scene"].isin(missed["scene"])]["grasp_type"].value_counts().to_dict())
    bins = pd.cut(can["width_cm"], [0, 4, 6, 7.5, 9, 99])
    table = can.groupby([can["shape"], bins], observed=True)["success"].agg(["size", "mean"])
    print("pick holds where some sample does, by shape and narrower width (cm):")
    print(table.to_string(float_format=lambda v: f"{v:.2f}"))
    none = top[~top["any_hold"]]
    counts = none.groupby([none["shape"], pd.cut(none["width_cm"], [0, 4, 6, 7.5, 9, 99])],
                          observed=True).size()
    print("images where no sample holds, by shape and narrower width (cm): " + ", ".join(
        f"{shape} {band.left:g}-{band.right:g}: {n}" for (shape, band), n in counts.items()))
    gap = part.groupby("scene")["_score"].agg(lambda s: s.nlargest(2).diff().abs().iloc[-1])
    print(f"score margin of the pick over the runner-up, missed vs held: "
          f"{gap[missed['scene']].median():.3f} vs "
          f"{gap[can[can['success']]['scene']].median():.3f} (medians)")


if __name__ == "__main__":
    typer.run(main)
