"""Best of 5 on the YCB scenes of evaluate_ycb for other grasp sources (the ablations of
docs/ycb.md): any trained generator, or the planner on a superquadric fitted to each scene's
depth image. Same scenes and seeds as the stage; run after `dvc repro evaluate_ycb`.

    python benchmarks/ycb_methods.py --generator models/primitives [--split test]
    python benchmarks/ycb_methods.py --fitted-planner
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import pandas as pd
import typer

from graspwgan.baselines.fitted_planner import fitted_plans
from graspwgan.core.config import load_section
from graspwgan.core.params import (
    CameraConfig,
    EvaluateYcbConfig,
    FitConfig,
    HandConfig,
    PlannerConfig,
    SamplingConfig,
    SimulationConfig,
)
from graspwgan.objects.datasets import load_split
from graspwgan.reports.ycb import gan_top, scene_outcomes, scene_yaws
from graspwgan.scene.depth import DepthRenderer
from graspwgan.sim.engine import simulate_table
from graspwgan.ycb.candidates import object_rng

PARAMS = Path("params.yaml")


def main(generator: Annotated[Path | None, typer.Option(help="a model dir, e.g. models/ycb")]
         = None, fitted_planner: bool = False, split: str = "test") -> None:
    if (generator is None) == (not fitted_planner):
        raise typer.BadParameter("give exactly one of --generator DIR and --fitted-planner")
    cfg = load_section(PARAMS, "evaluate_ycb", EvaluateYcbConfig)
    cam = load_section(PARAMS, "camera", CameraConfig)
    objects = load_split("ycb", split)
    by_id = {o.object_id: o for o in objects}
    renderer, rows = DepthRenderer(cam), []
    if generator is not None:
        from graspwgan.gan.sampling import load_generator

        sampling = load_section(PARAMS, "sampling", SamplingConfig)
        gen, _ = load_generator(generator, sampling=sampling)
    fit_cfg = load_section(PARAMS, "fitting", FitConfig)
    planner_cfg = load_section(PARAMS, "planner", PlannerConfig)
    for oid, k, yaw in scene_yaws(list(by_id), cfg):
        image = renderer.render_rotations(by_id[oid], np.array([yaw]))[0]
        if generator is not None:
            grasps = gan_top(gen, image, cfg.grasps,
                             int(object_rng(cfg.seed, oid, k + 2).integers(2**31)))
        else:
            o = by_id[oid]
            grasps, _ = fitted_plans(image, oid, o.mass, o.friction, cam, fit_cfg, planner_cfg,
                                     cfg.grasps)
        rows += [{"method": "gan", "object_id": oid, "scene": k, "yaw": yaw, "rank": r,
                  "grasp": g} for r, g in enumerate(grasps)]
    trials = simulate_table(pd.DataFrame(rows), objects,
                            load_section(PARAMS, "simulation", SimulationConfig),
                            load_section(PARAMS, "hand", HandConfig), progress=True)
    scenes = scene_outcomes(trials, list(by_id), cfg)
    scenes = scenes[scenes["method"] == "gan"]
    name = str(generator) if generator is not None else "fitted planner"
    print(scenes.groupby("object_id")[["best_of_k", "top1"]].sum().to_string())
    print(trials["reason"].value_counts().to_string())
    print(f"{name} on {len(by_id)} {split} objects: best of {cfg.grasps} "
          f"{100 * scenes.best_of_k.mean():.1f}% ({int(scenes.best_of_k.sum())}/{len(scenes)}), "
          f"top-1 {100 * scenes.top1.mean():.1f}%")


if __name__ == "__main__":
    typer.run(main)
