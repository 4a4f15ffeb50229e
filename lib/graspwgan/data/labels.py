"""Grasp labels: the table of (object, rank, grasp) rows that augmentation turns into shards.

Columns: object_id, rank (0 = best), grasp (11 floats), grasp_type (index into GRASP_TYPES),
score (the labeller's own ranking score), source (the labeller's name).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from graspwgan.baselines.planner import candidate_grasps
from graspwgan.core.errors import GraspwganError
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index
from graspwgan.core.params import Params
from graspwgan.core.progress import track
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials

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
    """Every ranked planner candidate of each object (the stage keeps the best K); an object
    wider than every grip gets none (the planner declines it)."""
    ids, grasps, scores = [], [], []
    for obj in track(objects, "planner", total=len(objects), enabled=progress):
        candidates = candidate_grasps(obj, planner_cfg)
        if not candidates:
            continue
        ids.append(obj.object_id)
        grasps.append(np.stack([c.grasp for c in candidates]))
        scores.append(np.array([c.score for c in candidates]))
    return labels_table(ids, grasps, scores, source="planner")


class NoLabelsError(GraspwganError):
    """A labelling stage found no grasp at all: training on it would fail later, further away
    from the cause."""


def require_labels(labels: pd.DataFrame, stage: str, n_objects: int, why: str) -> pd.DataFrame:
    """`labels` if it has a row; else NoLabelsError saying what produced nothing."""
    if len(labels) == 0:
        raise NoLabelsError(f"{stage}: no grasp label for any of the {n_objects} training "
                            f"objects ({why}), so there is nothing to train on")
    return labels


def keep_top_k(labels: pd.DataFrame, k: int) -> pd.DataFrame:
    """The best `k` rows of each object (by rank), re-ranked from 0."""
    kept = labels.sort_values(["object_id", "rank"]).groupby("object_id").head(k).copy()
    kept["rank"] = kept.groupby("object_id").cumcount()
    return kept.reset_index(drop=True)


def filter_by_simulation(objects: list[PrimitiveObject], candidates: pd.DataFrame, k: int,
                         sim_cfg, hand_cfg, progress: bool = True
                         ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The best `k` candidates of each object that lift it in simulation; and all trials run.

    Candidates are simulated in rank order, in rounds: each round tries, for every object
    still short of `k` successes, its next (k - found) candidates. The planner ranks well, so
    most objects need only their first k trials. Deterministic for any worker count.
    """
    by_id = {o.object_id: o for o in objects}
    ranked = {oid: g.sort_values("rank") for oid, g in candidates.groupby("object_id")}
    tried = dict.fromkeys(ranked, 0)
    found: dict[str, list[int]] = {oid: [] for oid in ranked}
    trials = []
    while True:
        batch = [(oid, int(i)) for oid, g in ranked.items() if len(found[oid]) < k
                 for i in g.index[tried[oid]: tried[oid] + k - len(found[oid])]]
        if not batch:
            break
        rows = candidates.loc[[i for _, i in batch]]
        sim = evaluate_trials([by_id[oid] for oid, _ in batch], np.stack(rows["grasp"]), None,
                              sim_cfg, hand_cfg, progress=progress)
        for (oid, i), ok in zip(batch, sim["success"], strict=True):
            tried[oid] += 1
            if ok:
                found[oid].append(i)
        trials.append(sim.assign(candidate=[i for _, i in batch],
                                 grasp_type=rows["grasp_type"].to_numpy()))
    kept = candidates.loc[[i for oid in ranked for i in found[oid]]]
    return keep_top_k(kept, k), pd.concat(trials, ignore_index=True)


def filter_stats(trials: pd.DataFrame, kept: pd.DataFrame, n_objects: int) -> dict:
    """How many simulated candidates passed, by shape and by grasp type; objects left out."""
    def rates(col: pd.Series) -> dict:
        grouped = trials.groupby(col)["success"]
        return {str(key): {"simulated": int(n), "passed": int(p)}
                for key, n, p in zip(grouped.size().index, grouped.size(), grouped.sum(),
                                     strict=True)}

    names = trials["grasp_type"].map(lambda t: GRASP_TYPES[int(t)])
    return {
        "simulated": len(trials), "passed": int(trials["success"].sum()),
        "objects": n_objects, "objects_without_grasp": n_objects - kept["object_id"].nunique(),
        "by_shape": rates(trials["shape"]), "by_grasp_type": rates(names),
    }


def primitive_labels(train: list[PrimitiveObject], params: Params
                     ) -> tuple[pd.DataFrame, dict]:
    """label_primitives: planner candidates of the training objects, best `top_k` kept
    (only those that lift in simulation, with `sim_filter`); and the filter's statistics
    (params sections: label_primitives, planner, simulation, hand)."""
    cfg, sim_cfg, hand_cfg = params.label_primitives, params.simulation, params.hand
    candidates = require_labels(planner_labels(train, params.planner), "label_primitives",
                                len(train), "the planner declines every one: wider than "
                                "every grip, or no training objects")
    stats: dict = {"sim_filter": cfg.sim_filter, "objects": len(train)}
    if not cfg.sim_filter:
        return keep_top_k(candidates, cfg.top_k), stats
    labels, trials = filter_by_simulation(train, candidates, cfg.top_k, sim_cfg, hand_cfg)
    stats.update(filter_stats(trials, labels, len(train)))
    require_labels(labels, "label_primitives", len(train),
                   f"none of their {len(trials)} simulated planner grasps held")
    return labels, stats
