"""The discriminative baseline's ranker: P(simulated success | depth image, grasp).

A small conv encoder on the normalised 32×32 depth image, an MLP on grasp features, and a
head on both that outputs one logit. Grasp features are the position relative to a workspace
centre in units of `position_scale` and the full rotation matrix (continuous in the pose and
blind to the q / −q ambiguity), plus the one-hot type. Trained with class-weighted binary
cross-entropy (positive weight = negatives / positives: simulated successes are rare, ~16%),
seeded, on the CPU. Its own module, not the GAN's networks, so tuning one leaves the other be.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from graspwgan.core.atomic import read_torch, write_torch
from graspwgan.core.config import from_dict
from graspwgan.core.errors import InputFileError
from graspwgan.core.grasp import POS, QUAT, TYPE
from graspwgan.core.params import DEPTH_SIDE, RankerConfig
from graspwgan.core.rotations import quat_to_mat
from graspwgan.core.threads import torch_threads

RANKER_FORMAT = "graspwgan.ranker/1"
GRASP_FEATURES = 3 + 9 + (TYPE.stop - TYPE.start)




def grasp_features(grasps: np.ndarray, cfg: RankerConfig) -> np.ndarray:
    """(N, GRASP_FEATURES) float32: scaled position, rotation matrix, type."""
    g = np.asarray(grasps, dtype=np.float64).reshape(-1, 11)
    pos = (g[:, POS] - np.asarray(cfg.position_center)) / cfg.position_scale
    rot = quat_to_mat(g[:, QUAT]).reshape(len(g), 9)
    return np.concatenate([pos, rot, g[:, TYPE]], axis=1).astype(np.float32)


class RankerNet(nn.Module):
    """Depth (B, 1024) metres and grasp features (B, GRASP_FEATURES) → success logit (B,)."""

    def __init__(self, cfg: RankerConfig) -> None:
        super().__init__()
        self.cfg = cfg
        layers: list[nn.Module] = []
        channels, side = 1, DEPTH_SIDE
        for out in cfg.conv_channels:
            layers += [nn.Conv2d(channels, out, 3, stride=2, padding=1), nn.ReLU()]
            channels, side = out, math.ceil(side / 2)
        self.conv = nn.Sequential(*layers, nn.Flatten(),
                                  nn.Linear(channels * side * side, cfg.depth_features), nn.ReLU())
        self.grasp = nn.Sequential(nn.Linear(GRASP_FEATURES, cfg.grasp_hidden), nn.ReLU())
        head: list[nn.Module] = []
        width = cfg.depth_features + cfg.grasp_hidden
        for h in cfg.hidden:
            head += [nn.Linear(width, h), nn.ReLU()]
            width = h
        self.head = nn.Sequential(*head, nn.Linear(width, 1))

    def forward(self, depth: torch.Tensor, grasp: torch.Tensor) -> torch.Tensor:
        scaled = 2.0 * (depth - self.cfg.near) / (self.cfg.far - self.cfg.near) - 1.0
        image = scaled.clamp(-1.0, 1.0).reshape(-1, 1, DEPTH_SIDE, DEPTH_SIDE)
        return self.head(torch.cat([self.conv(image), self.grasp(grasp)], dim=1)).squeeze(1)


def _tensors(depth: np.ndarray, grasps: np.ndarray, cfg: RankerConfig
             ) -> tuple[torch.Tensor, torch.Tensor]:
    d = np.array(depth, dtype=np.float32).reshape(len(grasps), -1)
    if d.shape[1] != DEPTH_SIDE * DEPTH_SIDE:
        raise ValueError(f"ranker depth images must be {DEPTH_SIDE}x{DEPTH_SIDE}, got "
                         f"{d.shape[1]} pixels")
    return torch.from_numpy(d), torch.from_numpy(grasp_features(grasps, cfg))


def train_ranker(depth: np.ndarray, grasps: np.ndarray, labels: np.ndarray, cfg: RankerConfig,
                 on_epoch=None) -> tuple[RankerNet, list[float]]:
    """A ranker fitted to (depth (N, 1024), grasp (N, 11), success (N,)); per-epoch loss.

    `labels` may be soft, in [0, 1] (the share of protocols a grasp passed): the loss's
    minimiser is then monotone in the label's expectation, so the ranking is by it."""
    with torch_threads(1):
        return _train(depth, grasps, labels, cfg, on_epoch)


