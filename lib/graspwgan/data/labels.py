"""Grasp labels: the table of (object, rank, grasp) rows that augmentation turns into shards.

Columns: object_id, rank (0 = best), grasp (11 floats), grasp_type (index into GRASP_TYPES),
score (the labeller's own ranking score), source (the labeller's name), pushes (the label also
survived protocol 2's six pushes; None where its labeller did not run them).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from graspwgan.baselines.planner import candidate_grasps
from graspwgan.core.errors import GraspwganError
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index
from graspwgan.core.params import Params, PrimitiveLabelConfig
from graspwgan.core.progress import track
from graspwgan.core.proximity import covers, rotation_angles
from graspwgan.data.robustness import jittered_trials
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials

LABEL_COLUMNS = ["object_id", "rank", "grasp", "grasp_type", "score", "source", "pushes"]


def labels_table(object_ids: list[str], grasps: list[np.ndarray], scores: list[np.ndarray],
                 source: str) -> pd.DataFrame:
    """Rows for each object's ranked grasps (grasps[i] is (K_i, 11), best first); `pushes`
    unknown (None) until a simulation sets it (`with_pushes`)."""
    rows = []
    for object_id, g, s in zip(object_ids, grasps, scores, strict=True):
        for rank, (grasp, score) in enumerate(zip(g, s, strict=True)):
            rows.append({
                "object_id": object_id, "rank": rank, "grasp": np.asarray(grasp, np.float64),
                "grasp_type": int(grasp_type_index(grasp)), "score": float(score),
                "source": source, "pushes": None,
            })
    return pd.DataFrame(rows, columns=LABEL_COLUMNS)


def with_pushes(candidates: pd.DataFrame, trials: pd.DataFrame, disturbance: bool
                ) -> pd.DataFrame:
    """`candidates` with `pushes` set from their trials (`trials["candidate"]` is a candidate's
    index): whether each also survived the six pushes, which training may ask of the labels
    that teach the grasp type (`train.<dataset>.type_labels`). Left None without the pushes
    (`simulation.disturbance` off) or for a candidate not simulated."""
    if not disturbance:
        return candidates
    outcome = dict(zip(trials["candidate"], trials["disturb_success"].astype(bool), strict=True))
    pushes = [outcome.get(i) for i in candidates.index]
    return candidates.assign(pushes=pd.Series(pushes, index=candidates.index, dtype=object))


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


def passed(trials: pd.DataFrame, protocol: str) -> np.ndarray:
    """Which trials held under `protocol`: firm (protocol 1), or pushes (protocol 1 and the
    6 pushes after it): what a candidate must pass to become a label."""
    ok = trials["success"].to_numpy(bool)
    return ok & trials["disturb_success"].to_numpy(bool) if protocol == "pushes" else ok


def filter_by_simulation(objects: list[PrimitiveObject], candidates: pd.DataFrame, k: int,
                         sim_cfg, hand_cfg, protocol: str = "firm", progress: bool = True
                         ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The best `k` candidates of each object that hold in simulation (`passed`); and all
    trials run.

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
        for (oid, i), ok in zip(batch, passed(sim, protocol), strict=True):
            tried[oid] += 1
            if ok:
                found[oid].append(i)
        trials.append(sim.assign(candidate=[i for _, i in batch],
                                 grasp_type=rows["grasp_type"].to_numpy()))
    kept = candidates.loc[[i for oid in ranked for i in found[oid]]]
    trials = pd.concat(trials, ignore_index=True)
    return keep_top_k(with_pushes(kept, trials, sim_cfg.disturbance), k), trials


def type_names(grasp_type: pd.Series) -> pd.Series:
    """The grasp type's name (GRASP_TYPES) of each row's `grasp_type` index."""
    return grasp_type.map(lambda t: GRASP_TYPES[int(t)])


def filter_stats(trials: pd.DataFrame, kept: pd.DataFrame, n_objects: int,
                 protocol: str = "firm") -> dict:
    """How many simulated candidates passed (`passed`), by shape and by grasp type; objects
    left out."""
    trials = trials.assign(held=passed(trials, protocol))

    def rates(col: pd.Series) -> dict:
        grouped = trials.groupby(col)["held"]
        return {str(key): {"simulated": int(n), "passed": int(p)}
                for key, n, p in zip(grouped.size().index, grouped.size(), grouped.sum(),
                                     strict=True)}

    names = type_names(trials["grasp_type"])
    return {
        "simulated": len(trials), "passed": int(trials["held"].sum()),
        "objects": n_objects, "objects_without_grasp": n_objects - kept["object_id"].nunique(),
        "by_shape": rates(trials["shape"]), "by_grasp_type": rates(names),
    }


def _novelty(types: np.ndarray, i: int, kept: list[int], near: np.ndarray,
             angles: np.ndarray, angle_deg: float) -> int | None:
    """0: a grasp type not kept yet; 1: a new approach or place of a kept type; 2: a new
    heading of a kept grasp; None: a kept grasp already (near it and turned within the angle).
    `types`: each grasp's type index."""
    kept_near = [j for j in kept if near[i, j]]
    if any(angles[i, j] <= angle_deg for j in kept_near):
        return None
    if not any(types[j] == types[i] for j in kept):
        return 0
    return 2 if kept_near else 1


