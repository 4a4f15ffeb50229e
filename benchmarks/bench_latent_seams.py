"""Does the generator's Jacobian norm tell the samples that hold? (graspwgan.gan.latents)

- `--part samples`: train_success's simulated samples of the training objects
  (`data/evaluation/success_trials.parquet`, regenerated from their seed and checked equal):
  success by the norm's rank within each image, and the ROC AUC of the norm across images.
- `--part table1`: the stage's 600 test objects at its yaws, `--pool` latents each from
  `--seed`: the first latent (a random sample), the steadiest of the first m, and the steadiest
  of the first m among those of the first latent's type (the type shares kept), simulated
  under both protocols and paired against the stage's Baseline
  (`data/evaluation/primitives_trials.parquet`).

Needs `dvc repro` (train_success and evaluate_primitives):

    python benchmarks/bench_latent_seams.py [--part samples|table1|both] [--pool 8]
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
import torch
import typer

from graspwgan.baselines.ranker import roc_auc
from graspwgan.core.grasp import grasp_type_index
from graspwgan.core.params import Params
from graspwgan.gan.latents import jacobian_norms
from graspwgan.gan.sampling import load_generator, sample_grasps, types_to_one_hot
from graspwgan.gan.success import ranker_objects
from graspwgan.objects.datasets import load_split
from graspwgan.reports.tables import paired_difference
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import evaluate_trials, trial_engine


def uniform_latents(b: int, n: int, dim: int, seed: int) -> torch.Tensor:
    """(B, n, dim) z ~ U[-1,1] drawn as `sample_grasps` draws them from `seed` (the samples
    part checks that it regenerates the stage's grasps)."""
    return torch.rand(b, n, dim, generator=torch.Generator().manual_seed(seed)) * 2.0 - 1.0


def norms(generator, images: np.ndarray, z: torch.Tensor) -> np.ndarray:
    """(B, n) Jacobian norm of each image's latents z (B, n, dim)."""
    b, n, dim = z.shape
    with torch.no_grad():
        features = generator.encode(torch.from_numpy(images.reshape(b, -1).astype(np.float32)))
    return jacobian_norms(generator, features.repeat_interleave(n, dim=0),
                          z.reshape(-1, dim)).numpy().reshape(b, n)


def samples_part(params: Params, generator) -> None:
    cfg = params.train_success
    objects = ranker_objects(load_split("primitives", "train"), cfg)
    yaws = object_yaws(len(objects) * cfg.yaws_per_object, cfg.seed)
    scenes = [o for o in objects for _ in range(cfg.yaws_per_object)]
    images = render_at_yaws(scenes, yaws, params.camera)
    n = cfg.samples_per_image
    trials = pd.read_parquet("data/evaluation/success_trials.parquet")
    trials = trials.sort_values(["scene", "sample"]).reset_index(drop=True)
    z = uniform_latents(len(images), n, generator.cfg.latent_dim, cfg.seed)
    grasps = types_to_one_hot(sample_grasps(generator, images, z=z.numpy()))
    if not np.allclose(np.stack(trials["grasp"]), grasps.reshape(-1, 11)):
        raise SystemExit("the regenerated samples differ from success_trials.parquet: rerun "
                         "`dvc repro train_success`")
    j = norms(generator, images, z)
    ok, pushed = trials["success"].to_numpy(bool), trials["disturb_success"].to_numpy(bool)
    print(f"{len(trials)} samples: {ok.mean():.1%} hold, {pushed.mean():.1%} with the pushes; "
          f"ROC AUC of the lower norm across images {roc_auc(-j.ravel(), ok):.3f}")
    rank = j.argsort(axis=1).argsort(axis=1).ravel()
    for k in range(n):
        at = rank == k
        print(f"  rank {k + 1} of {n} by the norm within its image (1: steadiest): "
              f"{ok[at].mean():.1%} hold, {pushed[at].mean():.1%} with the pushes")


def table1_part(params: Params, generator, pool: int, seed: int) -> None:
    objects = load_split("primitives", "test")
    ids = [o.object_id for o in objects]
    yaws = object_yaws(len(objects), params.evaluate_primitives.seed)
    images = render_at_yaws(objects, yaws, params.camera)
    z = uniform_latents(len(images), pool, generator.cfg.latent_dim, seed)
    j = norms(generator, images, z)
    drawn = types_to_one_hot(sample_grasps(generator, images, z=z.numpy()))
    types = grasp_type_index(drawn.reshape(-1, 11)).reshape(drawn.shape[:2])
    rows = np.arange(len(drawn))
    picks = {"first latent (a random sample)": drawn[:, 0]}
    for m in (2, 4, 8, 16, 32):
        if m <= pool:
            picks[f"steadiest of {m}"] = drawn[rows, j[:, :m].argmin(axis=1)]
            same = np.where(types[:, :m] == types[:, :1], j[:, :m], np.inf)
            picks[f"steadiest of {m}, first latent's type"] = drawn[rows, same.argmin(axis=1)]
    records = pd.read_parquet("data/evaluation/primitives_trials.parquet")
    baseline = records[records["method"] == "baseline"].set_index("object_id").loc[ids]
    start = time.perf_counter()
    with trial_engine(params.engine):
        sim = evaluate_trials(objects * len(picks), np.concatenate(list(picks.values())),
                              np.tile(yaws, len(picks)), params.simulation, params.hand)
    print(f"{len(sim)} trials in {time.perf_counter() - start:.0f} s")
    for i, (name, grasps) in enumerate(picks.items()):
        part = sim.iloc[i * len(objects):(i + 1) * len(objects)]
        cols = ["object_id", "success", "disturb_success"]
        both = pd.concat([part.assign(object_id=ids)[cols].assign(method="pick"),
                          baseline.reset_index()[cols].assign(method="baseline")],
                         ignore_index=True)
        diff = [paired_difference(both, "pick", "baseline", col)
                for col in ("success", "disturb_success")]
        share = np.bincount(grasp_type_index(grasps), minlength=4) / len(grasps)
        print(f"{name}: {part['success'].mean():.1%} hold, {part['disturb_success'].mean():.1%} "
              "with the pushes; minus the Baseline " + " / ".join(
                  f"{100 * d['diff']:+.1f} ({100 * d['low']:+.1f} to {100 * d['high']:+.1f})"
                  for d in diff) + f"; type shares {np.round(share, 2).tolist()}")


def main(part: str = "both", pool: int = 8, seed: int = 12345) -> None:
    params = Params.load("params.yaml")
    generator, _ = load_generator("models/primitives")
    if part in ("samples", "both"):
        samples_part(params, generator)
    if part in ("table1", "both"):
        table1_part(params, generator, pool, seed)


if __name__ == "__main__":
    typer.run(main)
