"""The generator's inference form (graspwgan.gan.inference: batch norms folded into their
layers, convolutions channels-last) against the trained modules it comes from: what it costs
the results and what it gains in speed (issue 18: >= 100,000 grasps/s in the footprint frame).

In eval mode each batch norm is an affine map, so it can be folded into the convolution or
linear layer before it: the same function, other float rounding. Channels-last (NHWC) memory
lets oneDNN pick other convolution kernels: again the same function, other rounding. On the
trained primitives generator (`dvc repro train@primitives`) and Table 1's 600 test objects at
their seeded yaws this prints how far the inference form's samples move, whether any of
Table 1's GAN trials (the random sample, both protocols) change outcome, and grasps/s of both
forms alternated on 1,024 random images and 1,024 rendered test primitives, x 10 grasps, in
the footprint frame and in the world frame (the generator alone):

    python benchmarks/bench_bn_fold.py [--rounds 5] [--no-trials]
"""

from __future__ import annotations

import copy
import dataclasses
import statistics
from pathlib import Path

import numpy as np
import pandas as pd
import torch
import typer
from bench_wgan import generation_images, grasps_per_s  # benchmarks/ is the script's path

from graspwgan.core.params import Params
from graspwgan.gan.inference import inference_form
from graspwgan.gan.networks import Generator
from graspwgan.gan.sampling import load_generator, sample_grasps
from graspwgan.objects.datasets import load_split
from graspwgan.reports.table1 import gan_grasps
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import evaluate_trials

PARAMS = Path("params.yaml")


def in_world_frame(generator: Generator) -> Generator:
    """A copy that reads no heading: the generator's own time."""
    out = copy.deepcopy(generator)
    out.frame = dataclasses.replace(out.frame, kind="world")
    return out


def rates(generators: dict[str, Generator], batch: np.ndarray, rounds: int
          ) -> dict[str, list[float]]:
    """Grasps/s of each generator for `batch` x 10, alternating, `rounds` times."""
    out: dict[str, list[float]] = {k: [] for k in generators}
    for r in range(rounds):
        for name, gen in generators.items():
            out[name].append(grasps_per_s(gen, batch, r))
    return out


def main(rounds: int = 5, trials: bool = True, threads: int = 2) -> None:
    torch.set_num_threads(threads)
    params = Params.load(PARAMS)
    generator, _ = load_generator("models/primitives", inference=False)
    variants = {"trained modules": generator, "inference form": inference_form(generator)}
    objects = load_split("primitives", "test")
    cfg = params.evaluate_primitives
    yaws = object_yaws(len(objects), cfg.seed)
    images = render_at_yaws(objects, yaws, params.camera)
    reference = sample_grasps(generator, images, cfg.diversity_samples, seed=cfg.seed + 1)
    base_runs = _trials(generator, objects, yaws, images, params) if trials else None
    for name, gen in list(variants.items())[1:]:
        many = sample_grasps(gen, images, cfg.diversity_samples, seed=cfg.seed + 1)
        moved = np.abs(many - reference)
        changed = int((many[..., 7:].argmax(-1) != reference[..., 7:].argmax(-1)).sum())
        print(f"{name}: {many.shape[0] * many.shape[1]:,} samples' positions move <= "
              f"{1e6 * moved[..., :3].max():.0f} um, quaternions <= "
              f"{moved[..., 3:7].max():.1e}, {changed} change type")
        if base_runs is not None:
            runs = _trials(gen, objects, yaws, images, params)
            same = ((runs.success.values == base_runs.success.values)
                    & (runs.disturb_success.values == base_runs.disturb_success.values))
            print(f"  Table 1's GAN random sample: {int(same.sum())} of {len(same)} trials "
                  f"with the same outcome under both protocols; success "
                  f"{base_runs.success.mean():.1%} and {runs.success.mean():.1%}")
    labels = {"random": "1,024 random images", "rendered": "1,024 rendered test primitives"}
    for name, batch in generation_images(PARAMS, params.camera).items():
        label = labels[name]
        for frame, gens in (("footprint", variants),
                            ("world", {k: in_world_frame(g) for k, g in variants.items()})):
            timed = rates(gens, batch, rounds)
            print(f"{label} x 10, {frame} frame: " + "; ".join(
                f"{k} {statistics.median(v):,.0f} grasps/s ({min(v):,.0f}-{max(v):,.0f})"
                for k, v in timed.items()))


def _trials(generator: Generator, objects: list, yaws: np.ndarray, images: np.ndarray,
            params: Params) -> pd.DataFrame:
    """Table 1's GAN random sample of `generator`, simulated."""
    picks = gan_grasps(generator, images, 1, params.evaluate_primitives.seed)[:, 0]
    return evaluate_trials(objects, picks, yaws, params.simulation, params.hand)


if __name__ == "__main__":
    typer.run(main)
