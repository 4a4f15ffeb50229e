"""Does the GAN cover the good grasps, or one grasp per object? Success–coverage, measured.

After 6-DOF GraspNet's success–coverage curve, for a hand with fixed postures:

- **Reference set** of a test object: every candidate the planner builds for it (all grasp
  types, approaches and headings; `baselines.planner.candidate_grasps`) at the object's yaw,
  simulated; the ones that succeed under protocol 1 are its good grasps.
- **Covers**: a generated grasp covers a good reference grasp when both have the same grasp
  type, their grasp points (the type's `model.grasp_points`, where the fingers close) are
  within `coverage_radius` and their approach axes (palm −Y) within `coverage_angle_deg`
  (`graspwgan.core.proximity.covers`, the rule labelling uses for its modes too).
- **Ranking**: the critic's score, within each object (critic scores are not calibrated
  across images). Keeping the top k samples of every object, k = 1 … n:
  precision(k) = share of the kept samples that succeed in simulation;
  coverage(k) = share of all good reference grasps covered by a kept sample that succeeded.
  AUC = the area under precision over coverage (steps from coverage 0), at most the final
  coverage; 1 only if every sample succeeds and the good grasps are all covered.
- **Pooled ranking** (`pooled_auc`): 6-DOF GraspNet's own curve. All objects' samples sorted
  together by score, highest first; after each distinct score, precision = share of the samples
  so far that succeed, coverage = share of all good reference grasps covered by them. Only a
  score calibrated across images (the success ranker's probability) means the same on every
  object; then an object nothing holds, scored low, comes last and costs no area.

Also per object (then averaged): the grasp types among the successful samples against the
reference set's good types, the types among all n samples where the reference set has two or
more, and the entropy of the object's sample type histogram (0 bits: one type; 2: four equal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index
from graspwgan.core.proximity import covers


@dataclass(frozen=True)
class ObjectSets:
    """One object's reference and generated grasps with their simulated outcomes."""

    reference: np.ndarray        # (R, 11) world-frame planner candidates
    reference_ok: np.ndarray     # (R,) protocol-1 success
    samples: np.ndarray          # (n, 11) generated, one-hot types
    samples_ok: np.ndarray       # (n,) protocol-1 success
    scores: np.ndarray           # (n,) the critic's score of each sample


def _covered_by_top(obj: ObjectSets, cover: np.ndarray, k: int) -> np.ndarray:
    top = np.argsort(-obj.scores, kind="stable")[:k]
    hits = cover[top][obj.samples_ok[top]]
    return hits.any(axis=0) & obj.reference_ok if len(hits) else np.zeros_like(obj.reference_ok)


def _entropy_bits(types: np.ndarray) -> float:
    p = np.bincount(types, minlength=len(GRASP_TYPES)) / max(len(types), 1)
    p = p[p > 0]
    return float(-(p * np.log2(p)).sum())


def coverage_metrics(objects: list[ObjectSets], points_in_palm: np.ndarray, radius: float,
                     angle_deg: float, at: tuple[int, ...] = (1, 5)) -> dict[str, float]:
    """The success–coverage figures of the module docstring over `objects`."""
    n = max(len(o.samples) for o in objects)
    covs = [covers(o.samples, o.reference, points_in_palm, radius, angle_deg) for o in objects]
    good = sum(int(o.reference_ok.sum()) for o in objects)
    precision, coverage = [], []
    for k in range(1, n + 1):
        kept = [np.argsort(-o.scores, kind="stable")[:k] for o in objects]
        ok = np.concatenate([o.samples_ok[t] for o, t in zip(objects, kept, strict=True)])
        covered = sum(int(_covered_by_top(o, c, k).sum())
                      for o, c in zip(objects, covs, strict=True))
        precision.append(float(ok.mean()))
        coverage.append(covered / good if good else 0.0)
    steps = np.diff(np.concatenate([[0.0], coverage]))
    out = {"auc": float(np.sum(np.asarray(precision) * steps)),
           **{f"coverage_at_{k}": coverage[min(k, n) - 1] for k in (*at, n)},
           **{f"precision_at_{k}": precision[min(k, n) - 1] for k in (*at, n)}}
    out["pooled_auc"] = _pooled_auc(objects, covs)
    out.update(_type_figures(objects))
    out["reference_good_per_object"] = good / len(objects)
    return out


