"""Stage label@<dataset>: ranked grasp labels for the training objects."""

from pathlib import Path

import typer

from graspwgan.atomic import read_parquet, write_parquet
from graspwgan.config import load_section
from graspwgan.hand import HandConfig
from graspwgan.labels import (
    LabelConfig,
    filter_by_simulation,
    filter_stats,
    keep_top_k,
    planner_labels,
)
from graspwgan.planner import PlannerConfig
from graspwgan.primitives import objects_from_table
from graspwgan.progress import summary
from graspwgan.report import write_json
from graspwgan.trial import SimulationConfig

app = typer.Typer(add_completion=False)


@app.command()
def main(dataset: str = "primitives", params: Path = Path("params.yaml")) -> None:
    cfg = load_section(params, f"label.{dataset}", LabelConfig)
    planner_cfg = load_section(params, "planner", PlannerConfig)
    sim_cfg = load_section(params, "simulation", SimulationConfig)
    hand_cfg = load_section(params, "hand", HandConfig)
    objects = read_parquet(f"data/{dataset}/objects.parquet", f"{dataset} objects table")
    train = objects_from_table(objects[objects["split"] == "train"])
    candidates = planner_labels(train, planner_cfg)
    stats: dict = {"sim_filter": cfg.sim_filter, "objects": len(train)}
    if cfg.sim_filter:
        labels, trials = filter_by_simulation(train, candidates, cfg.top_k, sim_cfg, hand_cfg)
        stats.update(filter_stats(trials, labels, len(train)))
    else:
        labels = keep_top_k(candidates, cfg.top_k)
    out = Path(f"data/labels/{dataset}.parquet")
    write_parquet(labels, out)
    write_json(stats, f"reports/metrics/labels_{dataset}.json")
    passed = (f"; simulated {stats['simulated']} candidates, {stats['passed']} lifted, "
              f"{stats['objects_without_grasp']} objects without a grasp"
              if cfg.sim_filter else "")
    summary(f"label@{dataset}: {len(labels)} grasps for {labels.object_id.nunique()} "
            f"objects{passed} → {out}")


if __name__ == "__main__":
    app()
