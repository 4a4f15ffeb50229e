"""The YCB report's baselines, made while the GAN trains: sample-and-rank (fresh GPD
candidates ranked by the ranker) and the planner on the fitted superquadric, simulated in every
test scene. Stage baselines_ycb writes them; evaluate_ycb joins the GAN's trials to them
(graspwgan.reports.baselines says why the records are those of one call)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from graspwgan.baselines.fitted_planner import fitted_plans
from graspwgan.baselines.ranker import RankerNet, predict
from graspwgan.core.atomic import atomic_dir
from graspwgan.core.params import CameraConfig, EvaluateYcbConfig, GpdConfig, Params
from graspwgan.core.progress import track
from graspwgan.reports.baselines import (
    TRIALS,
    read_tables,
    stale_baselines,
    trials_with_lists,
)
from graspwgan.scene.depth import DepthRenderer
from graspwgan.scene.spec import MeshObject
from graspwgan.sim.engine import simulate_table
from graspwgan.ycb.candidates import candidates_at_yaw, object_rng

GPD_STREAM = 1  # object_rng stream of evaluation candidates (sample_ycb uses 0)
SCENES = "scenes.parquet"


@dataclass(frozen=True)
class YcbBaselines:
    """The YCB report's sample-and-rank and fitted-planner trials, and the scenes they are of
    (a scene where a method proposed nothing has no trial of it)."""

    trials: pd.DataFrame  # one row per proposed grasp, simulated
    scenes: pd.DataFrame  # object_id, scene, yaw, grasps (how many each method was asked for)
    source: str = "the baselines simulated here"  # the folder they were read from, for errors


def scene_yaws(object_ids: list[str], cfg: EvaluateYcbConfig) -> list[tuple[str, int, float]]:
    """(object, scene index, yaw) for every scene; yaws seeded per object."""
    return [(oid, k, float(y)) for oid in object_ids
            for k, y in enumerate(object_rng(cfg.seed, oid).uniform(-np.pi, np.pi,
                                                                    cfg.yaws_per_object))]


def scene_table(object_ids: list[str], cfg: EvaluateYcbConfig) -> pd.DataFrame:
    """`scene_yaws` as a table, with the number of grasps each method is asked for."""
    return pd.DataFrame([{"object_id": o, "scene": k, "yaw": y, "grasps": cfg.grasps}
                         for o, k, y in scene_yaws(object_ids, cfg)],
                        columns=["object_id", "scene", "yaw", "grasps"])


def ranked_top(ranker: RankerNet, obj: MeshObject, yaw: float, image: np.ndarray, n: int,
               cam: CameraConfig, gpd_cfg: GpdConfig, rng: np.random.Generator
               ) -> tuple[np.ndarray, np.ndarray]:
    """Sample-and-rank: the ranker's best `n` GPD candidates (grasps, P(success)), best first."""
    grasps, _, _ = candidates_at_yaw(obj, yaw, cam, gpd_cfg, rng)
    prob = predict(ranker, image, grasps)
    order = np.argsort(-prob, kind="stable")[:n]
    return grasps[order], prob[order]


def ycb_baseline_grasps(objects: Sequence[MeshObject], ranker: RankerNet, params: Params,
                        progress: bool = True) -> pd.DataFrame:
    """One row per grasp the baselines propose in each scene: fresh GPD candidates ranked by
    the ranker (its top `grasps`), and the planner's top `grasps` on the fitted superquadric."""
    cfg, cam = params.evaluate_ycb, params.camera
    by_id = {o.object_id: o for o in objects}
    renderer = DepthRenderer(cam)
    rows = []
    scenes = scene_yaws(list(by_id), cfg)
    for oid, k, yaw in track(scenes, "baseline grasps", total=len(scenes), enabled=progress):
        obj = by_id[oid]
        image = renderer.render_rotations(obj, np.array([yaw]))[0]
        disc, _ = ranked_top(ranker, obj, yaw, image, cfg.grasps, cam, params.gpd,
                             object_rng(cfg.seed, oid, GPD_STREAM + 100 * k))
        fitted, _ = fitted_plans(image, oid, obj.mass, obj.friction, cam, params.fitting,
                                 params.planner, cfg.grasps)
        for method, grasps in (("discriminative", disc), ("fitted_planner", fitted)):
            rows += [{"method": method, "object_id": oid, "scene": k, "yaw": yaw, "rank": r,
                      "grasp": g} for r, g in enumerate(grasps)]
    return pd.DataFrame(rows, columns=["method", "object_id", "scene", "yaw", "rank", "grasp"])


def ycb_baselines(objects: Sequence[MeshObject], ranker: RankerNet, params: Params,
                  progress: bool = True) -> YcbBaselines:
    """Simulate the YCB baselines' grasps in every scene (params sections: evaluate_ycb's seed,
    yaws_per_object and grasps, camera, gpd, fitting, planner, simulation, hand)."""
    proposed = ycb_baseline_grasps(objects, ranker, params, progress)
    trials = simulate_table(proposed, objects, params.simulation, params.hand, progress)
    return YcbBaselines(trials, scene_table([o.object_id for o in objects], params.evaluate_ycb))


def check_ycb_baselines(baselines: YcbBaselines, object_ids: list[str], cfg: EvaluateYcbConfig
                        ) -> None:
    """Refuse baselines made for other scenes, or asked for another number of grasps, than
    this evaluation's."""
    if not baselines.scenes.equals(scene_table(object_ids, cfg)):
        raise stale_baselines(baselines.source, "its scenes (test objects, yaws, grasps per "
                              "scene) are not this evaluation's", "baselines_ycb")


def save_ycb_baselines(baselines: YcbBaselines, folder: str | Path) -> None:
    """`folder`/trials.parquet and scenes.parquet, written as one output."""
    with atomic_dir(folder) as tmp:
        trials_with_lists(baselines.trials).to_parquet(tmp / TRIALS, index=False)
        baselines.scenes.to_parquet(tmp / SCENES, index=False)


def load_ycb_baselines(folder: str | Path) -> YcbBaselines:
    """What `save_ycb_baselines` wrote, with an error naming the stage that makes it."""
    trials, scenes = read_tables(folder, (TRIALS, SCENES), "baselines_ycb")
    return YcbBaselines(trials, scenes, str(folder))
