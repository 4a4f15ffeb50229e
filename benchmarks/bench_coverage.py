"""How much of the success–coverage AUC's gap is the objects nothing holds, and how much do
the figures hang on the coverage radius and angle?

Reruns evaluate_primitives' coverage study (the same test objects, yaws, GAN samples and
rankings; graspwgan.reports.table1.coverage) and reports its figures over all its objects and
over those with at least one good reference grasp. An object without one has no grasp to
cover, yet under the top k of each object its samples count in every precision(k), whatever
the ranker knows; in the pooled curve (6-DOF GraspNet's) a calibrated score puts them last.
Then both AUCs over a grid of radii and angles, and how far the samples land from the nearest
good reference grasp of their type, with their success by that distance (how precisely the
generator places a grasp: the basis of label_primitives' robust jitter). Needs the trained
models (`dvc repro evaluate_primitives`):

    python benchmarks/bench_coverage.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index
from graspwgan.core.params import Params
from graspwgan.core.proximity import covers, grasp_points, rotation_angles
from graspwgan.gan.sampling import load_generator
from graspwgan.gan.success import rank_samples
from graspwgan.objects.datasets import load_split
from graspwgan.reports.coverage import ObjectSets, coverage_metrics
from graspwgan.reports.table1 import coverage_sets, gan_grasps
from graspwgan.scene.depth import object_yaws, render_at_yaws


def object_sets(params: Params, generator, ranker) -> list[ObjectSets]:
    """The coverage study's objects, ranked by the success ranker, simulated."""
    cfg = params.evaluate_primitives
    objects = load_split("primitives", "test")
    yaws = object_yaws(len(objects), cfg.seed)
    images = render_at_yaws(objects, yaws, params.camera)
    samples = gan_grasps(generator, images, cfg.diversity_samples, cfg.seed + 1)  # as the stage
    return coverage_sets(objects, yaws, samples, rank_samples(ranker, images, samples), params)[1]


def nearest_good(sets: list[ObjectSets], points: np.ndarray) -> pd.DataFrame:
    """Per sample with a good reference grasp of its type on its object: the grasp-point
    distance (m) and palm rotation (degrees) to the nearest one (1 mm weighs as 1 degree),
    its type and whether it succeeded."""
    rows = []
    for o in sets:
        good = o.reference[o.reference_ok]
        if not len(good):
            continue
        own, ref = grasp_type_index(o.samples), grasp_type_index(good)
        dist = np.linalg.norm(grasp_points(o.samples, points)[:, None]
                              - grasp_points(good, points)[None], axis=-1)
        turn = rotation_angles(o.samples, good)
        for i in range(len(o.samples)):
            same = ref == own[i]
            if same.any():
                j = np.argmin(np.where(same, dist[i] + 0.001 * turn[i], np.inf))
                rows.append((GRASP_TYPES[own[i]], dist[i, j], turn[i, j], o.samples_ok[i]))
    return pd.DataFrame(rows, columns=["grasp_type", "distance", "turn", "success"])


def oracle_scores(obj: ObjectSets, cover: np.ndarray) -> np.ndarray:
    """Scores that rank an object's samples as well as any ranker could: the successful ones
    first, each next the one that covers the most good reference grasps not yet covered
    (greedy), then the failures. The AUC under them bounds what a better ranker of these very
    samples can reach; the rest is the generator's."""
    useful = cover & obj.samples_ok[:, None] & obj.reference_ok[None]
    left, covered, order = list(np.flatnonzero(obj.samples_ok)), np.zeros(cover.shape[1], bool), []
    while left:
        gains = [int((useful[i] & ~covered).sum()) for i in left]
        i = left.pop(int(np.argmax(gains)))
        covered |= useful[i]
        order.append(i)
    order += list(np.flatnonzero(~obj.samples_ok))
    scores = np.empty(len(order))
    scores[order] = np.arange(len(order), 0, -1)
    return scores


