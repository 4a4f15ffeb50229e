"""Stage evaluate_ycb: best of 5 on the YCB test objects, GAN vs GPD + ranker (and the planner
on a fitted superquadric); timing."""

from pathlib import Path

import numpy as np
import typer

from graspwgan.atomic import write_parquet, write_text
from graspwgan.config import load_section
from graspwgan.datasets import load_split
from graspwgan.depth import CameraConfig
from graspwgan.gpd import GpdConfig
from graspwgan.hand import HandConfig
from graspwgan.planner import PlannerConfig
from graspwgan.progress import summary
from graspwgan.ranker import load_ranker
from graspwgan.report import write_json
from graspwgan.sampling import load_generator
from graspwgan.superquadric import FitConfig
from graspwgan.trial import SimulationConfig
from graspwgan.ycb_eval import (
    METHODS,
    EvaluateYcbConfig,
    evaluate_ycb,
    median_timing,
    time_methods,
    ycb_cells,
    ycb_markdown,
    ycb_metrics,
)

app = typer.Typer(add_completion=False)


@app.command()
def main(params: Path = Path("params.yaml"), model: Path = Path("models/ycb"),
         ranker_path: Path = Path("models/ranker.pt"), reports: Path = Path("reports")) -> None:
    cfg = load_section(params, "evaluate_ycb", EvaluateYcbConfig)
    cam = load_section(params, "camera", CameraConfig)
    gpd_cfg = load_section(params, "gpd", GpdConfig)
    sim_cfg = load_section(params, "simulation", SimulationConfig)
    hand_cfg = load_section(params, "hand", HandConfig)
    fit_cfg = load_section(params, "fitting", FitConfig)
    planner_cfg = load_section(params, "planner", PlannerConfig)
    generator, _ = load_generator(model)
    ranker = load_ranker(ranker_path)
    objects = load_split("ycb", "test")
    if not objects:
        raise typer.BadParameter("the YCB objects table has no test objects")
    trials, scenes = evaluate_ycb(objects, generator, ranker, cfg, cam, gpd_cfg, fit_cfg,
                                  planner_cfg, sim_cfg, hand_cfg)
    timing = median_timing([time_methods(o, generator, ranker, cfg, cam, gpd_cfg)
                            for o in objects])
    trials = trials.assign(grasp=trials["grasp"].map(lambda g: np.asarray(g).tolist()))
    write_parquet(trials, "data/evaluation/ycb_trials.parquet")
    write_parquet(scenes, "data/evaluation/ycb_scenes.parquet")
    write_text(ycb_cells(scenes).to_csv(index=False), reports / "ycb.csv")
    write_text(ycb_markdown(trials, scenes, timing, cfg), reports / "ycb.md")
    metrics = ycb_metrics(scenes, timing)
    write_json(metrics, reports / "metrics" / "ycb.json")
    rates = ", ".join(f"{m} best-of-{cfg.grasps} {100 * metrics[m]['best_of_k']:.1f}% "
                      f"top-1 {100 * metrics[m]['top1']:.1f}%" for m in METHODS)
    summary(f"evaluate_ycb: {len(objects)} objects × {cfg.yaws_per_object} yaws: {rates}; GAN "
            f"{timing['speedup']:.0f}× faster → {reports / 'ycb.md'}")


if __name__ == "__main__":
    app()
