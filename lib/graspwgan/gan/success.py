"""The success ranker of the GAN's samples: how likely a grasp is to pass the judge, given the
depth image, learned from the generator's own samples of the training objects, simulated.

The critic scores how label-like a grasp is, not whether it holds: its pick of 32 samples
lifted less often than a random sample (docs/gan.md). A generator of many different grasps
needs a ranker that knows which of them hold, as 6-DOF GraspNet pairs its sampler with an
evaluator. This one is the discriminative baseline's network (graspwgan.baselines.ranker),
trained on what it will rank: `samples_per_image` samples of each training object at
`yaws_per_object` seeded yaws, each simulated by the judge (protocol 1, then the pushes of
protocol 2 where `simulation.disturbance` is on). A share of the objects is held out to measure
it: ROC AUC, and the success of its pick per image against a random sample's (the base rate)
and the best pick possible (an image with any sample that lifts), under both protocols.

What it learns is `target`: protocol 1's outcome (firm), protocol 2's (pushes), or their mean
(both), a soft label of 1 for a grasp that also survives the pushes and 1/2 for one that only
holds. Ranked by the last, the pick is the sample with the most expected protocols passed: a
ranker of holding alone is as glad of a grasp that the first push knocks loose.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from graspwgan.baselines.ranker import RankerNet, classification_metrics, predict, train_ranker
from graspwgan.core.params import CameraConfig, HandConfig, SimulationConfig, SuccessConfig
from graspwgan.gan.networks import Generator
from graspwgan.gan.sampling import sample_grasps, types_to_one_hot
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials


@dataclass(frozen=True)
class SampleTrials:
    """The simulated samples: one row per sample, and the depth image of each scene."""

    trials: pd.DataFrame   # object_id, scene, yaw, sample, grasp, success, disturb_success, ...
    images: np.ndarray     # (scenes, H, W); trials["scene"] indexes it


def success_config(cfg: SuccessConfig, cam: CameraConfig) -> SuccessConfig:
    """`train_success` with its ranker's depth range set to the camera's: the ranker scales
    depth as the images it ranks were rendered, and params hold the range once, in `camera`."""
    return replace(cfg, ranker=replace(cfg.ranker, near=cam.near, far=cam.far))


def simulate_samples(objects: list[PrimitiveObject], generator: Generator, cfg: SuccessConfig,
                     cam: CameraConfig, sim: SimulationConfig, hand: HandConfig,
                     progress: bool = True) -> SampleTrials:
    """`cfg.samples_per_image` GAN samples of every object (of `ranker_objects`) at each of
    its seeded yaws, each simulated (protocol 1 and the pushes)."""
    objects = ranker_objects(objects, cfg)
    scenes = [(o, y) for o, yaws in zip(objects, _yaws(len(objects), cfg), strict=True)
              for y in yaws]
    yaws = np.array([y for _, y in scenes])
    images = render_at_yaws([o for o, _ in scenes], yaws, cam)
    n = cfg.samples_per_image
    grasps = types_to_one_hot(sample_grasps(generator, images, n, seed=cfg.seed)).reshape(-1, 11)
    scene = np.repeat(np.arange(len(scenes)), n)
    trials = evaluate_trials([scenes[i][0] for i in scene], grasps, yaws[scene], sim, hand,
                             progress=progress)
    trials = trials.assign(scene=scene, yaw=yaws[scene], sample=np.tile(np.arange(n), len(scenes)),
                           grasp=list(grasps))
    return SampleTrials(trials.reset_index(drop=True), images)


def ranker_objects(objects: list[PrimitiveObject], cfg: SuccessConfig) -> list[PrimitiveObject]:
    """All the objects, or a seeded `cfg.max_objects` of them in their order: the ranker
    needs a few thousand samples, not 8 of each of the paper scale's 6,608 objects (53k trials)."""
    if cfg.max_objects == 0 or cfg.max_objects >= len(objects):
        return list(objects)
    rng = np.random.default_rng(cfg.seed)
    return [objects[i] for i in np.sort(rng.choice(len(objects), cfg.max_objects, replace=False))]


