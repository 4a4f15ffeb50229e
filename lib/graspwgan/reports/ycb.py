"""YCB evaluation (paper Sec. 4.2): best of 5, GAN vs the discriminative sample-and-rank baseline.

Each test object is placed at `yaws_per_object` seeded yaws (a *scene* each; with a handful of
test objects one yaw per object would give a handful of trials). In every scene:

- GAN: 5 grasps from z ~ U[-1,1]^n on the scene's depth image (seeded per scene);
- GAN, critic-ranked: of `critic_pool` such samples (another seed), the 5 its critic scores
  highest, best first: the GAN ranking its own grasps;
- GAN, ranker-ranked: the same pool, ranked by the discriminative baseline's ranker: the GAN
  in place of the GPD sampler, everything else equal;
- discriminative: fresh GPD-style candidates for the turned object (seeded per scene, a
  different stream from sample_ycb's), ranked by the ranker on the same image; its top 5;
- fitted planner (not in the paper; Table 1's "Baseline with fitting"): the planner's top 5
  on the superquadric fitted to the same image.

The last two need no GAN: stage baselines_ycb simulates them beside the training
(graspwgan.reports.ycb_baselines), and this module joins the GAN's trials to theirs.

Every grasp is simulated. A scene succeeds *best of 5* if any of its grasps lifts the object,
and *top-1* if the first one does (the GAN's first sample, the ranker's best). A method that
produced no grasp for a scene fails it. The time to produce 5 grasps for one object is measured
for both (`time_methods`), each including the depth rendering it needs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from graspwgan.baselines.gpd import point_cloud
from graspwgan.baselines.ranker import RankerNet, predict
from graspwgan.core.params import (
    CameraConfig,
    EvaluateYcbConfig,
    GpdConfig,
    Params,
)
from graspwgan.core.progress import track
from graspwgan.core.threads import torch_threads
from graspwgan.gan.networks import Critic, Generator
from graspwgan.gan.sampling import (
    critic_scores,
    load_critic,
    load_generator,
    sample_grasps,
    types_to_one_hot,
)
from graspwgan.reports.tables import (
    firmness,
    markdown_grid,
    paired_difference,
    rate_cells,
    reason_counts,
    rows_in_order,
)
from graspwgan.reports.ycb_baselines import (
    YcbBaselines,
    check_ycb_baselines,
    ranked_top,
    scene_yaws,
    ycb_baselines,
)
from graspwgan.scene.depth import DepthRenderer
from graspwgan.scene.spec import MeshObject
from graspwgan.sim.engine import simulate_table
from graspwgan.ycb.candidates import object_rng

METHODS = ("gan", "gan_critic", "gan_ranker", "discriminative", "fitted_planner")
METHOD_NAMES = {"gan": "GAN", "gan_critic": "GAN, critic-ranked",
                "gan_ranker": "GAN, ranker-ranked",
                "discriminative": "Discriminative (GPD + ranker)",
                "fitted_planner": "Planner with fitting (superquadric)"}
PAPER = {"gan": 0.671, "discriminative": 0.6875}  # best of 5, Patzelt et al. 2019


@dataclass(frozen=True)
class YcbGan:
    """The YCB networks: the generator, its critic, and whether they trained on half-turn
    representatives (`train.ycb.symmetry`)."""

    generator: Generator
    critic: Critic
    half_turn: bool = False


def load_ycb_gan(model_dir: Path, params: Params) -> YcbGan:
    """The generator and critic of `model_dir`, trained with `params.train.ycb`, drawing types
    as `params.sampling` says."""
    generator, _ = load_generator(model_dir, sampling=params.sampling)
    train = params.train.get("ycb")
    return YcbGan(generator, load_critic(model_dir),
                  train is not None and train.symmetry == "half_turn")


def gan_top(generator, image: np.ndarray, n: int, seed: int) -> np.ndarray:
    """(n, 11) one-hot GAN grasps for one depth image."""
    with torch_threads(1):
        grasps = sample_grasps(generator, image[None], n_per_image=n, seed=seed)
    return types_to_one_hot(grasps)[0]


def gan_scene_grasps(objects: list[MeshObject], gan: YcbGan, ranker: RankerNet,
                     cfg: EvaluateYcbConfig, cam: CameraConfig, progress: bool = True
                     ) -> pd.DataFrame:
    """One row per grasp the GAN's methods propose in each scene: method, object, scene, yaw,
    rank (0 = first), grasp."""
    by_id = {o.object_id: o for o in objects}
    renderer = DepthRenderer(cam)
    rows = []
    scenes = scene_yaws(list(by_id), cfg)
    for oid, k, yaw in track(scenes, "GAN grasps", total=len(scenes), enabled=progress):
        image = renderer.render_rotations(by_id[oid], np.array([yaw]))[0]
        seed = int(object_rng(cfg.seed, oid, k + 2).integers(2**31))
        sampled = gan_top(gan.generator, image, cfg.grasps, seed)
        pool = gan_top(gan.generator, image, cfg.critic_pool, seed + 1)
        with torch_threads(1):
            critic = critic_scores(gan.critic, gan.generator, image, pool, gan.half_turn)
        ranked = pool[np.argsort(-critic, kind="stable")[:cfg.grasps]]  # as critic_ranked
        by_ranker = pool[np.argsort(-predict(ranker, image, pool), kind="stable")[:cfg.grasps]]
        for method, grasps in (("gan", sampled), ("gan_critic", ranked),
                               ("gan_ranker", by_ranker)):
            rows += [{"method": method, "object_id": oid, "scene": k, "yaw": yaw, "rank": r,
                      "grasp": g} for r, g in enumerate(grasps)]
    return pd.DataFrame(rows, columns=["method", "object_id", "scene", "yaw", "rank", "grasp"])


def in_scene_order(parts: list[pd.DataFrame], object_ids: list[str], cfg: EvaluateYcbConfig
                   ) -> pd.DataFrame:
    """The rows of `parts` as one table: scene by scene, methods in METHODS order, by rank,
    trials renumbered (`tables.rows_in_order`)."""
    position = {(o, k): i for i, (o, k, _) in enumerate(scene_yaws(object_ids, cfg))}

    def key_of(rows: pd.DataFrame) -> tuple[np.ndarray, ...]:
        scene = np.array([position[key] for key in zip(rows["object_id"], rows["scene"],
                                                        strict=True)], dtype=np.int64)
        return scene, rows["method"].map(METHODS.index).to_numpy(), rows["rank"].to_numpy()

    return rows_in_order(parts, key_of)


def scene_outcomes(trials: pd.DataFrame, object_ids: list[str], cfg: EvaluateYcbConfig
                   ) -> pd.DataFrame:
    """Per (method, scene): best-of-k and top-1 success from simulated grasp records.

    Scenes a method proposed nothing for are failures (grasps = 0)."""
    rows = []
    scenes = scene_yaws(object_ids, cfg)
    for method in METHODS:
        mine = trials[trials["method"] == method]
        for oid, k, yaw in scenes:
            s = mine[(mine["object_id"] == oid) & (mine["scene"] == k)].sort_values("rank")
            ok = s["success"].to_numpy(bool)
            pushed = s["disturb_success"].to_numpy(bool)
            rows.append({"method": method, "object_id": oid, "scene": k, "yaw": yaw,
                         "grasps": len(s), "lifted": int(ok.sum()),
                         "best_of_k": bool(ok.any()), "top1": bool(ok[0]) if len(ok) else False,
                         "best_of_k_pushed": bool(pushed.any()),
                         "top1_pushed": bool(pushed[0]) if len(pushed) else False})
    return pd.DataFrame(rows)


def evaluate_ycb(objects: list[MeshObject], gan: YcbGan, ranker: RankerNet, params: Params,
                 progress: bool = True, baselines: YcbBaselines | None = None
                 ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Simulated per-grasp records and per-scene outcomes of every method (params sections:
    evaluate_ycb, camera, gpd, fitting, planner, simulation, hand). `baselines`: the
    baselines' trials made beforehand (stage baselines_ycb), checked to be of these scenes;
    None simulates them here."""
    cfg = params.evaluate_ycb
    ids = [o.object_id for o in objects]
    if baselines is None:
        baselines = ycb_baselines(objects, ranker, params, progress)
    check_ycb_baselines(baselines, ids, cfg)
    proposed = gan_scene_grasps(objects, gan, ranker, cfg, params.camera, progress)
    gan_trials = simulate_table(proposed, objects, params.simulation, params.hand, progress)
    trials = in_scene_order([gan_trials, baselines.trials], ids, cfg)
    return trials, scene_outcomes(trials, ids, cfg)


