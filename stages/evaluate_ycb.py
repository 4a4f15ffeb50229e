"""Stage evaluate_ycb: best of 5 on the YCB test objects, GAN vs GPD + ranker (and the planner
on a fitted superquadric, their trials from stage baselines_ycb); timing."""

from pathlib import Path

import numpy as np
import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.atomic import write_json, write_parquet, write_text
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.objects.datasets import load_split
from graspwgan.reports.ycb import (
    METHODS,
    evaluate_ycb,
    load_ycb_gan,
    median_timing,
    time_methods,
    ycb_cells,
    ycb_markdown,
    ycb_metrics,
)
from graspwgan.reports.ycb_baselines import load_ycb_baselines
from graspwgan.sim.engine import trial_engine

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), model: Path = Path("models/ycb"),
         ranker_path: Path = Path("models/ranker.pt"),
         baselines: Path = Path("data/evaluation/baselines_ycb"),
         reports: Path = Path("reports")) -> None:
    p = Params.load(params)
    cfg = p.evaluate_ycb
    gan = load_ycb_gan(model, p)
    ranker = load_ranker(ranker_path)
    made = load_ycb_baselines(baselines)
    objects = load_split("ycb", "test")
    with trial_engine(p.engine):
        trials, scenes = evaluate_ycb(objects, gan, ranker, p, baselines=made)
    timing = median_timing([time_methods(o, gan.generator, ranker, cfg, p.camera, p.gpd)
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
    run_app(app)
