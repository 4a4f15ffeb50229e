"""Table 1: lift success of the planner, the planner on a fitted superquadric, and the GAN.

Every test object is placed at a seeded random yaw. It then gets three grasps, all simulated
on the true object: the planner's top grasp on the ground-truth shape ("baseline"); the
planner's top grasp on the superquadric fitted to the object's depth image
("baseline_fitting"); one GAN grasp from z ~ U[-1,1]^n ("gan"); and, when the critic is
given, the GAN's own pick: the best-scored by its critic of the `diversity_samples` samples
drawn for the diversity figures ("gan_critic"); when the success ranker is given
(graspwgan.gan.success), its pick of the same samples ("gan_ranked"). On a subset of the test
objects (`evaluate_primitives.coverage_objects`) the GAN's many samples are also simulated and
compared with every simulated planner candidate: the success–coverage figures of
`graspwgan.reports.coverage`. The baselines' trials and those planner candidates need no GAN:
stage baselines_primitives simulates them beside the training (graspwgan.reports.baselines),
and this module joins the GAN's trials to theirs.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from graspwgan.core.grasp import GRASP_DIM, GRASP_TYPES, grasp_type_index
from graspwgan.core.params import CameraConfig, FitConfig, Params
from graspwgan.core.rotations import quat_to_mat
from graspwgan.gan.sampling import critic_scores, sample_grasps, types_to_one_hot
from graspwgan.gan.success import rank_samples
from graspwgan.reports.baselines import (
    PrimitiveBaselines,
    baseline_rows,
    check_primitive_baselines,
    coverage_subset,
    primitive_baselines,
    reference_rows,
)
from graspwgan.reports.coverage import ObjectSets, coverage_metrics, single_grasp_coverage
from graspwgan.reports.tables import (
    PROTOCOLS,
    firmness,
    markdown_grid,
    paired_difference,
    rate_cells,
    reason_counts,
    rows_in_order,
)
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials, simulate_table
from graspwgan.sim.worker import NO_GRASP

METHODS = ("baseline", "baseline_fitting", "gan", "gan_critic", "gan_ranked")
METHOD_NAMES = {"baseline": "Baseline", "baseline_fitting": "Baseline with fitting",
                "gan": "GAN", "gan_critic": "GAN, critic's pick",
                "gan_ranked": "GAN, ranker's pick"}
RANKED_METHODS = {"critic": "gan_critic", "success": "gan_ranked"}  # the pick of the samples
SHAPE_NAMES = {"box": "Box", "cylinder": "Cylinder", "sphere": "Sphere"}
PAPER_TOTALS = {"baseline": 0.935, "baseline_fitting": 0.787, "gan": 0.905}


def learned_rows(objects: list[PrimitiveObject], yaws: np.ndarray,
                 learned: dict[str, np.ndarray]) -> pd.DataFrame:
    """A row per (object, learned method): `learned` holds each method's grasp per object,
    (N, 11)."""
    rows = [{"object_id": obj.object_id, "shape": obj.shape, "yaw": float(yaw), "method": m,
             "grasp": g[k], "estimated_shape": ""}
            for k, (obj, yaw) in enumerate(zip(objects, yaws, strict=True))
            for m, g in learned.items()]
    return pd.DataFrame(rows, columns=["object_id", "shape", "yaw", "method", "grasp",
                                       "estimated_shape"])


def in_table_order(parts: list[pd.DataFrame], objects: list[PrimitiveObject]) -> pd.DataFrame:
    """The rows of `parts` as one table: object by object in the split's order, methods in
    METHODS order, trials renumbered (`tables.rows_in_order`)."""
    position = {o.object_id: k for k, o in enumerate(objects)}
    return rows_in_order(parts, lambda rows: (rows["object_id"].map(position).to_numpy(),
                                              rows["method"].map(METHODS.index).to_numpy()))


def method_grasps(objects: list[PrimitiveObject], yaws: np.ndarray, images: np.ndarray,
                  learned: dict[str, np.ndarray], cam: CameraConfig, fit_cfg: FitConfig,
                  planner_cfg, progress: bool = True, workers: int = 1) -> pd.DataFrame:
    """One row per (object, method): the grasp to simulate and what produced it; `learned`:
    each learned method's grasp per object, (N, 11). Planning and fitting run on `workers`
    processes (the same rows for any count)."""
    return in_table_order([baseline_rows(objects, yaws, images, cam, fit_cfg, planner_cfg,
                                         progress, workers),
                           learned_rows(objects, yaws, learned)], objects)


def approach_directions(grasps: np.ndarray) -> np.ndarray:
    """World direction of the palm's approach axis (palm-frame −Y) for each grasp."""
    return -quat_to_mat(grasps[..., 3:7])[..., :, 1]


