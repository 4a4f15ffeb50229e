"""How much can the type draw buy? Every grasp type simulated at every latent, then any draw.

The type draw (`sampling.type_temperature`, `type_weights`, `survival_weight`) only moves
probability between the four grasp types; given the type, the pose latent is U[-1,1]^dim
whatever the draw (graspwgan.gan.networks.quantile_types). So one table answers every draw at
once: for each object and latent seed this places the grasp of each type with the same pose
latent, simulates all four under both protocols, and averages each type's outcomes over the
seeds, s(type, object). A draw's expected success on an object is then sum_t p(t) s(t, object),
paired per object against the Baseline (the planner's top grasp on the true shape) with the
per-object differences' 95% interval, no further trials needed. The rules:

- `params`: the params' own draw (`sampling`: temperature, type weights, survival weight);
- `T:w0,w1,w2,w3[:s]`: p(type | depth) ** (1 / T) * w * survival ** s, renormalised, as in
  bench_type_prior (s > 0 needs a generator with a survival head);
- `gate:tau[/WAY]`: the draw WAY (default: the params') with every type whose survival head
  is below tau dropped, on the images where at least one type reaches tau (elsewhere the draw
  itself);
- `hold:h[/WAY]`: the draw WAY (default: the params' without its hold head) times the hold
  head's P(holds | depth) ** h, renormalised (`sampling.hold_weight`; the head of `--hold`,
  train_success's); `params` includes the params' own hold weight;
- `minp:f`: the params' draw with every type whose type-head probability is below f times
  the image's largest dropped (min-p sampling), renormalised;
- `best`: the type of the highest s(type, object) under the pushes, ties to protocol 1: what
  no draw could beat, and optimistic, being chosen on the trials it is scored on;
- `best-held-out`: the same type chosen on half the latent draws and scored on the other half
  (both ways round, averaged): a fairer ceiling of what a draw could reach.

Each line also gives the distinct types among 32 draws per object and the type entropy (the
diversity the rule keeps). The objects are the validation primitives (default) or the test
split, as in bench_type_prior. Needs a generator with a type head, and one with a survival head
for the ways with s > 0 and `gate`; `--survival HEAD` puts another head's P(· | depth) in the
survival head's place (one saved by fit_hold_head.py, e.g. its `--target survival`: fitted on
the generator's own held samples instead of the labels). `--save` keeps the table, and
`--load` scores more rules on a kept one without simulating again (the same params, model and
objects):

    python benchmarks/bench_type_table.py [--objects validation|test] [--seeds 0 1 2 3] \\
        [--rules params 0.5:0.1,0.3,0.2,0.5:1 gate:0.5 best] [--model models/primitives] \\
        [--save table.npz | --load table.npz] [--by-shape] [--hold models/success/hold.pt]

`--by-shape` adds, for the params' draw, each type's share, how often it holds and how often a
held one survives the pushes, per shape, and the points of Table 1 it adds against drawing the
other types instead.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from bench_type_choice import image_headings, placed_grasps, planner_grasps, type_diversity
from bench_type_prior import (
    Way,
    common_arguments,
    parse_way,
    type_outputs,
    typed_scenes,
    way_probs,
)

from graspwgan.core.grasp import GRASP_TYPES
from graspwgan.core.params import Params
from graspwgan.gan.holding import attach_hold_head
from graspwgan.gan.networks import Generator
from graspwgan.reports.tables import paired_difference
from graspwgan.sim.engine import evaluate_trials

PROTOCOLS = ("success", "disturb_success")
DEFAULT_RULES = ["params", "0.5:0.1,0.3,0.2,0.5", "0.5:0.1,0.3,0.2,0.5:1", "0.7:0.1,0.3,0.2,0.5:1",
                 "1:0.1,0.3,0.2,0.5:1", "gate:0.3/0.5:0.1,0.3,0.2,0.5", "best", "best-held-out"]


def type_table(generator: Generator, objects: list, yaws: np.ndarray, images: np.ndarray,
               seeds: list[int], p: Params) -> np.ndarray:
    """(seeds, objects, 4 types, 2 protocols) each type's outcome at each latent seed."""
    depth = torch.from_numpy(images.reshape(len(images), -1).astype(np.float32))
    with torch.inference_mode():
        features = generator.encode(depth)
    heading = image_headings(generator, depth)
    n, k = len(objects), len(GRASP_TYPES)
    total = np.zeros((len(seeds), n, k, len(PROTOCOLS)))
    for i, seed in enumerate(seeds):
        z = np.random.default_rng(seed).uniform(-1, 1, (n, generator.cfg.latent_dim))
        pose_z = torch.from_numpy(z.astype(np.float32))
        for t in range(k):
            types = torch.eye(k)[np.full(n, t)]
            grasps = placed_grasps(generator, features, heading, types, pose_z)
            trials = evaluate_trials(objects, grasps, yaws, p.simulation, p.hand,
                                     progress=False)
            total[i, :, t] = trials[list(PROTOCOLS)].to_numpy(dtype=float)
    return total


