"""A hold head fitted to another target, to screen with bench_type_table's `--hold`.

train_success fits the hold head to whether each of its simulated samples held
(`graspwgan.gan.holding`). This fits the same head, on the same samples
(`data/evaluation/success_trials.parquet`, their depth images re-rendered), to one of the
ranker's targets instead (`graspwgan.gan.success.success_targets`: `firm`, the stage's own,
which reproduces `models/success/hold.pt`; `pushes`; `both`, the mean of the two), or with
`survival` to whether each sample that held also survived the pushes, on the held samples
only (a survival head of the generator's own grasps, for bench_type_table's `--survival`),
and saves it for scoring on a kept type table (the head's form and fit: the params'
`train_success.hold_head`) (docs/gan.md, "Stratified latents"):

    python benchmarks/fit_hold_head.py --target both --out hold_both.pt [--hidden 0]
    python benchmarks/bench_type_table.py --objects validation --seeds 0 1 \\
        --rules hold:1 hold:2 --load table.npz --hold hold_both.pt
"""

from __future__ import annotations

import dataclasses
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from bench_ranker_seeds import training_samples

from graspwgan.core.params import Params
from graspwgan.gan.holding import fit_hold_head, hold_head_from_samples, save_hold_head
from graspwgan.gan.sampling import load_generator
from graspwgan.gan.success import success_targets


class Target(StrEnum):
    firm = "firm"
    pushes = "pushes"
    both = "both"
    survival = "survival"


def main(out: Annotated[Path, typer.Option(help="where to save the head")],
         target: Annotated[Target, typer.Option(help="the ranker's target to fit")] = Target.both,
         hidden: Annotated[int | None, typer.Option(
             help="the head's hidden width (0: linear); default: the params'")] = None,
         params: Path = Path("params.yaml"), model: Path = Path("models/primitives")) -> None:
    p = Params.load(params)
    cfg = p.train_success.hold_head
    cfg = cfg if hidden is None else dataclasses.replace(cfg, hidden=hidden)
    generator, _ = load_generator(model, sampling=p.sampling)
    data = training_samples(p)
    trials = data.trials
    if target is Target.firm:  # the stage's own fit, with its held-out figures
        head, metrics = hold_head_from_samples(generator, data, p.train_success.validation_share,
                                               p.train_success.seed, cfg)
        print(", ".join(f"{k} {v:.4f}" for k, v in metrics.items() if k.startswith("held_out_")
                        and isinstance(v, float)))
        save_hold_head(head, out, metrics)
        print(f"hold head (hidden {cfg.hidden}) fitted to 'firm' on {len(trials)} samples -> {out}")
        return
    if target is Target.survival:
        trials = trials[trials["success"].to_numpy(bool)]
    labels = success_targets(trials, "pushes" if target is Target.survival else target.value)
    head = fit_hold_head(generator, data.images, trials["scene"].to_numpy(),
                         np.stack(trials["grasp"].to_numpy()), labels, cfg)
    save_hold_head(head, out, {"target": target.value, "samples": len(trials)})
    print(f"hold head (hidden {cfg.hidden}) fitted to '{target.value}' on {len(trials)} samples "
          f"-> {out}")


if __name__ == "__main__":
    typer.run(main)