def diversity(samples: np.ndarray) -> dict[str, float | dict[str, float]]:
    """Spread of many GAN grasps per object (samples: (objects, n, 11), one-hot types).

    position_spread_m: mean over objects of the RMS distance of positions to their mean;
    approach_spread_deg: mean angle between each approach direction and the object's mean one;
    type_share: share of each grasp type over all samples; types_per_object: mean number of
    distinct types an object receives.
    """
    pos = samples[..., :3]
    rms = np.sqrt(((pos - pos.mean(axis=1, keepdims=True)) ** 2).sum(-1).mean(-1))
    app = approach_directions(samples)
    mean_dir = app.mean(axis=1, keepdims=True)
    mean_dir /= np.linalg.norm(mean_dir, axis=-1, keepdims=True) + 1e-12
    angles = np.degrees(np.arccos(np.clip((app * mean_dir).sum(-1), -1, 1)))
    types = grasp_type_index(samples)
    share = {t: float(np.mean(types == i)) for i, t in enumerate(GRASP_TYPES)}
    distinct = np.mean([len(np.unique(row)) for row in types])
    return {"position_spread_m": float(rms.mean()), "approach_spread_deg": float(angles.mean()),
            "type_share": share, "types_per_object": float(distinct)}


def present_methods(records: pd.DataFrame) -> list[str]:
    """The methods of METHODS that `records` holds, in table order."""
    return [m for m in METHODS if m in set(records["method"])]


def table1_cells(records: pd.DataFrame) -> pd.DataFrame:
    """Success per protocol, shape (and total) and method, with counts and 95% intervals."""
    return pd.concat([
        rate_cells(records, "shape", "method", row_order=list(SHAPE_NAMES),
                   column_order=present_methods(records), success=col).assign(protocol=col)
        for col in PROTOCOLS], ignore_index=True)


def type_cells(records: pd.DataFrame) -> pd.DataFrame:
    """Success per grasp type (and total) per method: what the paper did not report."""
    present = [t for t in (*GRASP_TYPES, NO_GRASP) if t in set(records["grasp_type"])]
    return rate_cells(records, "grasp_type", "method", row_order=present,
                      column_order=present_methods(records))


def table1_markdown(records: pd.DataFrame, div: dict) -> str:
    """The whole primitives report: Table 1, the paper beside it, types, failures, diversity."""
    all_cells = table1_cells(records)
    cells, pushed = (all_cells[all_cells["protocol"] == col] for col in PROTOCOLS)
    names = {**METHOD_NAMES, **SHAPE_NAMES}
    total = cells[cells["shape"] == "Total"].set_index("method")
    methods = present_methods(records)
    paper = " | ".join(f"{100 * PAPER_TOTALS[m]:.1f}%" if m in PAPER_TOTALS else "–"
                       for m in methods)
    ours = " | ".join(f"{100 * total.loc[m, 'rate']:.1f}%" for m in methods)
    fitted = records[records["method"] == "baseline_fitting"]
    fit_acc = float((fitted["estimated_shape"] == fitted["shape"]).mean())
    share = ", ".join(f"{t} {100 * v:.0f}%" for t, v in div["type_share"].items())
    return "\n".join([
        "# Table 1 — grasp success on primitives", "",
        f"{records['object_id'].nunique()} test objects, each at a seeded random yaw; one grasp "
        "per method per object, simulated in MuJoCo. Cells: success rate (successes/trials; "
        "95% Wilson interval). Judge and protocols: docs/simulation.md.", "",
        f"## Protocol 1: {PROTOCOLS['success']}", "",
        markdown_grid(cells, "shape", "method", names), "",
        f"## Protocol 2: {PROTOCOLS['disturb_success']}", "",
        "The grasps of protocol 1 that also keep the object within the shift and turn bounds "
        "while it is pushed along ±x, ±y, ±z in turn.", "",
        markdown_grid(pushed, "shape", "method", names), "",
        *against_baseline_markdown(records, names), "",
        "## Beside the paper (total)", "",
        "| | " + " | ".join(METHOD_NAMES[m] for m in methods) + " |",
        "|---" * (len(methods) + 1) + "|",
        f"| Patzelt et al. 2019 | {paper} |", f"| this run | {ours} |", "",
        "## Success by grasp type", "",
        markdown_grid(type_cells(records), "grasp_type", "method",
                      {**METHOD_NAMES, NO_GRASP: "no grasp (declined, or no fit)"}), "",
        "## Outcomes by method", "",
        reason_counts(records, "method").rename(columns=METHOD_NAMES).to_markdown(), "",
        "## How firmly the successes hold (medians)", "",
        firmness(records, "method").rename(index=METHOD_NAMES).to_markdown(), "",
        f"Superquadric shape classification accuracy: {100 * fit_acc:.1f}%.", "",
        "## Diversity of GAN grasps", "",
        f"Over {div['samples_per_object']} samples of z per test object: position spread "
        f"{100 * div['position_spread_m']:.1f} cm (RMS about the mean), approach spread "
        f"{div['approach_spread_deg']:.1f}° (mean angle to the mean direction), "
        f"{div['types_per_object']:.2f} distinct grasp types per object; type share: {share}.",
        "", *coverage_markdown(div.get("coverage")),
    ])


