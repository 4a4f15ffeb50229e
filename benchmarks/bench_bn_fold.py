"""Would folding the generator's batch norms into its layers speed up generation, and at what
cost to the results? (issue 18: >= 100,000 grasps/s in the footprint frame.)

In eval mode each batch norm is an affine map, so it can be folded into the convolution or
linear layer before it: the same function, other float rounding. On the trained primitives
generator (`dvc repro train@primitives`) and Table 1's 600 test objects at their seeded yaws
this prints how far the samples move, whether any of Table 1's GAN trials (the random
sample, both protocols) change outcome, and grasps/s of both generators alternated on 1,024
random images and 1,024 rendered test primitives, x 10 grasps:

    python benchmarks/bench_bn_fold.py [--rounds 5] [--no-trials]
"""

from __future__ import annotations

import copy
import statistics
import time

import numpy as np
import torch
import typer
from torch import nn

from graspwgan.core.params import Params
from graspwgan.gan.networks import Generator
from graspwgan.gan.sampling import load_generator, sample_grasps
from graspwgan.objects.datasets import load_split
from graspwgan.reports.table1 import gan_grasps
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import evaluate_trials


def _folded_layer(layer: nn.Conv2d | nn.Linear, norm: nn.BatchNorm1d | nn.BatchNorm2d
                  ) -> nn.Module:
    """`layer` followed by `norm` (eval mode) as one layer with a bias."""
    scale = norm.weight / torch.sqrt(norm.running_var + norm.eps)
    bias = layer.bias if layer.bias is not None else torch.zeros_like(norm.running_mean)
    if isinstance(layer, nn.Conv2d):
        new: nn.Module = nn.Conv2d(layer.in_channels, layer.out_channels, layer.kernel_size,
                                   stride=layer.stride, padding=layer.padding)
    else:
        new = nn.Linear(layer.in_features, layer.out_features)
    new.weight.data = (layer.weight * scale.view(-1, *(1,) * (layer.weight.dim() - 1))).clone()
    new.bias.data = ((bias - norm.running_mean) * scale + norm.bias).clone()
    return new


def _fold(seq: nn.Sequential) -> None:
    for i in range(len(seq) - 1):
        if isinstance(seq[i + 1], nn.BatchNorm1d | nn.BatchNorm2d):
            seq[i] = _folded_layer(seq[i], seq[i + 1])
            seq[i + 1] = nn.Identity()


def folded_generator(generator: Generator) -> Generator:
    """A copy of `generator` with every batch norm folded into the layer before it."""
    folded = copy.deepcopy(generator)
    with torch.no_grad():
        _fold(folded.encoder.net)
        _fold(folded.body)
    return folded.eval()


def rates(generators: dict[str, Generator], batch: np.ndarray, rounds: int
          ) -> dict[str, list[float]]:
    """Grasps/s of each generator for `batch` x 10, alternating, `rounds` times."""
    out: dict[str, list[float]] = {k: [] for k in generators}
    for r in range(rounds):
        for name, gen in generators.items():
            sample_grasps(gen, batch, 10, seed=r)
            t0 = time.perf_counter()
            sample_grasps(gen, batch, 10, seed=r)
            out[name].append(len(batch) * 10 / (time.perf_counter() - t0))
    return out


def main(rounds: int = 5, trials: bool = True, threads: int = 2) -> None:
    torch.set_num_threads(threads)
    params = Params.load("params.yaml")
    generator, _ = load_generator("models/primitives")
    folded = folded_generator(generator)
    objects = load_split("primitives", "test")
    cfg = params.evaluate_primitives
    yaws = object_yaws(len(objects), cfg.seed)
    images = render_at_yaws(objects, yaws, params.camera)
    many = [sample_grasps(g, images, cfg.diversity_samples, seed=cfg.seed + 1)
            for g in (generator, folded)]
    moved = np.abs(many[0] - many[1])
    changed = int((many[0][..., 7:].argmax(-1) != many[1][..., 7:].argmax(-1)).sum())
    print(f"{many[0].shape[0] * many[0].shape[1]:,} samples: positions move <= "
          f"{1e6 * moved[..., :3].max():.0f} um, quaternions <= {moved[..., 3:7].max():.1e}, "
          f"{changed} change type")
    if trials:
        picks = [gan_grasps(g, images, 1, cfg.seed)[:, 0] for g in (generator, folded)]
        runs = [evaluate_trials(objects, p, yaws, params.simulation, params.hand)
                for p in picks]
        same = ((runs[0].success.values == runs[1].success.values)
                & (runs[0].disturb_success.values == runs[1].disturb_success.values))
        print(f"Table 1's GAN random sample: {int(same.sum())} of {len(same)} trials with the "
              f"same outcome under both protocols; success {runs[0].success.mean():.1%} and "
              f"{runs[1].success.mean():.1%}")
    rng = np.random.default_rng(1)
    batches = {"1,024 random images": rng.uniform(params.camera.near, params.camera.far,
                                                  (1024, 32, 32)),
               "1,024 rendered test primitives": np.concatenate([images, render_at_yaws(
                   objects, object_yaws(len(objects), cfg.seed + 1), params.camera)])[:1024]}
    for label, batch in batches.items():
        timed = rates({"batch norms": generator, "folded": folded}, batch, rounds)
        print(f"{label} x 10, {generator.frame.kind} frame: " + "; ".join(
            f"{k} {statistics.median(v):,.0f} grasps/s ({min(v):,.0f}-{max(v):,.0f})"
            for k, v in timed.items()))


if __name__ == "__main__":
    typer.run(main)
