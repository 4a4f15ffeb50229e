"""Stage label@ycb's library: the ranker's top-k simulated candidates per training object,
plus the fitted planner's lifting grasps (plan_ycb) when `planned_top_k` > 0.

The paper's YCB labels are the GPD-style pipeline's best grasps. Here the ranker orders each
training object's simulated candidates (on the object's yaw-0 image) and the best `top_k` are
kept (source "ranker"). With `planned_top_k` > 0, the first that many of plan_ycb's grasps
(the planner's order; score = −that index) are added (source "fitted_planner"); 0 gives the
paper's labels alone. With `sim_filter` (the default, as for primitives) only candidates that
lifted the object in simulation are eligible: their labels are already paid for by sample_ycb,
and a GAN taught failing grasps learns to fail (the same filter applies to the plans). An
object with no lifting grasp gets no labels (counted in the stage's metrics). Without the
filter the ranker's top_k are kept whatever they did.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from graspwgan.baselines.ranker import RankerNet, load_ranker
from graspwgan.core.atomic import read_parquet
from graspwgan.core.params import LabelConfig, YcbLabelConfig
from graspwgan.data.labels import label_set_stats, labels_table, require_labels
from graspwgan.ycb.candidates import YcbImages, read_images
from graspwgan.ycb.ranking import score_candidates, top_k_success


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


def planned_labels(plans: pd.DataFrame, cfg: YcbLabelConfig) -> pd.DataFrame:
    """Label rows (source "fitted_planner") of each object's first `planned_top_k` plans,
    among those that lifted with `sim_filter`."""
    df = plans[plans["success"].astype(bool)] if cfg.sim_filter else plans
    top = df.sort_values(["object_id", "candidate"]).groupby("object_id").head(cfg.planned_top_k)
    ids, grasps, scores = [], [], []
    for object_id, group in top.groupby("object_id", sort=True):
        ids.append(str(object_id))
        grasps.append(np.stack(group["grasp"].map(np.asarray).to_numpy()))
        scores.append(-group["candidate"].to_numpy(np.float64))
    return labels_table(ids, grasps, scores, source="fitted_planner")


def with_planned(labels: pd.DataFrame, stats: dict, plans: pd.DataFrame, cfg: YcbLabelConfig,
                 train_ids: set[str]) -> tuple[pd.DataFrame, dict]:
    """The ranker's labels plus `planned_labels`, and the stats updated for both sources.

    `train_ids`: the training objects with GPD candidates; those with plans are added to the
    count of objects."""
    planned = planned_labels(plans, cfg)
    both = pd.concat([labels, planned], ignore_index=True) if len(planned) else labels
    objects = len(set(train_ids) | set(plans["object_id"]))
    return both, {**stats, "planned_top_k": cfg.planned_top_k, "objects": objects,
                  "planned": len(plans), "planned_lifted": int(plans["success"].sum()),
                  "grasps_ranker": len(labels), "grasps_fitted_planner": len(planned),
                  "grasps": len(both),
                  "objects_without_grasp": objects - both["object_id"].nunique()}


def ycb_labels(cfg: YcbLabelConfig) -> tuple[pd.DataFrame, dict]:
    """label@ycb: the ranker's top candidates of each training object (`ranker_labels`),
    plus the fitted planner's (`with_planned`) when `cfg.planned_top_k` > 0."""
    candidates = read_parquet("data/ycb/candidates.parquet", "YCB candidates")
    labels, stats = ranker_labels(load_ranker("models/ranker.pt"), candidates,
                                  read_images("data/ycb/images.npz"), cfg)
    train_ids = set(candidates.loc[candidates["split"] == "train", "object_id"])
    if cfg.planned_top_k > 0:
        labels, stats = with_planned(labels, stats, read_parquet("data/ycb/plans.parquet",
                                                                 "YCB plans"), cfg, train_ids)
    require_labels(labels, "label_ycb", len(train_ids), "no simulated candidate of the ranker "
                   "or the fitted planner held")
    return labels, {**stats, "label_sets": label_set_stats(labels)}
