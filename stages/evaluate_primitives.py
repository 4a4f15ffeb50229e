"""Stage evaluate_primitives: Table 1 (planner, planner on fitted shape, GAN and its ranked
picks) in simulation; the baselines' trials come from stage baselines_primitives."""

from pathlib import Path

import numpy as np
import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.atomic import write_json, write_parquet, write_text
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.gan.holding import attach_hold_head
from graspwgan.gan.sampling import load_critic, load_generator
from graspwgan.objects.datasets import load_split
from graspwgan.reports.baselines import load_primitive_baselines
from graspwgan.reports.table1 import (
    evaluate_primitives,
    present_methods,
    table1_cells,
    table1_markdown,
    table1_metrics,
)
from graspwgan.sim.engine import trial_engine

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), model: Path = Path("models/primitives"),
         success: Path = Path("models/success/primitives.pt"),
         hold: Path = Path("models/success/hold.pt"),
         baselines: Path = Path("data/evaluation/baselines_primitives"),
         reports: Path = Path("reports")) -> None:
    p = Params.load(params)
    generator = attach_hold_head(load_generator(model, sampling=p.sampling)[0], hold,
                                 p.sampling.hold_weight)
    made = load_primitive_baselines(baselines)
    objects = load_split("primitives", "test")
    with trial_engine(p.engine):
        records, div = evaluate_primitives(objects, generator, p, critic=load_critic(model),
                                           success=load_ranker(success), baselines=made)
    trials = records.assign(grasp=records["grasp"].map(lambda g: np.asarray(g).tolist()))
    write_parquet(trials, "data/evaluation/primitives_trials.parquet")
    cells = table1_cells(records)
    write_text(cells.to_csv(index=False), reports / "table1.csv")
    write_text(table1_markdown(records, div), reports / "table1.md")
    metrics = table1_metrics(records, div)
    write_json(metrics, reports / "metrics" / "primitives.json")
    methods = present_methods(records)
    rates = ", ".join(f"{m} {100 * metrics[m]['total']:.1f}%" for m in methods)
    cov = metrics.get("coverage", {})
    n = p.evaluate_primitives.diversity_samples
    covered = f"; GAN coverage@{n} {100 * cov[f'coverage_at_{n}']:.1f}%" if cov else ""
    summary(f"evaluate_primitives: {len(objects)} objects × {len(methods)} methods: {rates}"
            f"{covered} → {reports / 'table1.md'}")


if __name__ == "__main__":
    run_app(app)