def against_baseline(records: pd.DataFrame) -> dict[str, dict[str, dict[str, float]]]:
    """Each method's success minus the Baseline's on the same objects, per protocol, paired
    (graspwgan.reports.tables.paired_difference)."""
    return {m: {col: paired_difference(records, m, "baseline", col) for col in PROTOCOLS}
            for m in present_methods(records) if m != "baseline"}


def against_baseline_markdown(records: pd.DataFrame, names: dict[str, str]) -> list[str]:
    """The paired differences as a table: points, with their 95% interval."""
    diffs = against_baseline(records)
    if not diffs:
        return []
    rows = [f"| {names[m]} | " + " | ".join(
        f"{100 * d['diff']:+.1f} ({100 * d['low']:+.1f} to {100 * d['high']:+.1f})"
        for d in per.values()) + " |" for m, per in diffs.items()]
    return ["## Against the Baseline, paired", "",
            "Success minus the Baseline's, in points, over the same objects at the same yaws "
            "(95% interval of the mean per-object difference).", "",
            "| | " + " | ".join(PROTOCOLS.values()) + " |",
            "|---" * (len(PROTOCOLS) + 1) + "|", *rows]


def coverage_markdown(cov: dict | None) -> list[str]:
    """The success–coverage section (definitions: graspwgan.reports.coverage, docs/gan.md)."""
    if not cov:
        return []
    n = cov["samples_per_object"]
    return [
        "## Coverage of the good grasps (success–coverage)", "",
        f"On {cov['objects']} test objects every planner candidate was simulated: "
        f"{cov['reference_good_per_object']:.2f} good grasps and "
        f"{cov['reference_types_per_object']:.2f} good grasp types per object (the reference "
        f"set). The GAN's {n} samples per object, simulated and ranked by its critic or by "
        "the success ranker; a good grasp is covered by a successful sample of its type "
        "within the radius and angle (docs/gan.md).", "",
        "| | coverage | precision |", "|---|---|---|",
        f"| Baseline, its one grasp | {100 * cov['baseline_coverage_at_1']:.1f}% | – |",
        f"| Baseline with fitting, its one grasp | "
        f"{100 * cov['baseline_fitting_coverage_at_1']:.1f}% | – |",
        *(f"| GAN, {who} top {k} | {100 * cov[f'{pre}coverage_at_{k}']:.1f}% | "
          f"{100 * cov[f'{pre}precision_at_{k}']:.1f}% |"
          for who, pre in (("critic's", ""), ("ranker's", "ranked_")) if f"{pre}auc" in cov
          for k in sorted({1, 5, n})), "",
        f"Success–coverage AUC, the top k of each object: {cov['auc']:.3f} ranked by the "
        "critic" + (f", {cov['ranked_auc']:.3f} by the success ranker" if "ranked_auc" in cov
                    else "")
        + f"; all objects' samples ranked together (6-DOF GraspNet's curve): "
        f"{cov['pooled_auc']:.3f} by the critic"
        + (f", {cov['ranked_pooled_auc']:.3f} by the success ranker's probability"
           if "ranked_pooled_auc" in cov else "")
        + "; successful grasp types per object "
        f"{cov['successful_types_per_object']:.2f} against the reference set's "
        f"{cov['reference_types_per_object']:.2f} (ratio {cov['successful_types_ratio']:.2f}); "
        f"grasp types among the {n} samples where the reference set has two or more "
        f"({cov['objects_where_reference_has_2']:.0f} objects): "
        f"{cov['types_per_object_where_reference_has_2']:.2f}; sample type entropy "
        f"{cov['type_entropy_bits']:.2f} bits per object (0: one type; 2: four equal).", "",
    ]