def head_outputs(generator: Generator, images: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """(N, 4) p(type | depth), and (N, 4) the survival head (None without one)."""
    depth = torch.from_numpy(images.reshape(len(images), -1).astype(np.float32))
    with torch.inference_mode():
        features = generator.encode(depth)
    return type_outputs(generator, features)


def params_way(p: Params) -> Way:
    """The params' own draw (`sampling`) as a way."""
    s = p.sampling
    return s.type_temperature, np.array(s.type_weights, dtype=np.float64), s.survival_weight


def best_types(table: np.ndarray, head: np.ndarray) -> np.ndarray:
    """(N, 4) one-hot: each object's type of the highest mean success over `table`'s draws
    (seeds, N, 4, 2) with the pushes, then protocol 1, then the head's probability."""
    mean = table.mean(axis=0)
    score = mean[:, :, 1] + 1e-3 * mean[:, :, 0] + 1e-6 * head
    return np.eye(head.shape[1])[score.argmax(axis=1)]


def held_out_best(table: np.ndarray, head: np.ndarray) -> np.ndarray:
    """(N, 2) the expected success of the best type chosen on the even draws and scored on the
    odd ones, and the other way round, averaged."""
    halves = table[0::2], table[1::2]
    scores = [(best_types(a, head)[:, :, None] * b.mean(axis=0)).sum(axis=1)
              for a, b in (halves, halves[::-1])]
    return (scores[0] + scores[1]) / 2


def hold_outputs(generator: Generator, images: np.ndarray, path: Path) -> np.ndarray | None:
    """(N, 4) the hold head's P(holds | depth) of each image, or None without the file."""
    if not path.is_file():
        return None
    held = attach_hold_head(generator, path, 1.0)
    depth = torch.from_numpy(images.reshape(len(images), -1).astype(np.float32))
    with torch.inference_mode():
        return held.hold(held.encode(depth)).numpy().astype(np.float64)


def held_weighted(probs: np.ndarray, hold: np.ndarray | None, power: float) -> np.ndarray:
    """probs times the hold head ** power, renormalised (power 0: probs itself)."""
    if power == 0:
        return probs
    if hold is None:
        raise SystemExit("a hold weight needs the hold head (--hold; stage train_success)")
    scaled = probs * hold ** power
    return scaled / scaled.sum(axis=1, keepdims=True)


def rule_probs(rule: str, p: Params, head: np.ndarray, survival: np.ndarray | None,
               table: np.ndarray, hold: np.ndarray | None = None) -> np.ndarray:
    """(N, 4) the type distribution `rule` draws from (module docstring)."""
    if rule == "best":
        return best_types(table, head)
    if rule == "params":
        return held_weighted(way_probs(head, survival, params_way(p)), hold,
                             p.sampling.hold_weight)
    if rule.startswith("hold:"):
        power, _, way = rule.removeprefix("hold:").partition("/")
        probs = way_probs(head, survival, parse_way(way) if way else params_way(p))
        return held_weighted(probs, hold, float(power))
    if rule.startswith("minp:"):
        probs = rule_probs("params", p, head, survival, table, hold)
        keep = head >= float(rule.removeprefix("minp:")) * head.max(axis=1, keepdims=True)
        return probs * keep / (probs * keep).sum(axis=1, keepdims=True)
    if rule.startswith("gate:"):
        if survival is None:
            raise SystemExit(f"{rule}: needs a generator with a survival head")
        tau, _, way = rule.removeprefix("gate:").partition("/")
        probs = way_probs(head, survival, parse_way(way) if way else params_way(p))
        keep = survival >= float(tau)
        scaled = np.where(keep.any(axis=1, keepdims=True), probs * keep, probs)
        return scaled / scaled.sum(axis=1, keepdims=True)
    return way_probs(head, survival, parse_way(rule))


def paired(expected: np.ndarray, base: np.ndarray) -> tuple[float, float, float]:
    """Mean per-object difference and its 95% interval, in points (Table 1's pairing)."""
    n = len(expected)
    records = pd.DataFrame({"method": ["rule"] * n + ["baseline"] * n,
                            "object_id": np.tile(np.arange(n), 2),
                            "success": np.concatenate([expected, base])})
    d = paired_difference(records, "rule", "baseline")
    return 100 * d["diff"], 100 * d["low"], 100 * d["high"]


def report(rule: str, q: np.ndarray, table: np.ndarray, base: np.ndarray,
           expected: np.ndarray | None = None) -> str:
    """One line: the rule's type shares, expected success (N, 2) under both protocols (by
    default q's over the draws' mean) against the Baseline, and the diversity it keeps."""
    if expected is None:
        expected = (q[:, :, None] * table.mean(axis=0)).sum(axis=1)
    shares = ", ".join(f"{t} {100 * s:.0f} %" for t, s in zip(GRASP_TYPES, q.mean(axis=0),
                                                                strict=True))
    cells = [f"{rule}: {shares}"]
    for j, column in enumerate(PROTOCOLS):
        diff, low, high = paired(expected[:, j], base[:, j])
        cells.append(f"{column} {100 * expected[:, j].mean():.1f} % ({diff:+.1f}, {low:+.1f} "
                     f"to {high:+.1f})")
    distinct, entropy = type_diversity(torch.from_numpy(q.astype(np.float32)), 32)
    cells.append(f"{distinct:.2f} types among 32, {entropy:.2f} bits")
    return "; ".join(cells)


def by_shape(objects: list, table: np.ndarray, q: np.ndarray) -> list[str]:
    """Per shape: each type's share of the draw `q`, how often it holds and how often a held
    grasp survives the pushes; and the points of Table 1 that drawing each type adds against
    drawing the other types in their own proportions (the draw's mean over all objects)."""
    mean = table.mean(axis=0)  # (N, 4, 2)
    shapes = np.array([o.shape for o in objects])
    lines = []
    for shape in sorted(set(shapes)):
        m = shapes == shape
        for t, name in enumerate(GRASP_TYPES):
            held, survived = mean[m, t, 0], mean[m, t, 1]
            others = np.delete(np.arange(len(GRASP_TYPES)), t)
            share = q[m][:, others]
            rest = ((share[:, :, None] * mean[m][:, others]).sum(axis=1)
                    / np.maximum(share.sum(axis=1, keepdims=True), 1e-12))
            gain = 100 * (q[m, t, None] * (mean[m, t] - rest)).sum(axis=0) / len(objects)
            lines.append(f"{shape} {name}: share {100 * q[m, t].mean():.0f} %, holds "
                         f"{100 * held.mean():.0f} %, survives when held "
                         f"{100 * survived.sum() / max(held.sum(), 1e-12):.0f} %; against the "
                         f"other types {gain[0]:+.2f} / {gain[1]:+.2f} points")
    return lines


def run(params: Path, model: Path, which: str, seeds: list[int], rules: list[str],
        save: Path | None, load: Path | None, shapes: bool = False,
        hold_path: Path = Path("models/success/hold.pt"), survival_path: Path | None = None
        ) -> None:
    """Simulate (or load) the table, then print one line per rule (module docstring)."""
    start = time.perf_counter()
    p, generator, objects, yaws, images = typed_scenes(params, model, which)
    if load is not None:
        kept = np.load(load)
        table, base = kept["table"], kept["base"]
    else:
        base_trials = evaluate_trials(objects, planner_grasps(objects, yaws, p.planner), yaws,
                                      p.simulation, p.hand)
        base = base_trials[list(PROTOCOLS)].to_numpy(dtype=float)
        table = type_table(generator, objects, yaws, images, seeds, p)
    head, survival = head_outputs(generator, images)
    hold = hold_outputs(generator, images, hold_path)
    if survival_path is not None:
        if not survival_path.is_file():
            raise SystemExit(f"--survival {survival_path}: no such file")
        survival = hold_outputs(generator, images, survival_path)
    if save is not None:
        np.savez(save, table=table, base=base, head=head,
                 survival=np.full_like(head, np.nan) if survival is None else survival)
    print(f"{which}: {len(objects)} objects x {len(table)} latent draws x 4 types; Baseline "
          f"{100 * base[:, 0].mean():.1f} %, with the pushes {100 * base[:, 1].mean():.1f} %")
    for rule in rules:
        if rule == "best-held-out":
            print(report(rule, best_types(table, head), table, base, held_out_best(table, head)))
        else:
            print(report(rule, rule_probs(rule, p, head, survival, table, hold), table, base))
    if shapes:
        print("the params' draw by shape and type (points: protocol 1 / with the pushes):")
        print("\n".join(by_shape(objects, table, rule_probs("params", p, head, survival,
                                                           table, hold))))
    trials = 0 if load is not None else len(objects) * (1 + 4 * len(seeds))
    print(f"{trials} trials in {time.perf_counter() - start:.0f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    common_arguments(parser)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3],
                        help="latent draws per object; each type is placed at every one")
    parser.add_argument("--rules", nargs="+", default=DEFAULT_RULES)
    kept = parser.add_mutually_exclusive_group()
    kept.add_argument("--save", type=Path, help="also write the table (.npz) here")
    kept.add_argument("--load", type=Path, help="score the rules on this kept table instead")
    parser.add_argument("--by-shape", action="store_true",
                        help="also each type's share, hold and survival by shape, and the "
                             "points it adds against the other types, for the params' draw")
    parser.add_argument("--hold", type=Path, default=Path("models/success/hold.pt"),
                        help="the hold head (stage train_success) for `hold:` rules and a "
                             "params draw with sampling.hold_weight")
    parser.add_argument("--survival", type=Path,
                        help="a head (fit_hold_head.py) to use in the survival head's place")
    args = parser.parse_args()
    run(args.params, args.model, args.objects, args.seeds, args.rules, args.save, args.load,
        args.by_shape, args.hold, args.survival)


if __name__ == "__main__":
    main()
