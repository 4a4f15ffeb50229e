"""Stage label@ycb's library: the ranker's top-k simulated candidates per training object.

The paper's YCB labels are the GPD-style pipeline's best grasps. Here the ranker orders each
training object's simulated candidates (on the object's yaw-0 image) and the best `top_k` are
kept. With `sim_filter` (the default, as for primitives) only candidates that lifted the object
in simulation are eligible: their labels are already paid for by sample_ycb, and a GAN taught
failing grasps learns to fail. An object none of whose candidates lifted gets no labels (counted
in the stage's metrics). Without the filter the ranker's top_k are kept whatever they did.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from graspwgan.labels import LabelConfig, labels_table
from graspwgan.ranker import RankerNet
from graspwgan.ycb_candidates import YcbImages
from graspwgan.ycb_ranker import score_candidates, top_k_success


def select_top_k(candidates: pd.DataFrame, scores: np.ndarray, cfg: LabelConfig
                 ) -> pd.DataFrame:
    """Label rows (`labels.LABEL_COLUMNS`, source "ranker") of each object's best candidates."""
    df = candidates.assign(_score=np.asarray(scores, dtype=np.float64))
    if cfg.sim_filter:
        df = df[df["success"].astype(bool)]
    df = df.sort_values(["object_id", "_score", "candidate"], ascending=[True, False, True])
    top = df.groupby("object_id", sort=True).head(cfg.top_k)
    ids, grasps, scores_out = [], [], []
    for object_id, group in top.groupby("object_id", sort=True):
        ids.append(str(object_id))
        grasps.append(np.stack(group["grasp"].map(np.asarray).to_numpy()))
        scores_out.append(group["_score"].to_numpy())
    return labels_table(ids, grasps, scores_out, source="ranker")


def ranker_labels(net: RankerNet, candidates: pd.DataFrame, images: YcbImages,
                  cfg: LabelConfig) -> tuple[pd.DataFrame, dict]:
    """Labels for the training objects, and stats for reports/metrics/labels_ycb.json."""
    train = candidates[candidates["split"] == "train"].reset_index(drop=True)
    scores = score_candidates(net, train, images)
    labels = select_top_k(train, scores, cfg)
    n_objects = int(train["object_id"].nunique())
    return labels, {
        "sim_filter": cfg.sim_filter, "top_k": cfg.top_k, "objects": n_objects,
        "candidates": len(train), "candidates_lifted": int(train["success"].sum()),
        "grasps": len(labels), "objects_without_grasp": n_objects - labels["object_id"].nunique(),
        "ranker_top_k_lifted": top_k_success(train, scores, cfg.top_k),
    }


def ycb_labels(cfg: LabelConfig) -> tuple[pd.DataFrame, dict]:
    """label@ycb: the ranker's top candidates of each training object (`ranker_labels`)."""
    from graspwgan.atomic import read_parquet
    from graspwgan.ranker import load_ranker
    from graspwgan.ycb_candidates import read_images

    candidates = read_parquet("data/ycb/candidates.parquet", "YCB candidates")
    return ranker_labels(load_ranker("models/ranker.pt"), candidates,
                         read_images("data/ycb/images.npz"), cfg)
