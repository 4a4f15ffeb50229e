"""Stage label_ycb: the ranker's top candidates per YCB training object among those that
sample_ycb simulated, plus plan_ycb's lifting grasps (`label_ycb.planned_top_k`)."""

from pathlib import Path

import typer

from graspwgan.core.atomic import write_json, write_parquet
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.ycb.labels import ycb_labels

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), out: Path = Path("data/labels/ycb.parquet"),
         metrics_out: Path = Path("reports/metrics/labels_ycb.json")) -> None:
    labels, stats = ycb_labels(Params.load(params).label_ycb)
    write_parquet(labels, out)
    write_json(stats, metrics_out)
    summary(f"label_ycb: {len(labels)} grasps for {labels.object_id.nunique()} objects → {out}")


if __name__ == "__main__":
    run_app(app)
