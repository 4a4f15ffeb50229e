"""A hold head: P(a grasp the generator places of type t on this image holds | depth).

The type head learns the label sets' type histogram, and the survival head whether a held
grasp of a type survives the pushes; neither says whether the generator's own grasp of a type
holds at all: 20 of the 31 wraps of Table 1's random sample on test boxes failed, and 31 of
its 100 on cylinders, though the prior and the survival head favour the wrap. Stage
train_success already simulates the generator's own samples of every training object, the
outcome of each type's grasp on each image; after it, a linear head on the generator's frozen
depth features learns each type's P(holds | depth) from them (four logits, each sample
teaching its own type's, a logistic regression per type, as the survival head:
`graspwgan.gan.survival.fit_head`). Sampling multiplies each type's probability by its
hold ** `sampling.hold_weight` (`networks.survival_weighted`).

Only the type draw moves: the generator's weights, and every grasp it places for a given
type, stay as trained. Measured (docs/gan.md, "A hold head"), it draws fewer of the failing
wraps on cylinders; the boxes' wraps barely move. The fit is convex, full-batch and starts
from zeros: no randomness.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from graspwgan.baselines.ranker import roc_auc
from graspwgan.core.atomic import read_torch, write_torch
from graspwgan.core.errors import InputFileError
from graspwgan.core.grasp import GRASP_TYPES, TYPE
from graspwgan.gan.networks import Generator
from graspwgan.gan.success import SampleTrials, held_out_objects
from graspwgan.gan.survival import encoded, fit_head

HOLD_FORMAT = "graspwgan.hold_head/1"


@torch.no_grad()
def hold_rows(generator: Generator, images: np.ndarray, scene: np.ndarray, grasps: np.ndarray,
              held: np.ndarray) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Depth features (N, F) of each sample's image (`images[scene]`), its type (N,) and
    whether it held (N,)."""
    generator.eval()
    depth = torch.from_numpy(np.ascontiguousarray(images, dtype=np.float32).reshape(
        len(images), -1))
    features = encoded(generator, depth)
    types = torch.from_numpy(np.argmax(np.asarray(grasps)[:, TYPE], axis=1).astype(np.int64))
    return (features[torch.from_numpy(np.array(scene, np.int64))], types,
            torch.from_numpy(np.array(held, np.float32)))


def fit_hold_head(generator: Generator, images: np.ndarray, scene: np.ndarray,
                  grasps: np.ndarray, held: np.ndarray) -> nn.Linear:
    """The hold head fitted on the generator's simulated samples (module docstring)."""
    with torch.enable_grad():
        return fit_head(*hold_rows(generator, images, scene, grasps, held))


def hold_head_from_samples(generator: Generator, data: SampleTrials, validation_share: float,
                           seed: int) -> tuple[nn.Linear, dict]:
    """The hold head fitted on all of train_success's samples, and how well a head fitted the
    same way on all but its held-out objects (`held_out_objects`, the ranker's) tells held
    from failed samples there: ROC AUC over the samples, and within one image, between its
    types (the part of the figure the type draw can use)."""
    trials = data.trials
    scene, held = trials["scene"].to_numpy(), trials["success"].to_numpy(bool)
    grasps = np.stack(trials["grasp"].to_numpy())
    out = held_out_objects(trials["object_id"].tolist(), validation_share, seed)
    test = trials["object_id"].isin(out).to_numpy()
    metrics: dict = {"samples": len(trials), "held_out_samples": int(test.sum())}
    if test.any() and not test.all():
        head = fit_hold_head(generator, data.images, scene[~test], grasps[~test], held[~test])
        metrics.update(held_out_metrics(generator, head, data.images, scene[test],
                                        grasps[test], held[test]))
    return fit_hold_head(generator, data.images, scene, grasps, held), metrics


@torch.no_grad()
def held_out_metrics(generator: Generator, head: nn.Linear, images: np.ndarray,
                     scene: np.ndarray, grasps: np.ndarray, held: np.ndarray) -> dict:
    """ROC AUC of the head's P(holds) of each sample's own type, over all the samples and
    averaged over the images whose samples both held and failed (within an image)."""
    features, types, _ = hold_rows(generator, images, scene, grasps, held)
    prob = torch.sigmoid(head(features)).gather(1, types[:, None])[:, 0].numpy()
    within = [roc_auc(prob[scene == s], held[scene == s]) for s in np.unique(scene)
              if 0 < held[scene == s].mean() < 1]
    return {"held_out_auc": roc_auc(prob, held),
            "held_out_auc_within_image": float(np.mean(within)) if within else float("nan"),
            "held_out_mixed_images": len(within)}


def save_hold_head(head: nn.Linear, path: str | Path, metrics: dict) -> None:
    write_torch({"format": HOLD_FORMAT, "state_dict": head.state_dict(), "metrics": metrics},
                Path(path))


def attach_hold_head(generator: Generator, path: str | Path, weight: float) -> Generator:
    """`generator` drawing its types weighted by the hold head saved at `path` ** `weight`
    (`sampling.hold_weight`); `weight` 0 leaves it as it is and reads nothing."""
    if weight == 0:
        return generator
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no hold head at {path}: run the train_success stage first "
                                "(or set sampling.hold_weight to 0)")
    payload = read_torch(path, "hold head")
    if payload.get("format") != HOLD_FORMAT:
        raise InputFileError(f"{path} is not a graspwgan hold head (format "
                             f"{payload.get('format')!r})")
    head = nn.Linear(generator.cfg.depth_features, len(GRASP_TYPES))
    try:
        head.load_state_dict(payload["state_dict"])
    except RuntimeError as exc:
        raise InputFileError(f"{path}: a hold head for another generator ({exc})") from exc
    generator.hold_head = head.requires_grad_(False)
    generator.hold_weight = weight
    return generator