def select_modes(grasps: np.ndarray, k: int, points_in_palm: np.ndarray, radius: float,
                 angle_deg: float) -> list[int]:
    """Up to `k` of an object's grasps (rows in rank order), chosen so that the label set spans
    its modes: greedily the most novel remaining grasp (`_novelty`), the best-ranked among
    equals; grasps that are the same as a kept one are never kept. Indices in choice order."""
    near = covers(grasps, grasps, points_in_palm, radius, angle_deg)
    angles = rotation_angles(grasps, grasps)
    types = grasp_type_index(grasps)
    kept: list[int] = []
    while len(kept) < k:
        scored = [(n, i) for i in range(len(grasps)) if i not in kept
                  if (n := _novelty(types, i, kept, near, angles, angle_deg)) is not None]
        if not scored:
            break
        kept.append(min(scored)[1])
    return kept


def keep_modes(held: pd.DataFrame, cfg: PrimitiveLabelConfig, points_in_palm: np.ndarray
               ) -> pd.DataFrame:
    """Each object's label set from its candidates that held (`select_modes`), ranked in
    choice order from 0."""
    parts = []
    for _, group in held.sort_values(["object_id", "rank"]).groupby("object_id"):
        chosen = select_modes(np.stack(group["grasp"]), cfg.top_k, points_in_palm,
                              cfg.mode_radius, cfg.mode_angle_deg)
        parts.append(group.iloc[chosen].assign(rank=np.arange(len(chosen))))
    if not parts:
        return held.iloc[:0].copy()
    return pd.concat(parts).reset_index(drop=True)


