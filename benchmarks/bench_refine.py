"""Does refining the GAN's samples along the success ranker's gradient make them hold more
often? (6-DOF GraspNet refines its sampled grasps with its evaluator's gradient.)

On the training objects that train_success held out (its ranker never saw them), each of
their simulated samples (`data/evaluation/success_trials.parquet`) is moved in position only:
up to `--steps` steps of `--step-mm` along the gradient of the ranker's logit, each step kept
only while the logit rises. The refined grasps are simulated under the same judge and compared
with the originals, sample by sample and as the ranker's pick of each image. Needs
`dvc repro train_success`:

    python benchmarks/bench_refine.py [--steps 10] [--step-mm 1.0]
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import torch
import typer

from graspwgan.baselines.ranker import RankerNet, grasp_features, load_ranker
from graspwgan.core.grasp import POS
from graspwgan.core.params import Params
from graspwgan.gan.success import held_out_objects
from graspwgan.objects.datasets import load_split
from graspwgan.reports.tables import wilson_interval
from graspwgan.scene.depth import render_at_yaws
from graspwgan.sim.engine import evaluate_trials


def refine(net: RankerNet, image: np.ndarray, grasps: np.ndarray, steps: int, step_m: float
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The grasps moved up the ranker's logit in position, greedily; their logits before and
    after."""
    n = len(grasps)
    depth = torch.from_numpy(np.broadcast_to(image.reshape(1, -1), (n, image.size))
                             .astype(np.float32).copy())
    feats = torch.from_numpy(grasp_features(grasps, net.cfg))
    scale = net.cfg.position_scale
    with torch.no_grad():
        start = net(depth, feats).numpy().copy()
    best = start.copy()
    active = np.ones(n, dtype=bool)
    for _ in range(steps):
        pos = feats[:, :3].clone().requires_grad_(True)
        score = net(depth, torch.cat([pos, feats[:, 3:]], dim=1))
        (grad,) = torch.autograd.grad(score.sum(), pos)
        unit = grad / grad.norm(dim=1, keepdim=True).clamp_min(1e-12)
        trial = feats.clone()
        trial[:, :3] = pos.detach() + (step_m / scale) * unit
        with torch.no_grad():
            new = net(depth, trial).numpy()
        take = active & (new > best)
        active &= take
        feats[take] = trial[take]
        best[take] = new[take]
        if not active.any():
            break
    out = grasps.copy()
    out[:, POS] = feats[:, :3].numpy().astype(np.float64) * scale + np.asarray(
        net.cfg.position_center)
    return out, start, best


def share(ok: pd.Series) -> str:
    lo, hi = wilson_interval(int(ok.sum()), len(ok))
    return f"{100 * ok.mean():.1f} % ({int(ok.sum())}/{len(ok)}; {100 * lo:.1f}-{100 * hi:.1f})"


def main(steps: int = 10, step_mm: float = 1.0, params: Path = Path("params.yaml"),
         ranker: Path = Path("models/success/primitives.pt"),
         trials: Path = Path("data/evaluation/success_trials.parquet")) -> None:
    p = Params.load(params)
    cfg = p.train_success
    net = load_ranker(ranker)
    records = pd.read_parquet(trials)
    held = held_out_objects(records["object_id"].tolist(), cfg.validation_share, cfg.seed)
    part = records[records["object_id"].isin(held)].reset_index(drop=True)
    objects = {o.object_id: o for o in load_split("primitives", "train")}
    scenes = part.groupby("scene").first()
    images = dict(zip(scenes.index, render_at_yaws([objects[i] for i in scenes["object_id"]],
                                                   scenes["yaw"].to_numpy(), p.camera),
                      strict=True))
    refined, before, after = [], [], []
    for scene, rows in part.groupby("scene", sort=False):
        g, b, a = refine(net, images[scene], np.stack(rows["grasp"]), steps, step_mm / 1000)
        refined.append(g)
        before.append(b)
        after.append(a)
    grasps = np.concatenate(refined)
    part = part.assign(before=np.concatenate(before), after=np.concatenate(after),
                       moved=np.linalg.norm(grasps[:, POS] - np.stack(part["grasp"])[:, POS],
                                            axis=1))
    new = evaluate_trials([objects[i] for i in part["object_id"]], grasps, part["yaw"].to_numpy(),
                          p.simulation, p.hand, progress=True)
    part = part.assign(new_success=new["success"].to_numpy(bool),
                       new_pushes=new["disturb_success"].to_numpy(bool))
    print(f"{len(part)} samples of {part['scene'].nunique()} held-out images; moved median "
          f"{1000 * part['moved'].median():.1f} mm (max {1000 * part['moved'].max():.1f}); "
          f"logit median {np.median(part['before']):.2f} -> {np.median(part['after']):.2f}")
    print(f"samples that hold: {share(part['success'])} -> {share(part['new_success'])}")
    print(f"samples that survive the pushes: {share(part['disturb_success'])} -> "
          f"{share(part['new_pushes'])}")
    for name, score, ok, push in (("original", "before", "success", "disturb_success"),
                                  ("refined", "after", "new_success", "new_pushes")):
        pick = part.sort_values(["scene", score], ascending=[True, False]).groupby("scene").head(1)
        print(f"ranker's pick of each image, {name}: holds {share(pick[ok])}, pushes "
              f"{share(pick[push])}")


if __name__ == "__main__":
    typer.run(main)
