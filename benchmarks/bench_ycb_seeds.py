"""YCB best of 5 over training seeds on fresh scenes: is the GAN's lead over sample-and-rank
more than one training run's luck? (issue 15's YCB goal: GAN ≥ discriminative + 3 points as a
mean over ≥ 3 training seeds on ≥ 360 scenes.)

train@ycb is retrained with each extra `--seeds` value (the same data, params and starting
networks as the stage, only `train.ycb.seed` changed) into `--work`; seed 0 is the stage's
`models/ycb`. Every GAN and the discriminative baseline are then judged on the same
`--yaws` scenes per test object, drawn with `--scene-seed` (evaluate_ycb's scenes use seed 0):

    python benchmarks/bench_ycb_seeds.py [--seeds 1 2] [--yaws 24] [--scene-seed 1] \\
        [--latents uniform stratified]

`--latents` judges every GAN with each of the given latent draws (`sampling.latents`) on the
same scenes and seeds, paired; without it, the params' draw.

Run after `dvc repro evaluate_ycb`; about 15 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.params import Params
from graspwgan.gan.batches import ShardDataset
from graspwgan.gan.heading import HeadingFrame
from graspwgan.gan.networks import DepthRange
from graspwgan.gan.sampling import load_generator
from graspwgan.gan.trainer import train
from graspwgan.objects.datasets import load_split
from graspwgan.reports.tables import wilson_interval
from graspwgan.reports.ycb import gan_top, scene_outcomes
from graspwgan.reports.ycb_baselines import GPD_STREAM, ranked_top, scene_yaws
from graspwgan.scene.depth import DepthRenderer
from graspwgan.sim.engine import simulate_table
from graspwgan.ycb.candidates import object_rng


def train_seed(params: Params, seed: int, out: Path) -> Path:
    """train@ycb with `train.ycb.seed = seed` into `out` (resumes a complete run there)."""
    cfg = dataclasses.replace(params.train["ycb"], seed=seed)
    frame = HeadingFrame(cfg.frame, params.model.frame_table_margin, params.camera)
    data = ShardDataset(Path("data/shards/ycb"), cfg.batch_size, cfg.seed,
                        cfg.max_rows_in_memory, frame)
    init = Path("models") / cfg.init_from if cfg.init_from else None
    cam = params.camera
    train(data, params.model, cfg, DepthRange(cam.near, cam.far), out, camera=cam,
          init_dir=init)
    return out


def proposals(params: Params, objects: list, generators: dict[str, object], ranker
              ) -> pd.DataFrame:
    """Each GAN's first 5 samples and the ranker's best 5 GPD candidates, per scene."""
    cfg, cam = params.evaluate_ycb, params.camera
    by_id, renderer, rows = {o.object_id: o for o in objects}, DepthRenderer(cam), []
    for oid, k, yaw in scene_yaws(list(by_id), cfg):
        image = renderer.render_rotations(by_id[oid], np.array([yaw]))[0]
        seed = int(object_rng(cfg.seed, oid, k + 2).integers(2**31))
        methods = {name: gan_top(g, image, cfg.grasps, seed) for name, g in generators.items()}
        methods["discriminative"], _ = ranked_top(
            ranker, by_id[oid], yaw, image, cfg.grasps, cam, params.gpd,
            object_rng(cfg.seed, oid, GPD_STREAM + 100 * k))
        rows += [{"method": m, "object_id": oid, "scene": k, "yaw": yaw, "rank": r, "grasp": g}
                 for m, grasps in methods.items() for r, g in enumerate(grasps)]
    return pd.DataFrame(rows)


def best_of_k(trials: pd.DataFrame, params: Params, objects: list, method: str) -> pd.Series:
    """Per-scene best-of-k success of one method's rows."""
    mine = trials[trials["method"] == method].assign(method="gan")
    scenes = scene_outcomes(mine, [o.object_id for o in objects], params.evaluate_ycb)
    return scenes[scenes["method"] == "gan"]["best_of_k"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--params", default="params.yaml")
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--yaws", type=int, default=24, help="scenes per test object")
    ap.add_argument("--scene-seed", type=int, default=1)
    ap.add_argument("--work", default="models/seeds", help="where the extra GANs are trained")
    ap.add_argument("--latents", nargs="*", choices=("uniform", "stratified"),
                    help="latent draws to judge (default: the params')")
    args = ap.parse_args()
    params = Params.load(args.params)
    dirs = {"seed 0": Path("models/ycb")}
    dirs |= {f"seed {s}": train_seed(params, s, Path(args.work) / f"ycb-seed{s}")
             for s in args.seeds}
    params = dataclasses.replace(params, evaluate_ycb=dataclasses.replace(
        params.evaluate_ycb, seed=args.scene_seed, yaws_per_object=args.yaws))
    objects = load_split("ycb", "test")
    draws = args.latents or [params.sampling.latents]
    named = {draw: {f"{name} {draw}" if len(draws) > 1 else name: d for name, d in dirs.items()}
             for draw in draws}
    generators = {label: load_generator(  # as evaluate_ycb
        d, sampling=dataclasses.replace(params.sampling, latents=draw))[0]
        for draw in draws for label, d in named[draw].items()}
    proposed = proposals(params, objects, generators, load_ranker("models/ranker.pt"))
    trials = simulate_table(proposed, objects, params.simulation, params.hand, progress=True)
    rates = {}
    for method in (*generators, "discriminative"):
        ok = best_of_k(trials, params, objects, method)
        lo, hi = wilson_interval(int(ok.sum()), len(ok))
        rates[method] = ok.mean()
        print(f"{method:>14}: best of {params.evaluate_ycb.grasps} {100 * ok.mean():.1f}% "
              f"({int(ok.sum())}/{len(ok)}; {100 * lo:.1f}-{100 * hi:.1f})")
    for draw in draws:
        gan_mean = np.mean([rates[m] for m in named[draw]])
        lead = gan_mean - rates["discriminative"]
        print(f"GAN ({draw} latents) mean over {len(named[draw])} seeds {100 * gan_mean:.1f}%, "
              f"discriminative {100 * rates['discriminative']:.1f}%: lead {100 * lead:+.1f} "
              "points (goal +3)")


if __name__ == "__main__":
    main()
