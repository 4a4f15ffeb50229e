"""Does refining the GAN's random sample by a learned score's gradient make it hold more often?

6-DOF GraspNet refines its sampled grasps by the gradient of its evaluator; discriminator-
driven latent sampling (Che et al. 2020) moves a GAN's latents up its critic. Both are tried
here on the stage's random sample of the 600 Table 1 test objects (the same objects, yaws and
latents as evaluate_primitives), each refined grasp simulated under both protocols and paired
with the committed Baseline records of the same objects:

- `--ranker STEPS,MM,DEG`: gradient ascent of the success ranker's logit (models/success) in
  the grasp's pose, STEPS steps of MM/STEPS millimetres and DEG/STEPS degrees (a body-frame
  rotation), the total held within MM and DEG; the type stays; a grasp whose score would not
  rise stays as it was.
- `--critic STEPS,ETA`: gradient ascent of the critic's score in the latent, STEPS steps of
  length ETA, z kept in [-1, 1]; the grasp (its type too) is the generator's at the new z.

Needs a `dvc repro` (the networks and data/evaluation/primitives_trials.parquet):

    python benchmarks/bench_refine.py [--ranker 10,10,15 ...] [--critic 10,0.05 ...]
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import torch
import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.grasp import POS, QUAT, TYPE
from graspwgan.core.params import Params
from graspwgan.core.rotations import mat_to_quat, quat_to_mat
from graspwgan.gan.latents import pool_size, steady_latents
from graspwgan.gan.sampling import (
    load_critic,
    load_generator,
    sample_grasps,
    types_to_one_hot,
)
from graspwgan.objects.datasets import load_split
from graspwgan.reports.table1 import PROTOCOLS, gan_grasps
from graspwgan.reports.tables import paired_difference
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import evaluate_trials, trial_engine

TABLE1 = Path("data/evaluation/primitives_trials.parquet")
RANKER = typer.Option([], help="STEPS,MM,DEG of ranker ascent (repeatable)")
CRITIC = typer.Option([], help="STEPS,ETA of critic latent ascent (repeatable)")


def _rotation(w: torch.Tensor) -> torch.Tensor:
    """(N, 3, 3) rotations exp([w]x) of rotation vectors w (N, 3)."""
    z = torch.zeros_like(w[:, 0])
    skew = torch.stack([torch.stack([z, -w[:, 2], w[:, 1]], 1),
                        torch.stack([w[:, 2], z, -w[:, 0]], 1),
                        torch.stack([-w[:, 1], w[:, 0], z], 1)], 1)
    return torch.linalg.matrix_exp(skew)


def _capped(v: torch.Tensor, cap: float) -> torch.Tensor:
    return v * torch.clamp(cap / (v.norm(dim=1, keepdim=True) + 1e-12), max=1.0)


def ranker_ascent(net, images: np.ndarray, grasps: np.ndarray, steps: int, mm: float,
                  deg: float) -> np.ndarray:
    """Each image's grasp moved up the ranker's logit (module docstring)."""
    cfg, n, net = net.cfg, len(grasps), net.eval()
    depth = torch.from_numpy(np.asarray(images, np.float32).reshape(n, -1))
    p0, r0 = torch.tensor(grasps[:, POS]), torch.tensor(quat_to_mat(grasps[:, QUAT]))
    kind, center = torch.tensor(grasps[:, TYPE]), torch.tensor(cfg.position_center)

    def logit(dp: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
        rot = (r0 @ _rotation(w)).reshape(n, 9)
        features = torch.cat([(p0 + dp - center) / cfg.position_scale, rot, kind], 1)
        return net(depth, features.float())

    dp, w = torch.zeros(n, 3, dtype=torch.float64), torch.zeros(n, 3, dtype=torch.float64)
    for _ in range(steps):
        dp, w = dp.requires_grad_(True), w.requires_grad_(True)
        gp, gw = torch.autograd.grad(logit(dp, w).sum(), [dp, w])
        with torch.no_grad():
            dp = _capped(dp + mm / 1000 / steps * gp / (gp.norm(dim=1, keepdim=True) + 1e-12),
                         mm / 1000)
            w = _capped(w + math.radians(deg) / steps * gw / (gw.norm(dim=1, keepdim=True)
                                                              + 1e-12), math.radians(deg))
    with torch.no_grad():
        rose = (logit(dp, w) > logit(dp * 0, w * 0)).numpy()
        rot = (r0 @ _rotation(w)).numpy()
    out = grasps.copy()
    out[:, POS] = (p0 + dp).numpy()
    out[:, QUAT] = np.stack([mat_to_quat(r) for r in rot])
    out[~rose] = grasps[~rose]
    return out


def critic_ascent(generator, critic, images: np.ndarray, seed: int, keep: float, steps: int,
                  eta: float) -> np.ndarray:
    """The generator's grasp at each image's latent moved up the critic (module docstring);
    0 steps gives the stage's random sample. The latents are drawn as `sample_grasps` draws
    them; the grasps at the moved latents are `sample_grasps`' own."""
    depth = torch.from_numpy(np.asarray(images, np.float32).reshape(len(images), -1))
    with torch.no_grad():
        features, judged = generator.encode(depth), critic.encode(depth)
    dim = generator.cfg.latent_dim
    drawn = torch.rand(len(depth), pool_size(1, keep), dim,
                       generator=torch.Generator().manual_seed(seed)) * 2.0 - 1.0
    z = steady_latents(generator, features, drawn, 1).reshape(-1, dim)
    for _ in range(steps):
        z = z.detach().requires_grad_(True)
        (g,) = torch.autograd.grad(critic.head(generator.decode(z, features), judged).sum(), [z])
        z = (z + eta * g / (g.norm(dim=1, keepdim=True) + 1e-12)).clamp(-1.0, 1.0)
    moved = z.detach().numpy()[:, None]
    return types_to_one_hot(sample_grasps(generator, images, z=moved))[:, 0]


