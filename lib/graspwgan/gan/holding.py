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
type, stay as trained. Measured (docs/gan.md, "A hold head"), the linear head draws fewer of
the failing wraps on cylinders, while the boxes' wraps barely move: where it draws wraps on
boxes it rates them near the pinches, which hold two and a half times as often there. With
`train_success.hold_head.hidden` > 0 the head is instead one hidden layer (ReLU) on the
standardised features, fitted full-batch from seeded weights; it tells the samples of held-out
objects apart with a lower loss, and its draw gains in expectation under both protocols
(docs/gan.md, "A hold head with a hidden layer"). `hidden` 0 is the linear head, fitted as the
survival head is: convex, full-batch, from zeros.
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
from graspwgan.core.params import HoldHeadConfig
from graspwgan.gan.networks import Generator
from graspwgan.gan.success import SampleTrials, held_out_objects
from graspwgan.gan.survival import encoded, fit_head, fit_type_logits

HOLD_FORMAT = "graspwgan.hold_head/1"  # the linear head; /2: `HoldMLP`
MLP_FORMAT = "graspwgan.hold_head/2"
LINEAR = HoldHeadConfig(hidden=0, epochs=1, lr=1.0, weight_decay=0.0, seed=0)  # `fit_head`'s


class HoldMLP(nn.Module):
    """Four logits from one hidden layer on the features standardised by the fit's own mean
    and spread (kept as buffers, so the saved head needs nothing else)."""

    def __init__(self, features: int, hidden: int) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros(features))
        self.register_buffer("scale", torch.ones(features))
        self.net = nn.Sequential(nn.Linear(features, hidden), nn.ReLU(),
                                 nn.Linear(hidden, len(GRASP_TYPES)))

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return self.net((features - self.mean) / self.scale)


def fit_mlp(features: torch.Tensor, types: torch.Tensor, held: torch.Tensor,
            cfg: HoldHeadConfig) -> HoldMLP:
    """`HoldMLP` whose logit of each row's own type predicts its outcome: full-batch Adam from
    weights drawn with `cfg.seed` (the global torch RNG is left as it was)."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(cfg.seed)
        head = HoldMLP(features.shape[1], cfg.hidden)
    head.mean.copy_(features.mean(dim=0))
    head.scale.copy_(features.std(dim=0) + 1e-6)
    opt = torch.optim.Adam(head.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    return fit_type_logits(head, opt, features, types, held, cfg.epochs)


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
                  grasps: np.ndarray, held: np.ndarray, cfg: HoldHeadConfig = LINEAR
                  ) -> nn.Module:
    """The hold head fitted on the generator's simulated samples (module docstring): linear
    where `cfg.hidden` is 0, else a `HoldMLP`."""
    rows = hold_rows(generator, images, scene, grasps, held)
    with torch.enable_grad():
        return fit_head(*rows) if cfg.hidden == 0 else fit_mlp(*rows, cfg)


def hold_head_from_samples(generator: Generator, data: SampleTrials, validation_share: float,
                           seed: int, cfg: HoldHeadConfig = LINEAR) -> tuple[nn.Module, dict]:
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
        head = fit_hold_head(generator, data.images, scene[~test], grasps[~test], held[~test],
                             cfg)
        metrics.update(held_out_metrics(generator, head, data.images, scene[test],
                                        grasps[test], held[test]))
    return fit_hold_head(generator, data.images, scene, grasps, held, cfg), metrics


@torch.no_grad()
def held_out_metrics(generator: Generator, head: nn.Module, images: np.ndarray,
                     scene: np.ndarray, grasps: np.ndarray, held: np.ndarray) -> dict:
    """ROC AUC of the head's P(holds) of each sample's own type, over all the samples and
    averaged over the images whose samples both held and failed (within an image), and its
    mean log loss (what `hold_head.hidden` was chosen by)."""
    features, types, outcome = hold_rows(generator, images, scene, grasps, held)
    logit = head(features).gather(1, types[:, None])[:, 0]
    prob = torch.sigmoid(logit).numpy()
    within = [roc_auc(prob[scene == s], held[scene == s]) for s in np.unique(scene)
              if 0 < held[scene == s].mean() < 1]
    return {"held_out_auc": roc_auc(prob, held),
            "held_out_log_loss": float(
                nn.functional.binary_cross_entropy_with_logits(logit, outcome)),
            "held_out_auc_within_image": float(np.mean(within)) if within else float("nan"),
            "held_out_mixed_images": len(within)}


def save_hold_head(head: nn.Module, path: str | Path, metrics: dict) -> None:
    payload = {"format": HOLD_FORMAT, "state_dict": head.state_dict(), "metrics": metrics}
    if isinstance(head, HoldMLP):
        payload.update(format=MLP_FORMAT, hidden=head.net[0].out_features)
    write_torch(payload, Path(path))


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
    features = generator.cfg.depth_features
    if payload.get("format") == HOLD_FORMAT:
        head: nn.Module = nn.Linear(features, len(GRASP_TYPES))
    elif payload.get("format") == MLP_FORMAT:
        head = HoldMLP(features, int(payload["hidden"]))
    else:
        raise InputFileError(f"{path} is not a graspwgan hold head (format "
                             f"{payload.get('format')!r})")
    try:
        head.load_state_dict(payload["state_dict"])
    except RuntimeError as exc:
        raise InputFileError(f"{path}: a hold head for another generator ({exc})") from exc
    generator.hold_head = head.requires_grad_(False)
    generator.hold_weight = weight
    return generator
