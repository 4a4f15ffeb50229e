"""Is the GAN's gap to the Baseline its choice of grasp type or its placing of the grasp?

With the type head (`model.type_from: head`) the generator places a grasp of any type it is
given, so the two can be told apart. For each Table 1 test object (the stage's objects, yaws
and images) this draws one latent per `--seeds` value and simulates, under both protocols, the
grasp the generator places with:

- `head`: the type z_1's quantile picks under p(type | depth): the random sample as Table 1
  draws it (from another seed);
- `head's argmax`: the most probable type under p(type | depth);
- `planner's type`: the type of the planner's top grasp on the true shape (the Baseline's;
  the head's own where the planner declines the object). It uses what the GAN cannot see,
  so it is a diagnostic, not a method;

each with the same pose latent (z_1 stretched within its type's band, z_2 as drawn), and the
Baseline itself, paired per object (an object's latent draws one cluster). Over several draws
the `head` line is the random sample's expected success, which one draw per object (Table 1's)
only estimates. `--temperatures T ...` adds the head's draw from p(type | depth) ** (1 / T)
(`sampling.type_temperature`) and prints, for each T, the distinct types among 32 draws per
object and the type entropy. Needs the trained generator (`dvc repro train@primitives`):

    python benchmarks/bench_type_choice.py [--seeds 0 1 2 3] [--temperatures 0.5 0.3]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from graspwgan.core.grasp import GRASP_TYPES, QUAT, grasp_type_index, rotate_grasps_about_z
from graspwgan.core.params import Params
from graspwgan.core.rotations import quat_canonical
from graspwgan.gan.networks import Generator, from_network_space, quantile_types, tempered
from graspwgan.gan.sampling import load_generator
from graspwgan.objects.datasets import load_split
from graspwgan.reports.baselines import planner_top_grasp
from graspwgan.reports.tables import paired_difference
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import evaluate_trials


def typed_grasps(generator: Generator, images: np.ndarray, z: np.ndarray,
                 types: np.ndarray | None, temperature: float = 1.0) -> np.ndarray:
    """(N, 11) world-frame grasps placed for `types` (N,) (None: the head's quantile types,
    its distribution at `temperature`) from one latent per image, its pose latent the
    quantile's (as sampling does)."""
    depth = torch.from_numpy(images.reshape(len(images), -1).astype(np.float32))
    with torch.inference_mode():
        features = generator.encode(depth)
        probs = tempered(generator.type_probs(features), temperature)
        drawn, pose_z = quantile_types(probs, torch.from_numpy(z))
    chosen = drawn if types is None else torch.eye(len(GRASP_TYPES))[types]
    return placed_grasps(generator, features, image_headings(generator, depth), chosen, pose_z)


def image_headings(generator: Generator, depth: torch.Tensor) -> torch.Tensor | None:
    """(N,) each flattened image's heading in the generator's frame; None in the world frame."""
    if generator.frame.kind == "world":
        return None
    return torch.from_numpy(generator.frame.headings(depth.numpy()))


def placed_grasps(generator: Generator, features: torch.Tensor, heading: torch.Tensor | None,
                  types: torch.Tensor, pose_z: torch.Tensor) -> np.ndarray:
    """(N, 11) world-frame grasps the generator places for one-hot `types` (N, 4) at pose
    latents `pose_z` on encoded images `features`."""
    with torch.inference_mode():
        net = generator.decode_typed(pose_z, features, types)
        grasps = from_network_space(net, generator.cfg, heading).numpy().astype(np.float64)
    grasps[:, QUAT] = quat_canonical(grasps[:, QUAT])
    return grasps


def types_among(generator: Generator, images: np.ndarray, n: int, temperature: float
                ) -> tuple[float, float]:
    """Distinct grasp types per image among `n` quantile draws at `temperature`, and the mean
    entropy (bits) of the tempered type distribution: the diversity a temperature keeps."""
    depth = torch.from_numpy(images.reshape(len(images), -1).astype(np.float32))
    with torch.inference_mode():
        probs = tempered(generator.type_probs(generator.encode(depth)), temperature)
    return type_diversity(probs, n)


def type_diversity(probs: torch.Tensor, n: int) -> tuple[float, float]:
    """Distinct grasp types per image among `n` quantile draws from `probs` (N, 4), seeded,
    and the mean entropy (bits) of `probs`."""
    z = torch.from_numpy(np.random.default_rng(0).uniform(-1, 1, (len(probs) * n, 1))
                         .astype(np.float32))
    types, _ = quantile_types(probs.repeat_interleave(n, dim=0), z)
    distinct = (types.view(len(probs), n, -1).sum(dim=1) > 0).sum(dim=1).float().mean()
    entropy = -(probs * torch.log2(probs.clamp_min(1e-12))).sum(dim=1).mean()
    return float(distinct), float(entropy)


