"""Stage label_primitives: the planner's best grasps per training primitive, kept only if they
lift the object in simulation (`label_primitives.sim_filter`), and the filter's statistics."""

from pathlib import Path

import typer

from graspwgan.core.atomic import write_json, write_parquet
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.data.labels import primitive_labels
from graspwgan.objects.datasets import load_split
from graspwgan.sim.engine import trial_engine

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"),
         out: Path = Path("data/labels/primitives.parquet"),
         metrics_out: Path = Path("reports/metrics/labels_primitives.json")) -> None:
    p = Params.load(params)
    with trial_engine(p.engine):
        labels, stats = primitive_labels(load_split("primitives", "train"), p)
    write_parquet(labels, out)
    write_json(stats, metrics_out)
    summary(f"label_primitives: {len(labels)} grasps for {labels.object_id.nunique()} objects; "
            f"{stats.get('objects_without_grasp', 0)} objects without a grasp → {out}")


if __name__ == "__main__":
    run_app(app)
