"""Stage label@<dataset>: ranked grasp labels for the training objects."""

from pathlib import Path

import typer

from graspwgan.atomic import read_parquet, write_parquet
from graspwgan.config import load_section
from graspwgan.labels import LabelConfig, keep_top_k, planner_labels
from graspwgan.primitives import objects_from_table
from graspwgan.progress import summary

app = typer.Typer(add_completion=False)


@app.command()
def main(dataset: str = "primitives", params: Path = Path("params.yaml")) -> None:
    from graspwgan.planner import PlannerConfig

    cfg = load_section(params, f"label.{dataset}", LabelConfig)
    planner_cfg = load_section(params, "planner", PlannerConfig)
    objects = read_parquet(f"data/{dataset}/objects.parquet", f"{dataset} objects table")
    train = objects_from_table(objects[objects["split"] == "train"])
    labels = keep_top_k(planner_labels(train, planner_cfg), cfg.top_k)
    out = Path(f"data/labels/{dataset}.parquet")
    write_parquet(labels, out)
    summary(f"label@{dataset}: {len(labels)} grasps for {labels.object_id.nunique()} "
            f"objects → {out}")


if __name__ == "__main__":
    app()
