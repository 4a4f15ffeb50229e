"""Does the success ranker's Table 1 pick hold over ranker seeds?

One retrained ranker moves its pick by a point or two (docs/reproducibility.md), and its pick
sits at the goal's margin (≥ Baseline − 2 points under both protocols). This trains the
ranker again on train_success's own simulated samples (`data/evaluation/success_trials.parquet`:
no new training trials) with each `--seeds` seed, lets each pick among the stage's 32 GAN
samples of the 600 Table 1 test objects (the same objects, yaws and latents as
evaluate_primitives), simulates the picks under both protocols and pairs them with the
committed Baseline records of the same objects. Seed `train_success.ranker.seed` reproduces
the committed pick, which checks that the rest is the stage's computation. Needs a `dvc repro`:

    python benchmarks/bench_ranker_seeds.py [--seeds 0 --seeds 1 --seeds 2]
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import typer

from graspwgan.core.params import Params
from graspwgan.gan.sampling import load_generator
from graspwgan.gan.success import SampleTrials, fit_success_ranker, rank_samples
from graspwgan.objects.datasets import load_split
from graspwgan.reports.table1 import PROTOCOLS, gan_grasps
from graspwgan.reports.tables import paired_difference
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import evaluate_trials, trial_engine

TRIALS = Path("data/evaluation/success_trials.parquet")
TABLE1 = Path("data/evaluation/primitives_trials.parquet")
SEEDS = typer.Option([0, 1, 2], help="ranker seeds, one ranker each")


def training_samples(params: Params) -> SampleTrials:
    """train_success's simulated samples with their scenes' depth images re-rendered."""
    trials = pd.read_parquet(TRIALS)
    trials = trials.assign(grasp=trials["grasp"].map(np.asarray))
    by_id = {o.object_id: o for o in load_split("primitives", "train")}
    scenes = trials.groupby("scene", sort=True)[["object_id", "yaw"]].first()
    images = render_at_yaws([by_id[i] for i in scenes["object_id"]], scenes["yaw"].to_numpy(),
                            params.camera)
    return SampleTrials(trials, images)


def picks_records(params: Params, nets: dict[int, object]) -> pd.DataFrame:
    """Each ranker's pick of the stage's GAN samples on the Table 1 objects, simulated."""
    cfg = params.evaluate_primitives
    objects = load_split("primitives", "test")
    yaws = object_yaws(len(objects), cfg.seed)
    images = render_at_yaws(objects, yaws, params.camera)
    generator, _ = load_generator("models/primitives")
    many = gan_grasps(generator, images, cfg.diversity_samples, cfg.seed + 1, cfg.latent_keep)
    out = []
    with trial_engine(params.engine):
        for seed, net in nets.items():
            pick = many[np.arange(len(many)), rank_samples(net, images, many).argmax(axis=1)]
            sim = evaluate_trials(objects, pick, yaws, params.simulation, params.hand,
                                  progress=True)
            out.append(sim.assign(method=f"seed {seed}"))
    return pd.concat(out, ignore_index=True)


def main(seeds: list[int] = SEEDS) -> None:
    p = Params.load(Path("params.yaml"))
    cfg = dataclasses.replace(p.train_success, ranker=dataclasses.replace(
        p.train_success.ranker, near=p.camera.near, far=p.camera.far))
    data = training_samples(p)
    nets = {s: fit_success_ranker(data, dataclasses.replace(
        cfg, ranker=dataclasses.replace(cfg.ranker, seed=s)))[0] for s in seeds}
    committed = pd.read_parquet(TABLE1)
    records = pd.concat([committed[committed["method"].isin(["baseline", "gan_ranked"])],
                         picks_records(p, nets)], ignore_index=True)
    print("success, and minus the Baseline (paired, 95% interval), 600 Table 1 objects:")
    for method in ["gan_ranked", *[f"seed {s}" for s in seeds]]:
        part = records[records["method"] == method]
        cells = [f"{col} {100 * part[col].mean():.1f} %, {100 * d['diff']:+.1f} "
                 f"({100 * d['low']:+.1f} to {100 * d['high']:+.1f})"
                 for col in PROTOCOLS
                 for d in [paired_difference(records, method, "baseline", col)]]
        name = "committed pick" if method == "gan_ranked" else method
        print(f"  {name}: " + "; ".join(cells))
    diffs = {col: [paired_difference(records, f"seed {s}", "baseline", col)["diff"]
                   for s in seeds] for col in PROTOCOLS}
    print("mean over the seeds: " + "; ".join(
        f"{col} {100 * np.mean(v):+.1f} points" for col, v in diffs.items()))


if __name__ == "__main__":
    typer.run(main)