# -- timing --------------------------------------------------------------------------------

def time_methods(obj: MeshObject, generator, ranker: RankerNet, cfg: EvaluateYcbConfig,
                 cam: CameraConfig, gpd_cfg: GpdConfig) -> dict[str, float]:
    """Median seconds to produce `cfg.grasps` grasps for `obj`, from the object to the grasps:
    GAN = depth image + generator; sample-and-rank = GPD candidates (from their own depth
    views) + depth image + ranker. Also each without its ray casting (`*_given_images_s`: as
    with a real sensor, whose images come for free). One untimed warm-up run each fills
    one-off caches. Torch runs on one thread here: a 5-grasp forward pass is too small to
    split, and on a busy 2-core machine two OpenMP threads contend and ran ~100x slower."""
    renderer = DepthRenderer(cam)
    image = renderer.render_rotations(obj, np.zeros(1))[0]
    steps = {
        "render": lambda: renderer.render_rotations(obj, np.zeros(1)),
        "cloud": lambda: point_cloud(obj, cam, gpd_cfg),
        "gan": lambda: gan_top(generator, image, cfg.grasps, 0),
        "rank": lambda: ranked_top(ranker, obj, 0.0, image, cfg.grasps, cam, gpd_cfg,
                                   np.random.default_rng(0)),
    }
    with torch_threads(1):
        t = {name: _median_time(fn, cfg.timing_repeats) for name, fn in steps.items()}
    out = {"gan_s": t["render"] + t["gan"], "sample_and_rank_s": t["render"] + t["rank"],
           "gan_given_images_s": t["gan"],
           "sample_and_rank_given_images_s": max(t["rank"] - t["cloud"], 0.0)}
    out["speedup"] = out["sample_and_rank_s"] / out["gan_s"]
    out["speedup_given_images"] = (out["sample_and_rank_given_images_s"]
                                   / out["gan_given_images_s"])
    return out