def head_argmax(generator: Generator, images: np.ndarray) -> np.ndarray:
    """(N,) the most probable type of each image under the type head."""
    depth = torch.from_numpy(images.reshape(len(images), -1).astype(np.float32))
    with torch.inference_mode():
        return generator.type_probs(generator.encode(depth)).argmax(dim=1).numpy()


def planner_grasps(objects: list, yaws: np.ndarray, planner_cfg) -> np.ndarray:
    """(N, 11) the Baseline's grasps: the planner's top grasp turned by each object's yaw
    (NaN where it declines), as Table 1's."""
    return np.stack([rotate_grasps_about_z(planner_top_grasp(o, planner_cfg), float(y))[0]
                     for o, y in zip(objects, yaws, strict=True)])


def summary(records: pd.DataFrame, name: str, counts: np.ndarray) -> str:
    """One line: the way's type counts and its success under both protocols, paired."""
    mine = records[records["method"] == name]
    cells = [f"{name}: types " + ", ".join(
        f"{t} {n}" for t, n in zip(GRASP_TYPES, counts, strict=True))]
    for column in ("success", "disturb_success"):
        d = paired_difference(records, name, "baseline", success=column,
                              pair=["object_id", "seed"], cluster="object_id")
        cells.append(f"{column} {100 * mine[column].mean():.1f} % (minus the Baseline "
                     f"{100 * d['diff']:+.1f}, {100 * d['low']:+.1f} to {100 * d['high']:+.1f})")
    return "; ".join(cells)


def run(params: Path, model: Path, seeds: list[int], temperatures: list[float]) -> None:
    """Print each way of choosing the type: its type counts and its success under both
    protocols, paired against the Baseline."""
    p = Params.load(params)
    generator, _ = load_generator(model)
    if generator.type_head is None:
        raise SystemExit(f"{model}: no type head (model.type_from: latent); nothing to compare")
    objects = load_split("primitives", "test")
    yaws = object_yaws(len(objects), p.evaluate_primitives.seed)
    images = render_at_yaws(objects, yaws, p.camera)
    ids = [o.object_id for o in objects]
    baseline = planner_grasps(objects, yaws, p.planner)
    declined = ~np.isfinite(baseline).all(axis=1)
    base = evaluate_trials(objects, baseline, yaws, p.simulation, p.hand).assign(
        method="baseline", object_id=ids)
    argmax = head_argmax(generator, images)
    planner_types = grasp_type_index(np.nan_to_num(baseline))
    records, counts = [], {}
    for seed in seeds:
        z = np.random.default_rng(seed).uniform(-1, 1, (len(objects), generator.cfg.latent_dim))
        z = z.astype(np.float32)
        drawn = typed_grasps(generator, images, z, None)
        ways = {"head": None, "head's argmax": argmax,
                "planner's type": np.where(declined, grasp_type_index(drawn), planner_types)}
        ways.update({f"head at T = {t:g}": t for t in temperatures})
        records.append(base.assign(seed=seed))
        for name, types in ways.items():
            if types is None:
                grasps = drawn
            elif name.startswith("head at T"):
                grasps = typed_grasps(generator, images, z, None, float(types))
            else:
                grasps = typed_grasps(generator, images, z, types)
            t = evaluate_trials(objects, grasps, yaws, p.simulation, p.hand)
            records.append(t.assign(method=name, object_id=ids, seed=seed))
            counts[name] = counts.get(name, 0) + np.bincount(grasp_type_index(grasps),
                                                             minlength=len(GRASP_TYPES))
    table = pd.concat(records, ignore_index=True)
    print(f"{len(objects)} test objects x {len(seeds)} latent draws")
    for name in counts:
        print(summary(table, name, counts[name]))
    for t in [1.0, *temperatures]:
        distinct, entropy = types_among(generator, images, 32, t)
        print(f"head at T = {t:g}: {distinct:.2f} distinct types among 32 draws per object, "
              f"type entropy {entropy:.2f} bits")
    print(f"Baseline: success {100 * base['success'].mean():.1f} %, disturb_success "
          f"{100 * base['disturb_success'].mean():.1f} % of {len(objects)} "
          f"({int(declined.sum())} declined)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--model", type=Path, default=Path("models/primitives"))
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3],
                        help="one latent draw per object for each")
    parser.add_argument("--temperatures", type=float, nargs="*", default=[],
                        help="also the head's draw from p(type | depth) ** (1 / T)")
    args = parser.parse_args()
    run(args.params, args.model, args.seeds, args.temperatures)


if __name__ == "__main__":
    main()