def _yaws(n_objects: int, cfg: SuccessConfig) -> np.ndarray:
    """(objects, yaws_per_object) seeded yaws."""
    return object_yaws(n_objects * cfg.yaws_per_object, cfg.seed).reshape(n_objects, -1)


def held_out_objects(object_ids: list[str], share: float, seed: int) -> set[str]:
    """A seeded `share` of the objects, kept out of training to measure the ranker."""
    ids = sorted(set(object_ids))
    n = int(round(share * len(ids)))
    if n == 0:
        return set()
    return set(np.random.default_rng(seed).choice(ids, size=n, replace=False).tolist())


def fit_success_ranker(data: SampleTrials, cfg: SuccessConfig, on_epoch=None
                       ) -> tuple[RankerNet, dict]:
    """The ranker trained on the samples of all but the held-out objects, and its figures on
    both parts (`ranker_metrics`)."""
    trials = data.trials
    held = held_out_objects(trials["object_id"].tolist(), cfg.validation_share, cfg.seed)
    fit = trials[~trials["object_id"].isin(held)]
    if fit.empty:
        raise ValueError("train_success: every object is held out (validation_share too high "
                         "for this few objects)")
    net, history = train_ranker(data.images[fit["scene"].to_numpy()], np.stack(fit["grasp"]),
                                success_targets(fit, cfg.target), cfg.ranker, on_epoch)
    metrics: dict = {"target": cfg.target, "examples": len(fit),
                     "positives": int(fit["success"].sum()),
                     "final_loss": history[-1], "held_out_objects": len(held)}
    for name, part in (("fit", fit), ("held_out", trials[trials["object_id"].isin(held)])):
        if not part.empty:
            metrics[name] = ranker_metrics(net, data.images, part, cfg)
    return net, metrics


def success_targets(trials: pd.DataFrame, target: str) -> np.ndarray:
    """The ranker's label of each simulated sample, in [0, 1] (module docstring)."""
    firm = trials["success"].to_numpy(np.float32)
    pushes = trials["disturb_success"].to_numpy(np.float32)
    return {"firm": firm, "pushes": pushes, "both": (firm + pushes) / 2}[target]


def ranker_metrics(net: RankerNet, images: np.ndarray, part: pd.DataFrame, cfg: SuccessConfig
                   ) -> dict:
    """Classification figures of the ranker on `part` (against protocol 1's outcome), and what
    ranking does with them under each protocol: the success of its pick per image against a
    random sample's (the base rate) and the best possible pick's (`any_success`: the images
    with a sample that lifts); `_pushes` the same with the pushes."""
    scores = score_samples(net, images, part)
    out = classification_metrics(scores, part["success"].to_numpy(bool), cfg.ranker.threshold)
    picks = part.assign(_score=scores).sort_values(["scene", "_score"], ascending=[True, False])
    pick = picks.groupby("scene").head(1)
    for column, suffix in (("success", ""), ("disturb_success", "_pushes")):
        out[f"pick_success{suffix}"] = float(pick[column].mean())
        out[f"any_success{suffix}"] = float(part.groupby("scene")[column].any().mean())
        if suffix:
            out[f"base_rate{suffix}"] = float(part[column].mean())
    out["images"] = int(part["scene"].nunique())
    return out


def score_samples(net: RankerNet, images: np.ndarray, trials: pd.DataFrame) -> np.ndarray:
    """The ranker's P(success) of each trial row's grasp on its scene's image."""
    scores = np.zeros(len(trials))
    for scene, rows in trials.groupby("scene", sort=False):
        where = trials.index.get_indexer(rows.index)
        scores[where] = predict(net, images[int(scene)], np.stack(rows["grasp"]))
    return scores


def rank_samples(net: RankerNet, images: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """(N, n): the ranker's P(success) of each image's samples (N, n, 11)."""
    return np.stack([predict(net, image, s) for image, s in zip(images, samples, strict=True)])
