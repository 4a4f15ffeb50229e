"""Do stratified latents cover more of the good grasps than independent ones?

`sampling.latents` draws an image's n latents independently (`uniform`) or as a Latin
hypercube (`stratified`, graspwgan.gan.sampling.stratified): each sample alone is uniform
either way, so any one grasp, the random sample of Table 1 included, is drawn from the same
distribution; only how an image's n samples spread over the latent square, and over the type
bands along z_1, differs. This reruns evaluate_primitives' coverage study (its test objects,
yaws, reference sets from stage baselines_primitives, the success ranker's ranking) with both
draws at several latent seeds, and pairs them seed by seed: the figures move with the draw of
90 objects' samples, so one seed says little. Needs the stages' outputs
(`dvc repro evaluate_primitives`):

    python benchmarks/bench_latent_draw.py [--seeds 1 2 3] [--model models/primitives] \\
        [--hold models/success/hold.pt] [--ranker models/success/primitives.pt]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.params import Params
from graspwgan.gan.holding import attach_hold_head
from graspwgan.gan.sampling import load_generator
from graspwgan.gan.success import rank_samples
from graspwgan.objects.datasets import load_split
from graspwgan.reports.baselines import load_primitive_baselines
from graspwgan.reports.coverage import coverage_metrics
from graspwgan.reports.table1 import coverage_sets, gan_grasps
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import trial_engine

DRAWS = ("uniform", "stratified")
FIGURES = {"pooled_auc": "pooled AUC", "coverage_at_32": "coverage@32",
           "coverage_at_5": "coverage@5", "precision_at_32": "samples that hold",
           "successful_types_ratio": "successful types ratio",
           "types_per_object_where_reference_has_2": "types among 32 where ref >= 2"}


def figures(p: Params, generator, ranker, references, seed: int) -> dict[str, float]:
    """The coverage study's figures of the generator's draw at latent seed `seed`."""
    cfg = p.evaluate_primitives
    objects = load_split("primitives", "test")
    yaws = object_yaws(len(objects), cfg.seed)
    images = render_at_yaws(objects, yaws, p.camera)
    samples = gan_grasps(generator, images, cfg.diversity_samples, seed, cfg.latent_keep)
    scores = rank_samples(ranker, images, samples)
    _, sets = coverage_sets(objects, yaws, samples, scores, p, progress=False,
                            references=references)
    points = np.asarray(generator.cfg.grasp_points, dtype=np.float64)
    return coverage_metrics(sets, points, cfg.coverage_radius, cfg.coverage_angle_deg)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--model", type=Path, default=Path("models/primitives"))
    parser.add_argument("--hold", type=Path, default=Path("models/success/hold.pt"))
    parser.add_argument("--ranker", type=Path, default=Path("models/success/primitives.pt"))
    parser.add_argument("--baselines", type=Path,
                        default=Path("data/evaluation/baselines_primitives"))
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3],
                        help="latent seeds (the stage's: 1)")
    args = parser.parse_args()
    run(args.params, args.model, args.hold, args.ranker, args.baselines, args.seeds)


def run(params: Path, model: Path, hold: Path, ranker: Path, baselines: Path,
        seeds: list[int]) -> None:
    p = Params.load(params)
    references = load_primitive_baselines(baselines).references
    net = load_ranker(ranker)
    runs: dict[str, list[dict[str, float]]] = {d: [] for d in DRAWS}
    start = time.perf_counter()
    with trial_engine(p.engine):
        for seed in seeds:
            for draw in DRAWS:
                sampling = dataclasses.replace(p.sampling, latents=draw)
                generator = attach_hold_head(load_generator(model, sampling=sampling)[0],
                                             hold, sampling.hold_weight)
                m = figures(p, generator, net, references, seed)
                runs[draw].append(m)
                print(f"seed {seed} {draw}: " + ", ".join(
                    f"{name} {m[key]:.3f}" for key, name in FIGURES.items()), flush=True)
    print(f"{len(seeds)} latent seeds, stratified − uniform, mean (min to max over seeds):")
    for key, name in FIGURES.items():
        diff = np.array([s[key] - u[key] for s, u in zip(runs["stratified"], runs["uniform"],
                                                          strict=True)])
        means = {d: np.mean([r[key] for r in runs[d]]) for d in DRAWS}
        print(f"  {name}: uniform {means['uniform']:.3f}, stratified {means['stratified']:.3f}; "
              f"{diff.mean():+.3f} ({diff.min():+.3f} to {diff.max():+.3f})")
    print(f"{2 * len(seeds)} coverage studies in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