def _settings(values: list[str], width: int) -> list[tuple[float, ...]]:
    out = [tuple(float(x) for x in v.split(",")) for v in values]
    if any(len(s) != width for s in out):
        raise typer.BadParameter(f"each setting needs {width} comma-separated numbers")
    return out


def main(ranker: list[str] = RANKER, critic: list[str] = CRITIC) -> None:
    p = Params.load(Path("params.yaml"))
    cfg = p.evaluate_primitives
    objects = load_split("primitives", "test")
    yaws = object_yaws(len(objects), cfg.seed)
    images = render_at_yaws(objects, yaws, p.camera)
    generator, _ = load_generator("models/primitives")
    random = gan_grasps(generator, images, 1, cfg.seed, cfg.latent_keep)[:, 0]
    refined: dict[str, np.ndarray] = {}
    net_ranker = load_ranker("models/success/primitives.pt") if ranker else None
    for steps, mm, deg in _settings(ranker, 3):
        refined[f"ranker ascent, {int(steps)} steps within {mm:g} mm / {deg:g} deg"] = \
            ranker_ascent(net_ranker, images, random, int(steps), mm, deg)
    net_critic = load_critic("models/primitives") if critic else None
    if critic and not np.array_equal(critic_ascent(generator, net_critic, images, cfg.seed,
                                                   cfg.latent_keep, 0, 0.0), random):
        raise SystemExit("the latents drawn here are not evaluate_primitives' (its sampling "
                         "changed?): fix critic_ascent's draw first")
    for steps, eta in _settings(critic, 2):
        if steps == 0:
            raise typer.BadParameter("--critic needs at least one step")
        refined[f"critic latent ascent, {int(steps)} steps of {eta:g}"] = critic_ascent(
            generator, net_critic, images, cfg.seed, cfg.latent_keep, int(steps), eta)
    report(p, objects, yaws, random, refined)


def report(p: Params, objects: list, yaws: np.ndarray, random: np.ndarray,
           refined: dict[str, np.ndarray]) -> None:
    """Simulate each refinement and print it beside the committed random sample."""
    committed = pd.read_parquet(TABLE1)
    records = [committed[committed["method"].isin(["baseline", "gan"])]]
    for name, grasps in refined.items():
        with trial_engine(p.engine):
            sim = evaluate_trials(list(objects), grasps, yaws, p.simulation, p.hand)
        records.append(sim.assign(method=name))
    table = pd.concat(records, ignore_index=True)
    print(f"{len(objects)} Table 1 objects; success and minus the Baseline (paired, 95% "
          "interval):")
    for name in ["gan", *refined]:
        part = table[table["method"] == name]
        cells = [f"{col} {100 * part[col].mean():.1f} %, {100 * d['diff']:+.1f} "
                 f"({100 * d['low']:+.1f} to {100 * d['high']:+.1f})" for col in PROTOCOLS
                 for d in [paired_difference(table, name, "baseline", col)]]
        moved = ""
        if name in refined:
            shift = np.linalg.norm(refined[name][:, POS] - random[:, POS], axis=1)
            turned = (refined[name][:, TYPE].argmax(1) != random[:, TYPE].argmax(1)).mean()
            moved = (f" [moved median {1000 * np.median(shift):.1f} mm, type changed on "
                     f"{100 * turned:.0f} %]")
        label = "random sample (committed)" if name == "gan" else name
        print(f"  {label}: " + "; ".join(cells) + moved)


if __name__ == "__main__":
    typer.run(main)
