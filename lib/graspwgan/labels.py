"""Grasp labels: the table of (object, rank, grasp) rows that augmentation turns into shards.

Columns: object_id, rank (0 = best), grasp (11 floats), grasp_type (index into GRASP_TYPES),
score (the labeller's own ranking score), source (the labeller's name).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from graspwgan.config import bounded
from graspwgan.grasp import grasp_type_index
from graspwgan.progress import track
from graspwgan.scene import PrimitiveObject


@dataclass(frozen=True)
class LabelConfig:
    """`label.<dataset>`: how many grasps to keep per object (paper: 2 for primitives)."""

    top_k: int = field(metadata=bounded(ge=1))


LABEL_COLUMNS = ["object_id", "rank", "grasp", "grasp_type", "score", "source"]


def labels_table(object_ids: list[str], grasps: list[np.ndarray], scores: list[np.ndarray],
                 source: str) -> pd.DataFrame:
    """Rows for each object's ranked grasps (grasps[i] is (K_i, 11), best first)."""
    rows = []
    for object_id, g, s in zip(object_ids, grasps, scores, strict=True):
        for rank, (grasp, score) in enumerate(zip(g, s, strict=True)):
            rows.append({
                "object_id": object_id, "rank": rank, "grasp": np.asarray(grasp, np.float64),
                "grasp_type": int(grasp_type_index(grasp)), "score": float(score),
                "source": source,
            })
    return pd.DataFrame(rows, columns=LABEL_COLUMNS)


def planner_labels(objects: list[PrimitiveObject], planner_cfg, progress: bool = True
                   ) -> pd.DataFrame:
    """Every ranked planner candidate of each object (the stage keeps the best K)."""
    from graspwgan.planner import candidate_grasps

    ids, grasps, scores = [], [], []
    for obj in track(objects, "planner", total=len(objects), enabled=progress):
        candidates = candidate_grasps(obj, planner_cfg)
        ids.append(obj.object_id)
        grasps.append(np.stack([c.grasp for c in candidates]))
        scores.append(np.array([c.score for c in candidates]))
    return labels_table(ids, grasps, scores, source="planner")


def keep_top_k(labels: pd.DataFrame, k: int) -> pd.DataFrame:
    """The best `k` rows of each object (by rank), re-ranked from 0."""
    kept = labels.sort_values(["object_id", "rank"]).groupby("object_id").head(k).copy()
    kept["rank"] = kept.groupby("object_id").cumcount()
    return kept.reset_index(drop=True)