def simulate_all(objects: list[PrimitiveObject], candidates: pd.DataFrame, sim_cfg, hand_cfg,
                 protocol: str = "firm", progress: bool = True
                 ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Every candidate simulated once: the candidates that held (`passed`), and the trials."""
    by_id = {o.object_id: o for o in objects}
    sim = evaluate_trials([by_id[oid] for oid in candidates["object_id"]],
                          np.stack(candidates["grasp"]), None, sim_cfg, hand_cfg,
                          progress=progress)
    trials = sim.assign(candidate=candidates.index.to_numpy(),
                        grasp_type=candidates["grasp_type"].to_numpy())
    held = candidates[passed(sim, protocol)]
    return with_pushes(held, trials, sim_cfg.disturbance), trials


def keep_robust(train: list[PrimitiveObject], held: pd.DataFrame, cfg: PrimitiveLabelConfig,
                points_in_palm: np.ndarray, sim_cfg, hand_cfg) -> tuple[pd.DataFrame, dict]:
    """The held candidates that pass at `robust_min_share` of their jittered poses too
    (graspwgan.data.robustness), and what that check did by grasp type."""
    n = cfg.robust_trials
    if n == 0 or len(held) == 0:
        return held, {}
    trials = jittered_trials(train, held, cfg, points_in_palm, sim_cfg, hand_cfg)
    share = passed(trials, cfg.protocol).reshape(len(held), n).mean(axis=1)
    keep = share >= cfg.robust_min_share
    names = type_names(held["grasp_type"]).to_numpy()
    by_type = {t: {"held": int((names == t).sum()), "robust": int(keep[names == t].sum())}
               for t in GRASP_TYPES if (names == t).any()}
    return held[keep], {"trials": len(trials), "held": len(held), "robust": int(keep.sum()),
                        "mean_share": float(share.mean()), "by_grasp_type": by_type}


def label_set_stats(labels: pd.DataFrame) -> dict:
    """What the label sets hold per labelled object: grasps and grasp types; and by grasp type,
    how many of the labels whose pushes were run survived them."""
    by_object = labels.groupby("object_id")
    types = by_object["grasp_type"].nunique()
    stats = {"labelled_objects": int(len(types)),
             "labels_per_object": float(by_object.size().mean()) if len(types) else 0.0,
             "types_per_object": float(types.mean()) if len(types) else 0.0,
             "objects_with_2_types": int((types >= 2).sum())}
    known = labels[labels["pushes"].notna()] if "pushes" in labels else labels.iloc[:0]
    if len(known):
        survived = known.groupby(type_names(known["grasp_type"]))["pushes"]
        stats["surviving_pushes"] = {
            str(t): {"labels": int(n), "survived": int(k)}
            for t, n, k in zip(survived.size().index, survived.size(),
                               survived.sum().astype(int), strict=True)}
    return stats


def held_coverage(labels: pd.DataFrame, held: pd.DataFrame, points_in_palm: np.ndarray,
                  radius: float, angle_deg: float) -> dict:
    """Against all the candidates that held (every one simulated): how many grasps and types
    held per object, and the share of them near a label of their object (the coverage rule
    of the evaluation, docs/gan.md): how much of what the planner can do the labels teach."""
    covered = 0
    for oid, group in held.groupby("object_id"):
        own = labels[labels["object_id"] == oid]
        if len(own):
            hits = covers(np.stack(group["grasp"]), np.stack(own["grasp"]), points_in_palm,
                          radius, angle_deg)
            covered += int(hits.any(axis=1).sum())
    types = held.groupby("object_id")["grasp_type"].nunique()
    return {"held_per_object": float(held.groupby("object_id").size().mean()),
            "held_types_per_object": float(types.mean()),
            "objects_with_2_held_types": int((types >= 2).sum()),
            "coverage_of_held": covered / len(held)}


def primitive_labels(train: list[PrimitiveObject], params: Params
                     ) -> tuple[pd.DataFrame, dict]:
    """label_primitives: planner candidates of the training objects, `top_k` kept per object:
    the best-ranked, or (`selection: modes`) those spanning the object's modes; with
    `sim_filter` only those that hold in simulation under `protocol` (and with
    `robust_trials` at jittered poses too). And the filter's and the label sets' statistics
    (params sections: label_primitives, planner, simulation, hand, model)."""
    cfg, sim_cfg, hand_cfg = params.label_primitives, params.simulation, params.hand
    points = np.asarray(params.model.grasp_points, dtype=np.float64)
    candidates = require_labels(planner_labels(train, params.planner), "label_primitives",
                                len(train), "the planner declines every one: wider than "
                                "every grip, or no training objects")
    stats: dict = {"sim_filter": cfg.sim_filter, "selection": cfg.selection,
                   "protocol": cfg.protocol, "objects": len(train)}
    held = None
    if not cfg.sim_filter:
        labels = (keep_modes(candidates, cfg, points) if cfg.selection == "modes"
                  else keep_top_k(candidates, cfg.top_k))
    elif cfg.selection == "modes":
        held, trials = simulate_all(train, candidates, sim_cfg, hand_cfg, cfg.protocol)
        held, robust = keep_robust(train, held, cfg, points, sim_cfg, hand_cfg)
        if robust:
            stats["robustness"] = robust
        labels = keep_modes(held, cfg, points)
    else:
        labels, trials = filter_by_simulation(train, candidates, cfg.top_k, sim_cfg, hand_cfg,
                                              cfg.protocol)
    if cfg.sim_filter:
        stats.update(filter_stats(trials, labels, len(train), cfg.protocol))
        require_labels(labels, "label_primitives", len(train),
                       f"none of their {len(trials)} simulated planner grasps held")
    stats["label_sets"] = label_set_stats(labels)
    if held is not None and len(held):
        stats["label_sets"].update(held_coverage(labels, held, points, cfg.mode_radius,
                                                 cfg.mode_angle_deg))
    return labels, stats