def print_oracle(sets: list[ObjectSets], points: np.ndarray, radius: float,
                 angle_deg: float) -> None:
    """The AUCs under `oracle_scores`: an upper bound of any ranking of these samples."""
    ranked = [ObjectSets(o.reference, o.reference_ok, o.samples, o.samples_ok, oracle_scores(
        o, covers(o.samples, o.reference, points, radius, angle_deg))) for o in sets]
    m = coverage_metrics(ranked, points, radius, angle_deg)
    print(f"ranked by their simulated outcome (the best any ranker of these samples can do): "
          f"AUC {m['auc']:.3f} (top k of each object); top 1: precision "
          f"{100 * m['precision_at_1']:.1f} %, coverage {100 * m['coverage_at_1']:.1f} %")


def print_precision(sets: list[ObjectSets], points: np.ndarray) -> None:
    near = nearest_good(sets, points)
    medians = near.groupby("grasp_type")[["distance", "turn"]].median()
    print("samples to the nearest good reference grasp of their type, median: " + ", ".join(
        f"{t} {1000 * r.distance:.1f} mm / {r.turn:.1f}°" for t, r in medians.iterrows()))
    bins = pd.cut(1000 * near["distance"], [0, 3, 6, 10, 15, 20, np.inf])
    by_bin = near.groupby(bins, observed=True)["success"].agg(["mean", "size"])
    print("success by that distance: " + ", ".join(
        f"{b} mm {100 * r['mean']:.1f} % of {int(r['size'])}" for b, r in by_bin.iterrows()))
    turns = pd.cut(near["turn"], [0, 10, 20, 30, 180], include_lowest=True)
    by_turn = near.groupby(turns, observed=True)["success"].agg(["mean", "size"])
    print("success by the turn to it: " + ", ".join(
        f"{b}° {100 * r['mean']:.1f} % of {int(r['size'])}" for b, r in by_turn.iterrows()))
    cells = near.assign(mm=pd.cut(1000 * near["distance"], [0, 6, 12, np.inf]), deg=turns)
    table = cells.pivot_table(index=["grasp_type", "mm"], columns="deg", values="success",
                              aggfunc=lambda v: f"{100 * v.mean():.0f} % of {len(v)}",
                              observed=True)
    print("success by type, distance (mm) and turn (°):")
    print(table.fillna("-").to_string())


def main(params: Path = Path("params.yaml"), model: Path = Path("models/primitives"),
         ranker: Path = Path("models/success/primitives.pt")) -> None:
    p = Params.load(params)
    generator, _ = load_generator(model)
    sets = object_sets(p, generator, load_ranker(ranker))
    points = np.asarray(generator.cfg.grasp_points, dtype=np.float64)
    cfg = p.evaluate_primitives
    graspable = [o for o in sets if o.reference_ok.any()]
    for name, part in (("all coverage objects", sets),
                       ("objects with a good reference grasp", graspable)):
        m = coverage_metrics(part, points, cfg.coverage_radius, cfg.coverage_angle_deg)
        n = cfg.diversity_samples
        print(f"{name} ({len(part)}): AUC by the success ranker {m['auc']:.3f} (top k of "
              f"each object), {m['pooled_auc']:.3f} (pooled); "
              f"all {n}: precision {100 * m[f'precision_at_{n}']:.1f} %, coverage "
              f"{100 * m[f'coverage_at_{n}']:.1f} %; top 1: precision "
              f"{100 * m['precision_at_1']:.1f} %")
    print_oracle(sets, points, cfg.coverage_radius, cfg.coverage_angle_deg)
    none = [o for o in sets if not o.reference_ok.any()]
    lifted = sum(int(o.samples_ok.sum()) for o in none)
    print(f"{len(none)} objects without a good reference grasp: {lifted} of "
          f"{sum(len(o.samples) for o in none)} of their samples succeed; the ranker's mean "
          f"score {np.mean([o.scores.mean() for o in none]):.3f} on them, "
          f"{np.mean([o.scores.mean() for o in graspable]):.3f} on the others")
    print("radius, angle: AUC top k of each object / pooled")
    for radius in (0.01, 0.02, 0.03):
        grid = {angle: coverage_metrics(sets, points, radius, angle) for angle in (15, 30, 45)}
        print(f"  {100 * radius:.0f} cm: " + ", ".join(
            f"{angle}° {m['auc']:.3f} / {m['pooled_auc']:.3f}" for angle, m in grid.items()))
    print_precision(sets, points)


if __name__ == "__main__":
    typer.run(main)