def _train(depth: np.ndarray, grasps: np.ndarray, labels: np.ndarray, cfg: RankerConfig,
           on_epoch) -> tuple[RankerNet, list[float]]:
    labels = np.asarray(labels, dtype=np.float32)
    if len(labels) == 0:
        raise ValueError("ranker training got no candidates (no training objects?)")
    if labels.min() < 0 or labels.max() > 1:
        raise ValueError(f"ranker labels must lie in [0, 1], got {labels.min()} to {labels.max()}")
    torch.manual_seed(cfg.seed)
    net = RankerNet(cfg)
    d, g = _tensors(depth, grasps, cfg)
    y = torch.from_numpy(labels)
    pos_weight = torch.tensor(class_weight(labels), dtype=torch.float32)
    loss_fn = nn.BCEWithLogitsLoss(pos_weight=pos_weight)
    opt = torch.optim.Adam(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    rng = torch.Generator().manual_seed(cfg.seed)
    history = []
    for epoch in range(cfg.epochs):
        net.train()
        order, total = torch.randperm(len(y), generator=rng), 0.0
        for start in range(0, len(y), cfg.batch_size):
            idx = order[start:start + cfg.batch_size]
            loss = loss_fn(net(d[idx], g[idx]), y[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
        history.append(total / len(y))
        if on_epoch is not None:
            on_epoch(epoch + 1, history[-1])
    net.eval()
    return net, history


def class_weight(labels: np.ndarray) -> float:
    """Weight of a positive in the loss: negatives / positives, so both classes weigh the same
    in total (a soft label counts as that share of a positive); 1 when one class is missing
    (tiny profiles: nothing to balance)."""
    n_pos = float(np.sum(labels))
    return float((len(labels) - n_pos) / n_pos) if 0 < n_pos < len(labels) else 1.0


def predict(net: RankerNet, depth: np.ndarray, grasps: np.ndarray) -> np.ndarray:
    """P(success) (N,) for grasps (N, 11) with their depth images (N, 32, 32) or one image
    (32, 32) shared by all of them."""
    grasps = np.asarray(grasps, dtype=np.float64).reshape(-1, 11)
    if len(grasps) == 0:
        return np.zeros(0)
    depth = np.asarray(depth, dtype=np.float32)
    if depth.size == DEPTH_SIDE * DEPTH_SIDE:
        depth = np.broadcast_to(depth.reshape(1, -1), (len(grasps), depth.size))
    d, g = _tensors(depth, grasps, net.cfg)
    with torch_threads(1), torch.inference_mode():
        return torch.sigmoid(net.eval()(d, g)).numpy().astype(np.float64)


def classification_metrics(prob: np.ndarray, labels: np.ndarray, threshold: float) -> dict:
    """Precision, recall, AUC (rank statistic; 0.5 is chance) and the positive rate."""
    labels = np.asarray(labels, dtype=bool)
    pred = np.asarray(prob) >= threshold
    tp = int((pred & labels).sum())
    return {
        "n": len(labels), "positives": int(labels.sum()), "predicted_positive": int(pred.sum()),
        "precision": float(tp / pred.sum()) if pred.any() else 0.0,
        "recall": float(tp / labels.sum()) if labels.any() else 0.0,
        "auc": roc_auc(prob, labels), "base_rate": float(labels.mean()) if len(labels) else 0.0,
    }


def roc_auc(prob: np.ndarray, labels: np.ndarray) -> float:
    """Area under the ROC curve as the Mann–Whitney statistic (ties count one half)."""
    labels = np.asarray(labels, dtype=bool)
    pos, neg = np.asarray(prob)[labels], np.asarray(prob)[~labels]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    greater = (pos[:, None] > neg[None, :]).sum() + 0.5 * (pos[:, None] == neg[None, :]).sum()
    return float(greater / (len(pos) * len(neg)))


def save_ranker(net: RankerNet, path: str | Path, extra: dict[str, Any] | None = None) -> None:
    """The weights with their config embedded (the file alone is enough to use it)."""
    payload = {"format": RANKER_FORMAT, "config": asdict(net.cfg),
               "state_dict": net.state_dict(),
               "extra": json.loads(json.dumps(extra or {}))}  # plain types: weights_only load
    write_torch(payload, path)


def load_ranker(path: str | Path) -> RankerNet:
    """A ranker saved by `save_ranker`, in eval mode."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no ranker at {path}: run the train_ranker stage first")
    payload = read_torch(path, "ranker")
    if payload.get("format") != RANKER_FORMAT:
        raise InputFileError(f"{path} is not a graspwgan ranker (format "
                             f"{payload.get('format')!r})")
    net = RankerNet(from_dict(RankerConfig, payload["config"], "train_ranker"))
    net.load_state_dict(payload["state_dict"])
    return net.eval()
