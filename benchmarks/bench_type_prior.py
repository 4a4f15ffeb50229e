"""Which type prior at sampling? Screened without retraining, on validation primitives.

`sampling.type_weights` lays a prior over the four grasp types on the type head's tempered
p(type | depth) (docs/gan.md, "A type prior at sampling"), and `sampling.survival_weight`
each type's survival head estimate P(survives the pushes | depth) ("A survival head"). This
draws, for each way given, one grasp per object and latent seed from the committed generator:
the type by z_1's quantile under p(type | depth) ** (1 / T) * w * survival ** s, renormalised,
the pose from the same latent (as sampling does), and simulates it under both protocols,
paired per object with the Baseline (the planner's top grasp on the true shape; an object's
draws one cluster). Each way is `T:w0,w1,w2,w3` or `T:w0,w1,w2,w3:s` (s > 0 needs a generator
with a survival head). It also prints the distinct types among 32 draws per object and the
type entropy, the diversity a way keeps.

The objects are `--objects validation` (the default: 600 primitives drawn like the test split
from another seed, at their own seeded yaws, so that choosing a prior does not choose it on the
objects that measure it) or `test` (the stage's 600 test objects, yaws and images).

    python benchmarks/bench_type_prior.py [--objects validation|test] [--seeds 0 1] \\
        [--ways 0.5:1,1,1,1 0.5:0.1,0.3,0.2,0.5 0.5:0.1,0.3,0.2,0.5:1 ...]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from bench_type_choice import (
    image_headings,
    placed_grasps,
    planner_grasps,
    summary,
    type_diversity,
)

from graspwgan.core.grasp import GRASP_TYPES
from graspwgan.core.params import Params
from graspwgan.gan.networks import Generator, quantile_types
from graspwgan.gan.sampling import load_generator
from graspwgan.objects.datasets import load_split
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import evaluate_trials

VALIDATION_SEED_OFFSET = 7919  # prep_primitives.seed + this draws the validation objects
VALIDATION_YAW_SEED = 4242
DEFAULT_WAYS = ["0.5:0.1,0.3,0.2,0.5:1", "0.5:1,1,1,1:1", "0.5:0.1,0.3,0.2,0.5:0.5",
                "0.5:1,1,1,1:0.5", "0.5:1,1,1,1:2"]  # the survival head's screen (docs/gan.md)
Way = tuple[float, np.ndarray, float]  # temperature, type weights, survival weight


def parse_way(text: str) -> Way:
    """`T:w0,w1,w2,w3[:s]` as the temperature, the four weights and the survival weight."""
    bad = SystemExit(f"{text!r}: want T:w0,w1,w2,w3[:s] with T > 0, every weight > 0 and "
                     "s >= 0")
    parts = text.split(":")
    if len(parts) == 2:
        parts.append("0")
    if len(parts) != 3:
        raise bad
    t, w, s = parts
    weights = np.array([float(v) for v in w.split(",")])
    if len(weights) != len(GRASP_TYPES) or (weights <= 0).any() or float(t) <= 0 or float(s) < 0:
        raise bad
    return float(t), weights, float(s)


def objects_and_yaws(p: Params, which: str) -> tuple[list, np.ndarray]:
    """The test split at the stage's yaws, or 600 validation primitives at their own."""
    if which == "test":
        objects = load_split("primitives", "test")
        return objects, object_yaws(len(objects), p.evaluate_primitives.seed)
    prim = dataclasses.replace(p.prep_primitives, n_train=1, n_test_per_shape=200,
                               seed=p.prep_primitives.seed + VALIDATION_SEED_OFFSET)
    table = sample_primitives(prim)
    objects = objects_from_table(table[table.split == "test"])
    return objects, object_yaws(len(objects), VALIDATION_YAW_SEED)


def type_outputs(generator: Generator, features: torch.Tensor
                 ) -> tuple[np.ndarray, np.ndarray | None]:
    """(N, 4) p(type | depth) of encoded images, and (N, 4) the survival head (None without
    one), as float64 for the ways' arithmetic."""
    with torch.inference_mode():
        head = generator.type_probs(features).numpy().astype(np.float64)
        survival = (None if generator.survival_head is None
                    else generator.survival(features).numpy().astype(np.float64))
    return head, survival