def _first_cover_gains(obj: ObjectSets, cover: np.ndarray) -> np.ndarray:
    """(n,) good reference grasps each sample covers first, in the object's order by score."""
    order = np.argsort(-obj.scores, kind="stable")
    hits = cover[order] & obj.samples_ok[order, None] & obj.reference_ok[None]
    gains = np.zeros(len(order), dtype=np.int64)
    first = hits.argmax(axis=0)[hits.any(axis=0)]
    np.add.at(gains, first, 1)
    out = np.empty_like(gains)
    out[order] = gains
    return out


def pooled_auc(objects: list[ObjectSets], points_in_palm: np.ndarray, radius: float,
               angle_deg: float) -> float:
    """The area under precision over coverage with every object's samples ranked together
    (module docstring); tied scores form one step, so the figure does not hang on their
    order."""
    return _pooled_auc(objects, [covers(o.samples, o.reference, points_in_palm, radius,
                                        angle_deg) for o in objects])


def _pooled_auc(objects: list[ObjectSets], covs: list[np.ndarray]) -> float:
    """`pooled_auc` given each object's (n, R) sample-covers-reference matrix."""
    gains = np.concatenate([_first_cover_gains(o, c)
                            for o, c in zip(objects, covs, strict=True)])
    scores = np.concatenate([o.scores for o in objects])
    ok = np.concatenate([o.samples_ok for o in objects])
    good = sum(int(o.reference_ok.sum()) for o in objects)
    if not good:
        return 0.0
    order = np.argsort(-scores, kind="stable")
    step_ends = np.flatnonzero(np.append(np.diff(scores[order]) != 0, True))
    precision = np.cumsum(ok[order])[step_ends] / (step_ends + 1)
    coverage = np.cumsum(gains[order])[step_ends] / good
    return float(np.sum(precision * np.diff(np.concatenate([[0.0], coverage]))))


def _type_figures(objects: list[ObjectSets]) -> dict[str, float]:
    ref_types = [set(grasp_type_index(o.reference[o.reference_ok]).tolist())
                 if o.reference_ok.any() else set() for o in objects]
    ok_types = [set(grasp_type_index(o.samples[o.samples_ok]).tolist())
                if o.samples_ok.any() else set() for o in objects]
    all_types = [set(grasp_type_index(o.samples).tolist()) for o in objects]
    multi = [len(a) for a, r in zip(all_types, ref_types, strict=True) if len(r) >= 2]
    ref_mean = float(np.mean([len(r) for r in ref_types]))
    ok_mean = float(np.mean([len(t) for t in ok_types]))
    return {"reference_types_per_object": ref_mean,
            "successful_types_per_object": ok_mean,
            "successful_types_ratio": ok_mean / ref_mean if ref_mean else 0.0,
            "types_per_object_where_reference_has_2": float(np.mean(multi)) if multi else 0.0,
            "objects_where_reference_has_2": len(multi),
            "type_entropy_bits": float(np.mean([_entropy_bits(grasp_type_index(o.samples))
                                                for o in objects]))}


def single_grasp_coverage(objects: list[ObjectSets], grasps: np.ndarray, ok: np.ndarray,
                          points_in_palm: np.ndarray, radius: float, angle_deg: float) -> float:
    """Coverage of one grasp per object (a baseline's top grasp): the share of good reference
    grasps covered by it when it succeeded."""
    good = sum(int(o.reference_ok.sum()) for o in objects)
    covered = 0
    for o, g, success in zip(objects, grasps, ok, strict=True):
        if success and np.all(np.isfinite(g)):
            hit = covers(g[None], o.reference, points_in_palm, radius, angle_deg)[0]
            covered += int((hit & o.reference_ok).sum())
    return covered / good if good else 0.0
