"""Stage train_ranker's library: fit the ranker on the training objects' simulated candidates
and measure it on the held-out test objects.

Training uses every candidate at every image yaw (`ycb_candidates.rotated_examples`); the test
measurement uses the candidates as sampled (yaw 0). Beside precision and recall at the
threshold it reports what the baseline actually does with the ranker: the success rate of its
top-k per object, against the GPD score's top-k and the base rate.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from graspwgan.baselines.ranker import RankerNet, classification_metrics, predict, train_ranker
from graspwgan.core.params import RankerConfig
from graspwgan.ycb.candidates import YcbImages, rotated_examples


def score_candidates(net: RankerNet, candidates: pd.DataFrame, images: YcbImages
                     ) -> np.ndarray:
    """The ranker's P(success) of each candidate row, on its object's yaw-0 image."""
    scores = np.zeros(len(candidates))
    for object_id, group in candidates.groupby("object_id", sort=False):
        image = images.of(str(object_id))[0]
        grasps = np.stack(group["grasp"].map(np.asarray).to_numpy())
        scores[candidates.index.get_indexer(group.index)] = predict(net, image, grasps)
    return scores


def top_k_success(candidates: pd.DataFrame, scores: np.ndarray, k: int) -> float:
    """Mean over objects of the success share among each object's `k` best-scored candidates."""
    df = candidates.assign(_score=scores).sort_values(["object_id", "_score"],
                                                      ascending=[True, False])
    top = df.groupby("object_id").head(k)
    return float(top.groupby("object_id")["success"].mean().mean()) if len(top) else 0.0


def fit_ranker(candidates: pd.DataFrame, images: YcbImages, cfg: RankerConfig,
               on_epoch=None) -> tuple[RankerNet, dict]:
    """Train on the `train` split; metrics on `train` and `test` (yaw 0) for the report."""
    train = candidates[candidates["split"] == "train"]
    depth, grasps, labels = rotated_examples(train, images)
    net, history = train_ranker(depth, grasps, labels, cfg, on_epoch)
    metrics: dict = {"train_examples": len(labels), "train_positives": int(labels.sum()),
                     "final_loss": history[-1]}
    for split in ("train", "test"):
        part = candidates[candidates["split"] == split].reset_index(drop=True)
        if part.empty:
            continue
        scores = score_candidates(net, part, images)
        m = classification_metrics(scores, part["success"].to_numpy(bool), cfg.threshold)
        m["objects"] = int(part["object_id"].nunique())
        m["top5_success"] = top_k_success(part, scores, 5)
        m["gpd_top5_success"] = top_k_success(part, part["gpd_score"].to_numpy(), 5)
        metrics[split] = m
    return net, metrics