def way_probs(head: np.ndarray, survival: np.ndarray | None, way: Way) -> np.ndarray:
    """(N, 4) the tempered and weighted type distribution of each image."""
    temperature, weights, power = way
    scaled = head ** (1.0 / temperature) * weights
    if power:
        if survival is None:
            raise SystemExit("a way with a survival weight needs a generator with a survival "
                             "head (train.<dataset>.survival_head)")
        scaled = scaled * survival ** power
    return scaled / scaled.sum(axis=1, keepdims=True)


def drawn_grasps(generator: Generator, features: torch.Tensor, heading, probs: np.ndarray,
                 z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 11) world-frame grasps and (N,) types drawn from `probs` with latents `z`."""
    types, pose = quantile_types(torch.from_numpy(probs.astype(np.float32)), torch.from_numpy(z))
    return (placed_grasps(generator, features, heading, types, pose),
            types.argmax(dim=1).numpy())


def diversity(probs: np.ndarray) -> tuple[float, float]:
    """Distinct types among 32 quantile draws per image, and the mean entropy (bits)."""
    return type_diversity(torch.from_numpy(probs.astype(np.float32)), 32)


def typed_scenes(params: Path, model: Path, which: str
                 ) -> tuple[Params, Generator, list, np.ndarray, np.ndarray]:
    """The params, a generator with a type head (refused without one: no type to draw), and
    the objects, yaws and depth images of `which` (`objects_and_yaws`): what every type-draw
    screen starts from."""
    p = Params.load(params)
    generator, _ = load_generator(model)
    if generator.type_head is None:
        raise SystemExit(f"{model}: no type head (model.type_from: latent); no type to draw")
    objects, yaws = objects_and_yaws(p, which)
    return p, generator, objects, yaws, render_at_yaws(objects, yaws, p.camera)


def run(params: Path, model: Path, which: str, seeds: list[int], ways: list[str]) -> None:
    """Print each way's type counts, success under both protocols paired against the
    Baseline, and the diversity it keeps."""
    start = time.perf_counter()
    p, generator, objects, yaws, images = typed_scenes(params, model, which)
    ids = [o.object_id for o in objects]
    depth = torch.from_numpy(images.reshape(len(images), -1).astype(np.float32))
    with torch.inference_mode():
        features = generator.encode(depth)
    head, survival = type_outputs(generator, features)
    heading = image_headings(generator, depth)
    base = evaluate_trials(objects, planner_grasps(objects, yaws, p.planner), yaws,
                           p.simulation, p.hand).assign(method="baseline", object_id=ids)
    parsed = {w: parse_way(w) for w in ways}
    records, counts = [], {w: np.zeros(len(GRASP_TYPES), int) for w in ways}
    for seed in seeds:
        z = np.random.default_rng(seed).uniform(-1, 1, (len(objects), generator.cfg.latent_dim))
        records.append(base.assign(seed=seed))
        for way, parts in parsed.items():
            grasps, types = drawn_grasps(generator, features, heading,
                                         way_probs(head, survival, parts), z.astype(np.float32))
            trials = evaluate_trials(objects, grasps, yaws, p.simulation, p.hand, progress=False)
            records.append(trials.assign(method=way, object_id=ids, seed=seed))
            counts[way] += np.bincount(types, minlength=len(GRASP_TYPES))
    table = pd.concat(records, ignore_index=True)
    print(f"{which}: {len(objects)} objects x {len(seeds)} latent draws; Baseline success "
          f"{100 * base['success'].mean():.1f} %, with the pushes "
          f"{100 * base['disturb_success'].mean():.1f} %")
    for way, parts in parsed.items():
        distinct, entropy = diversity(way_probs(head, survival, parts))
        print(f"{summary(table, way, counts[way])}; {distinct:.2f} distinct types among 32 "
              f"draws, entropy {entropy:.2f} bits")
    print(f"{len(table)} trials in {time.perf_counter() - start:.0f} s")


def common_arguments(parser: argparse.ArgumentParser) -> None:
    """The params, the generator and the objects, as every type-draw screen takes them."""
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--model", type=Path, default=Path("models/primitives"))
    parser.add_argument("--objects", choices=["validation", "test"], default="validation")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    common_arguments(parser)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1],
                        help="one latent draw per object for each")
    parser.add_argument("--ways", nargs="+", default=DEFAULT_WAYS,
                        help="T:w0,w1,w2,w3[:s] each")
    args = parser.parse_args()
    run(args.params, args.model, args.objects, args.seeds, args.ways)


if __name__ == "__main__":
    main()
