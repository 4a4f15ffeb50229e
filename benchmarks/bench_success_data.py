"""Does the success ranker (stage train_success) pick better with more simulated samples?

The GAN's samples of every training object at `--yaws` seeded yaws are simulated once (both
protocols; 8 samples an image, as train_success). The ranker is then trained, for each ranker
seed, on the first yaw of each training object (what `train_success.yaws_per_object: 1`
gives) and on all of its yaws, and both are judged on the same held-out objects at all of
their yaws: the success of their pick per image under each protocol, against a random
sample's and the best pick possible. Run from a checkout whose models are trained
(`dvc repro train@primitives`):

    python benchmarks/bench_success_data.py [--yaws 2] [--seeds 3]
"""

from __future__ import annotations

import dataclasses
import statistics
from pathlib import Path

import numpy as np
import typer

from graspwgan.baselines.ranker import train_ranker
from graspwgan.core.params import Params
from graspwgan.gan.sampling import load_generator
from graspwgan.gan.success import (
    held_out_objects,
    ranker_metrics,
    simulate_samples,
    success_config,
    success_targets,
)
from graspwgan.objects.datasets import load_split
from graspwgan.sim.engine import trial_engine

PARAMS = Path("params.yaml")


def main(yaws: int = 2, seeds: int = 3) -> None:
    p = Params.load(PARAMS)
    cfg = dataclasses.replace(success_config(p.train_success, p.camera), yaws_per_object=yaws)
    generator, _ = load_generator("models/primitives")
    with trial_engine(p.engine):
        data = simulate_samples(load_split("primitives", "train"), generator, cfg, p.camera,
                                p.simulation, p.hand)
    trials = data.trials
    held = held_out_objects(trials["object_id"].tolist(), cfg.validation_share, cfg.seed)
    first_yaw = trials.groupby("object_id")["yaw"].transform("first") == trials["yaw"]
    test = trials[trials["object_id"].isin(held)]
    print(f"{len(trials)} samples simulated ({trials['success'].mean():.1%} lift); held-out: "
          f"{test['scene'].nunique()} images of {len(held)} objects, a random sample lifts "
          f"{test['success'].mean():.1%} ({test['disturb_success'].mean():.1%} with the pushes), "
          f"the best pick possible {test.groupby('scene')['success'].any().mean():.1%}")
    for name, rows in (("1 yaw", first_yaw), (f"{yaws} yaws", np.ones(len(trials), bool))):
        fit = trials[rows & ~trials["object_id"].isin(held)]
        picks, pushes = [], []
        for seed in range(seeds):
            ranker_cfg = dataclasses.replace(cfg.ranker, seed=seed)
            net, _ = train_ranker(data.images[fit["scene"].to_numpy()], np.stack(fit["grasp"]),
                                  success_targets(fit, cfg.target), ranker_cfg)
            m = ranker_metrics(net, data.images, test, dataclasses.replace(cfg, ranker=ranker_cfg))
            picks.append(m["pick_success"])
            pushes.append(m["pick_success_pushes"])
        print(f"trained on {name} ({len(fit)} samples): its pick holds "
              + " / ".join(f"{v:.1%}" for v in picks) + f" (mean {statistics.mean(picks):.1%}), "
              "survives the pushes " + " / ".join(f"{v:.1%}" for v in pushes)
              + f" (mean {statistics.mean(pushes):.1%}) over ranker seeds 0-{seeds - 1}")


if __name__ == "__main__":
    typer.run(main)