def median_timing(per_object: list[dict[str, float]]) -> dict[str, float]:
    """Per-object timings (`time_methods`) combined: the median over objects of each time,
    speedups recomputed from those medians."""
    keys = ["gan_s", "sample_and_rank_s", "gan_given_images_s", "sample_and_rank_given_images_s"]
    out = {k: float(np.median([t[k] for t in per_object])) for k in keys}
    out["speedup"] = out["sample_and_rank_s"] / out["gan_s"]
    out["speedup_given_images"] = out["sample_and_rank_given_images_s"] / out["gan_given_images_s"]
    out["objects"] = len(per_object)
    return out


def _median_time(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


# -- report --------------------------------------------------------------------------------

SCENE_METRICS = ("best_of_k", "top1", "best_of_k_pushed", "top1_pushed")


def ycb_cells(scenes: pd.DataFrame) -> pd.DataFrame:
    """Long table: method × metric (best_of_k, top1) with counts and 95% Wilson intervals."""
    long = pd.concat([scenes.assign(metric=m, success=scenes[m]) for m in SCENE_METRICS])
    cells = rate_cells(long, "metric", "method", row_order=list(SCENE_METRICS),
                       column_order=list(METHODS))
    cells = cells[cells["metric"] != "Total"].reset_index(drop=True)
    cells["paper"] = [PAPER.get(m, float("nan")) if k == "best_of_k" else float("nan")
                      for k, m in zip(cells["metric"], cells["method"], strict=True)]
    return cells


PAIRED_METRICS = ("best_of_k", "best_of_k_pushed")


def against_discriminative(scenes: pd.DataFrame) -> dict[str, dict[str, dict[str, float]]]:
    """Each method's best-of-k success minus the discriminative baseline's over the same
    scenes (object and yaw), per protocol, paired; the yaws of one object are one cluster
    (graspwgan.reports.tables.paired_difference)."""
    return {m: {k: paired_difference(scenes, m, "discriminative", k, ["object_id", "scene"],
                                     cluster="object_id")
                for k in PAIRED_METRICS}
            for m in METHODS if m != "discriminative"}


def ycb_metrics(scenes: pd.DataFrame, timing: dict[str, float]) -> dict:
    """Flat metrics for `dvc metrics diff`."""
    out: dict = {"timing": {k: round(v, 6) for k, v in timing.items()}}
    for row in ycb_cells(scenes).itertuples(index=False):
        out.setdefault(row.method, {"scenes": int(row.trials)})[row.metric] = round(row.rate, 4)
    out["minus_discriminative"] = {
        m: {k: {key: v if key == "pairs" else round(float(v), 4) for key, v in d.items()}
            for k, d in per.items()}
        for m, per in against_discriminative(scenes).items()}
    return out


def _paired_markdown(scenes: pd.DataFrame, names: dict[str, str]) -> list[str]:
    """`against_discriminative` as a table: points, with their 95% interval."""
    rows = [f"| {names[m]} | " + " | ".join(
        f"{100 * d['diff']:+.1f} ({100 * d['low']:+.1f} to {100 * d['high']:+.1f})"
        for d in per.values()) + " |" for m, per in against_discriminative(scenes).items()]
    return ["## Against the discriminative baseline, paired", "",
            "Best-of-k success minus the discriminative baseline's, in points, over the same "
            "scenes (95% interval of the mean per-scene difference; the yaws of one object "
            "count as one cluster, not as independent scenes).", "",
            "| | " + " | ".join(names[k] for k in PAIRED_METRICS) + " |",
            "|---" * (len(PAIRED_METRICS) + 1) + "|", *rows, ""]


def ycb_markdown(trials: pd.DataFrame, scenes: pd.DataFrame, timing: dict[str, float],
                 cfg: EvaluateYcbConfig, title: str = "YCB", beside_paper: bool = True) -> str:
    """reports/ycb.md: best of k and top-1 beside the paper, per object, outcomes, timing
    (`title` and no paper row for a folder of one's own objects, reports/own/<name>.md)."""
    cells = ycb_cells(scenes)
    names = {**METHOD_NAMES, "best_of_k": f"best of {cfg.grasps}", "top1": "top-1",
             "best_of_k_pushed": f"best of {cfg.grasps}, 6 pushes",
             "top1_pushed": "top-1, 6 pushes"}
    per_object = scenes.pivot_table(index="object_id", columns="method",
                                    values=["best_of_k", "top1"], aggfunc="sum")
    per_object.columns = [f"{m} {k}" for k, m in per_object.columns]
    n_obj = scenes["object_id"].nunique()
    paper = [
        "## Beside the paper (best of 5)", "",
        "| | " + " | ".join(METHOD_NAMES[m] for m in METHODS) + " |",
        "|---" * (len(METHODS) + 1) + "|",
        "| Patzelt et al. 2019 | " + " | ".join(
            f"{100 * PAPER[m]:.2f}%" if m in PAPER else "–" for m in METHODS) + " |",
        "| this run | " + " | ".join(
            f"{100 * cells[(cells.metric == 'best_of_k') & (cells.method == m)].rate.iloc[0]:.1f}%"
            for m in METHODS) + " |", ""] if beside_paper else []
    return "\n".join([
        f"# {title} — best of {cfg.grasps}", "",
        f"{n_obj} test objects × {cfg.yaws_per_object} seeded yaws = "
        f"{len(scenes) // len(METHODS)} scenes per method; every proposed grasp simulated in "
        "MuJoCo. Cells: success rate (scenes/scenes; 95% Wilson interval). Rows without "
        "'pushes': protocol 1 (lift and hold, the firm judge); with: protocol 2 (the same "
        "grasps pushed along ±x, ±y, ±z in turn). Judge: docs/simulation.md.", "",
        markdown_grid(cells, "metric", "method", names), "",
        *_paired_markdown(scenes, names),
        *paper,
        f"## Per object (successful scenes of {cfg.yaws_per_object})", "",
        per_object.to_markdown(), "",
        "## Outcomes of all simulated grasps", "",
        reason_counts(trials, "method").rename(columns=METHOD_NAMES).to_markdown(), "",
        "## How firmly the successful grasps hold (medians)", "",
        firmness(trials, "method").rename(index=METHOD_NAMES).to_markdown(), "",
        f"## Time to produce {cfg.grasps} grasps for one object", "",
        f"Median over the {timing['objects']} test objects of each object's median of "
        f"{cfg.timing_repeats} runs; this machine's CPU, torch on one thread.", "",
        "| | GAN | sample-and-rank | GAN faster by |", "|---|---|---|---|",
        "| from the object (depth images ray cast) | "
        f"{1000 * timing['gan_s']:.1f} ms | {1000 * timing['sample_and_rank_s']:.1f} ms | "
        f"{timing['speedup']:.0f}× |",
        f"| given the depth images | {1000 * timing['gan_given_images_s']:.2f} ms | "
        f"{1000 * timing['sample_and_rank_given_images_s']:.1f} ms | "
        f"{timing['speedup_given_images']:.0f}× |", "",
        "GAN: one 32×32 depth image + the generator. Sample-and-rank: GPD candidates (point "
        "cloud from 4 depth views, normals, hand search, Shadow transform, table check) + the "
        "ranker on the 32×32 image; 'given the depth images' leaves out the ray casting a real "
        "sensor would do. Goal: GAN ≥ 20× faster.", "",
    ])
