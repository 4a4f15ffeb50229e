"""Stage evaluate_primitives: Table 1 (planner, planner on fitted shape, GAN) in simulation."""

from pathlib import Path

import numpy as np
import typer

from graspwgan.atomic import write_parquet, write_text
from graspwgan.config import load_section
from graspwgan.datasets import load_split
from graspwgan.depth import CameraConfig
from graspwgan.hand import HandConfig
from graspwgan.planner import PlannerConfig
from graspwgan.progress import summary
from graspwgan.report import write_json
from graspwgan.sampling import load_generator
from graspwgan.superquadric import FitConfig
from graspwgan.table1 import (
    EvaluateConfig,
    evaluate_primitives,
    table1_cells,
    table1_markdown,
    table1_metrics,
)
from graspwgan.trial import SimulationConfig

app = typer.Typer(add_completion=False)


@app.command()
def main(params: Path = Path("params.yaml"), model: Path = Path("models/primitives"),
         reports: Path = Path("reports")) -> None:
    cfg = load_section(params, "evaluate", EvaluateConfig)
    cam = load_section(params, "camera", CameraConfig)
    fit_cfg = load_section(params, "fitting", FitConfig)
    planner_cfg = load_section(params, "planner", PlannerConfig)
    sim_cfg = load_section(params, "simulation", SimulationConfig)
    hand_cfg = load_section(params, "hand", HandConfig)
    generator, _ = load_generator(model)
    objects = load_split("primitives", "test")
    records, div = evaluate_primitives(objects, generator, cfg, cam, fit_cfg, planner_cfg,
                                       sim_cfg, hand_cfg)
    trials = records.assign(grasp=records["grasp"].map(lambda g: np.asarray(g).tolist()))
    write_parquet(trials, "data/evaluation/primitives_trials.parquet")
    cells = table1_cells(records)
    write_text(cells.to_csv(index=False), reports / "table1.csv")
    write_text(table1_markdown(records, div), reports / "table1.md")
    metrics = table1_metrics(records, div)
    write_json(metrics, reports / "metrics" / "primitives.json")
    rates = ", ".join(f"{m} {100 * metrics[m]['total']:.1f}%" for m in
                      ("baseline", "baseline_fitting", "gan"))
    summary(f"evaluate_primitives: {len(objects)} objects × 3 methods: {rates} "
            f"→ {reports / 'table1.md'}")


if __name__ == "__main__":
    app()
