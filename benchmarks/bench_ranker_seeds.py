"""Does the success ranker's Table 1 pick hold over ranker seeds?

One retrained ranker moves its pick by a point or two (docs/reproducibility.md), and its pick
sits at the goal's margin (≥ Baseline − 2 points under both protocols). This trains the
ranker again on train_success's own simulated samples (`data/evaluation/success_trials.parquet`:
no new training trials) with each `--seeds` seed, lets each pick among the stage's 32 GAN
samples of the 600 Table 1 test objects (the same objects, yaws and latents as
evaluate_primitives), simulates the picks under both protocols and pairs them with the
committed Baseline records of the same objects. Seed `train_success.ranker.seed` reproduces
the committed pick, which checks that the rest is the stage's computation. Needs a `dvc repro`:

    python benchmarks/bench_ranker_seeds.py [--seeds 0 --seeds 1 --seeds 2] [--ensemble 3]

With `--ensemble K`, each run of K consecutive seeds also picks by its rankers' mean
probability (seeds 0-5 with K = 3: two ensembles, whose difference is the ensemble's own
seed spread).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import typer

from graspwgan.core.params import Params
from graspwgan.gan.sampling import load_generator
from graspwgan.gan.success import (
    SampleTrials,
    fit_success_ranker,
    rank_samples,
    success_config,
)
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


def table1_samples(params: Params) -> tuple[list, np.ndarray, np.ndarray, np.ndarray]:
    """The Table 1 objects, their yaws, depth images and the stage's GAN samples of each."""
    cfg = params.evaluate_primitives
    objects = load_split("primitives", "test")
    yaws = object_yaws(len(objects), cfg.seed)
    images = render_at_yaws(objects, yaws, params.camera)
    generator, _ = load_generator("models/primitives")
    many = gan_grasps(generator, images, cfg.diversity_samples, cfg.seed + 1, cfg.latent_keep)
    return objects, yaws, images, many


def picks_records(params: Params, scores: dict[str, np.ndarray], objects: list,
                  yaws: np.ndarray, many: np.ndarray) -> pd.DataFrame:
    """The best-scored sample of each object under each ranking (name → (N, n) scores),
    simulated under both protocols; a sample two rankings both pick is simulated once (a
    trial is a pure function of object, grasp and yaw)."""
    picks = {name: score.argmax(axis=1) for name, score in scores.items()}
    pairs = sorted({(i, int(j)) for pick in picks.values() for i, j in enumerate(pick)})
    rows = np.array(pairs)
    with trial_engine(params.engine):
        sim = evaluate_trials([objects[i] for i in rows[:, 0]], many[rows[:, 0], rows[:, 1]],
                              yaws[rows[:, 0]], params.simulation, params.hand, progress=True)
    where = {pair: k for k, pair in enumerate(pairs)}
    return pd.concat([sim.iloc[[where[(i, int(j))] for i, j in enumerate(pick)]]
                      .assign(method=name) for name, pick in picks.items()], ignore_index=True)


def rankings(nets: dict[int, object], images: np.ndarray, many: np.ndarray, ensemble: int
             ) -> dict[str, np.ndarray]:
    """Each seed's scores, and with `ensemble` > 1 the mean probability of each run of
    `ensemble` consecutive seeds (a deep ensemble, Lakshminarayanan et al. 2017)."""
    single = {s: rank_samples(net, images, many) for s, net in nets.items()}
    out = {f"seed {s}": v for s, v in single.items()}
    seeds = list(single)
    for i in range(0, len(seeds) - ensemble + 1, ensemble) if ensemble > 1 else ():
        group = seeds[i:i + ensemble]
        out[f"ensemble of seeds {', '.join(map(str, group))}"] = np.mean(
            [single[s] for s in group], axis=0)
    return out


def print_rows(records: pd.DataFrame, names: list[str]) -> None:
    for method in names:
        part = records[records["method"] == method]
        cells = [f"{col} {100 * part[col].mean():.1f} %, {100 * d['diff']:+.1f} "
                 f"({100 * d['low']:+.1f} to {100 * d['high']:+.1f})"
                 for col in PROTOCOLS
                 for d in [paired_difference(records, method, "baseline", col)]]
        name = "committed pick" if method == "gan_ranked" else method
        print(f"  {name}: " + "; ".join(cells))


def main(seeds: list[int] = SEEDS, ensemble: int = 1) -> None:
    p = Params.load(Path("params.yaml"))
    cfg = success_config(p.train_success, p.camera)
    data = training_samples(p)
    nets = {s: fit_success_ranker(data, dataclasses.replace(
        cfg, ranker=dataclasses.replace(cfg.ranker, seed=s)))[0] for s in seeds}
    objects, yaws, images, many = table1_samples(p)
    scores = rankings(nets, images, many, ensemble)
    committed = pd.read_parquet(TABLE1)
    records = pd.concat([committed[committed["method"].isin(["baseline", "gan_ranked"])],
                         picks_records(p, scores, objects, yaws, many)], ignore_index=True)
    print("success, and minus the Baseline (paired, 95% interval), 600 Table 1 objects:")
    print_rows(records, ["gan_ranked", *scores])
    for kind in ("seed", "ensemble"):
        names = [n for n in scores if n.startswith(kind)]
        if names:
            means = {col: np.mean([paired_difference(records, n, "baseline", col)["diff"]
                                   for n in names]) for col in PROTOCOLS}
            print(f"mean over the {kind}s' picks: " + "; ".join(
                f"{col} {100 * v:+.1f} points" for col, v in means.items()))


if __name__ == "__main__":
    typer.run(main)