def table1_metrics(records: pd.DataFrame, div: dict) -> dict:
    """Flat metrics for `dvc metrics diff`: success per method × shape, plus diversity."""
    cells = table1_cells(records)
    out: dict = {}
    for row in cells.itertuples(index=False):
        method = out.setdefault(row.method, {})
        target = method if row.protocol == "success" else method.setdefault("disturbance", {})
        target[row.shape.lower()] = round(float(row.rate), 4)
        if row.shape == "Total" and row.protocol == "success":
            method["trials"] = int(row.trials)
    out["minus_baseline"] = {
        m: {("lift" if col == "success" else "disturbance"): {
            k: v if k == "pairs" else round(float(v), 4) for k, v in d.items()}
            for col, d in per.items()}
        for m, per in against_baseline(records).items()}
    out["gan_diversity"] = {k: v for k, v in div.items() if not isinstance(v, dict)}
    if div.get("coverage"):
        out["coverage"] = {k: round(float(v), 4) for k, v in div["coverage"].items()}
    return out


def gan_grasps(generator, images: np.ndarray, n: int, seed: int, keep: float = 1.0
               ) -> np.ndarray:
    """(N, n, 11) one-hot GAN grasps per image from z ~ U[-1,1]^latent_dim, seeded; with
    `keep` < 1 the latents off the generator's seams (graspwgan.gan.latents)."""
    return types_to_one_hot(sample_grasps(generator, images, n_per_image=n, seed=seed,
                                          keep=keep))


def evaluate_primitives(objects: list[PrimitiveObject], generator, params: Params,
                        progress: bool = True, critic=None, success=None,
                        baselines: PrimitiveBaselines | None = None
                        ) -> tuple[pd.DataFrame, dict]:
    """Per-trial records of every method on `objects`, and GAN diversity statistics. With
    `critic`, its pick of the GAN's samples and the success–coverage figures (`div["coverage"]`);
    with `success` (the success ranker, graspwgan.gan.success), its pick too, and the
    coverage figures of its ranking. `baselines`: the baselines' trials made beforehand (stage
    baselines_primitives), checked to be of these objects and yaws; None simulates them here.
    Params sections: evaluate_primitives, camera, fitting, planner, simulation, hand,
    train.primitives."""
    cfg = params.evaluate_primitives
    yaws = object_yaws(len(objects), cfg.seed)
    if baselines is None:
        baselines = primitive_baselines(objects, params, progress)
    check_primitive_baselines(baselines, objects, yaws, params)
    images = render_at_yaws(objects, yaws, params.camera)
    many = gan_grasps(generator, images, cfg.diversity_samples, cfg.seed + 1, cfg.latent_keep)
    learned = {"gan": gan_grasps(generator, images, 1, cfg.seed, cfg.latent_keep)[:, 0]}
    rankings: dict[str, np.ndarray] = {}
    if critic is not None:
        rankings["critic"] = sample_scores(critic, generator, images, many, _half_turn(params))
    if success is not None:
        rankings["success"] = rank_samples(success, images, many)
    for name, scores in rankings.items():
        learned[RANKED_METHODS[name]] = many[np.arange(len(many)), scores.argmax(axis=1)]
    gan = simulate_table(learned_rows(objects, yaws, learned), objects, params.simulation,
                         params.hand, progress)
    records = in_table_order([baselines.trials, gan], objects)
    div = diversity(many)
    div["samples_per_object"] = cfg.diversity_samples
    if "critic" in rankings and cfg.coverage_objects > 0:
        div["coverage"] = coverage(objects, yaws, many, rankings, records, generator, params,
                                   baselines.references, progress)
    return records, div


def _half_turn(params: Params) -> bool:
    """Did the primitives' networks train on half-turn representatives?"""
    train = params.train.get("primitives")
    return train is not None and train.symmetry == "half_turn"


def sample_scores(critic, generator, images: np.ndarray, samples: np.ndarray, half_turn: bool
                  ) -> np.ndarray:
    """(N, n): the critic's score of each image's samples; its pick of them, the argmax, is
    the GAN ranking its own grasps with no simulator in the loop."""
    return np.stack([critic_scores(critic, generator, image, s, half_turn)
                     for image, s in zip(images, samples, strict=True)])


def coverage_sets(objects: list[PrimitiveObject], yaws: np.ndarray, samples: np.ndarray,
                  scores: np.ndarray, params: Params, progress: bool = True,
                  references: pd.DataFrame | None = None
                  ) -> tuple[np.ndarray, list[ObjectSets]]:
    """The coverage subset's indices and, for each of its objects, the reference set and the
    samples, all simulated, with the samples' `scores` (N, n) as the ranking. `references`:
    the reference sets simulated beforehand (`PrimitiveBaselines.references`); None
    simulates them here."""
    idx = coverage_subset(len(objects), params.evaluate_primitives.coverage_objects)
    if references is None:
        references = reference_rows(objects, yaws, params)
        if len(references):
            references = simulate_table(references, objects, params.simulation, params.hand,
                                        progress)
    sim = evaluate_trials([objects[i] for i in idx for _ in samples[i]],
                          np.concatenate([samples[i] for i in idx]),
                          np.repeat(yaws[idx], samples.shape[1]), params.simulation,
                          params.hand, progress=progress)
    ok = sim["success"].to_numpy(dtype=bool).reshape(len(idx), -1)
    sets = []
    for j, i in enumerate(idx):
        mine = references[references["object_id"] == objects[i].object_id]
        ref = (np.stack(mine["grasp"].to_numpy()).astype(np.float64) if len(mine)
               else np.zeros((0, GRASP_DIM)))
        ref_ok = mine["success"].to_numpy(dtype=bool) if len(mine) else np.zeros(0, bool)
        sets.append(ObjectSets(ref, ref_ok, samples[i], ok[j], scores[i]))
    return idx, sets


def coverage(objects: list[PrimitiveObject], yaws: np.ndarray, samples: np.ndarray,
             rankings: dict[str, np.ndarray], records: pd.DataFrame, generator, params: Params,
             references: pd.DataFrame | None = None, progress: bool = True) -> dict:
    """Success–coverage of the GAN's samples against each object's simulated planner
    candidates, ranked by the critic's scores (`rankings["critic"]`) and, with the prefix
    `ranked_`, by the success ranker's (`rankings["success"]`); and the coverage of the two
    baselines' single grasps; on a subset. `references`: as `coverage_sets`."""
    cfg = params.evaluate_primitives
    idx, sets = coverage_sets(objects, yaws, samples, rankings["critic"], params, progress,
                              references)
    points = np.asarray(generator.cfg.grasp_points, dtype=np.float64)
    out = coverage_metrics(sets, points, cfg.coverage_radius, cfg.coverage_angle_deg)
    if "success" in rankings:
        ranked = [dataclasses.replace(o, scores=rankings["success"][i])
                  for o, i in zip(sets, idx, strict=True)]
        figures = coverage_metrics(ranked, points, cfg.coverage_radius, cfg.coverage_angle_deg)
        out.update({f"ranked_{k}": v for k, v in figures.items()
                    if k in ("auc", "pooled_auc")
                    or k.startswith(("coverage_at_", "precision_at_"))})
    ids = {objects[i].object_id for i in idx}
    for method in ("baseline", "baseline_fitting"):
        rows = records[(records["method"] == method) & records["object_id"].isin(ids)]
        rows = rows.set_index("object_id").loc[[objects[i].object_id for i in idx]]
        out[f"{method}_coverage_at_1"] = single_grasp_coverage(
            sets, np.stack(rows["grasp"].to_numpy()), rows["success"].to_numpy(bool), points,
            cfg.coverage_radius, cfg.coverage_angle_deg)
    out["objects"] = len(idx)
    out["samples_per_object"] = cfg.diversity_samples
    return out
