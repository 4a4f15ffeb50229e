"""Stage label@<dataset>: ranked grasp labels for the training objects.

primitives: the planner's candidates (optionally filtered by simulation); ycb: the ranker's top
candidates among those sample_ycb simulated (`graspwgan.ycb_labels`).
"""

from pathlib import Path

import pandas as pd
import typer

from graspwgan.atomic import read_parquet, write_parquet
from graspwgan.config import load_section
from graspwgan.labels import LabelConfig
from graspwgan.progress import summary
from graspwgan.report import write_json

app = typer.Typer(add_completion=False)


def primitive_labels(cfg: LabelConfig, params: Path) -> tuple[pd.DataFrame, dict]:
    from graspwgan.hand import HandConfig
    from graspwgan.labels import filter_by_simulation, filter_stats, keep_top_k, planner_labels
    from graspwgan.planner import PlannerConfig
    from graspwgan.primitives import objects_from_table
    from graspwgan.trial import SimulationConfig

    planner_cfg = load_section(params, "planner", PlannerConfig)
    sim_cfg = load_section(params, "simulation", SimulationConfig)
    hand_cfg = load_section(params, "hand", HandConfig)
    objects = read_parquet("data/primitives/objects.parquet", "primitives objects table")
    train = objects_from_table(objects[objects["split"] == "train"])
    candidates = planner_labels(train, planner_cfg)
    stats: dict = {"sim_filter": cfg.sim_filter, "objects": len(train)}
    if not cfg.sim_filter:
        return keep_top_k(candidates, cfg.top_k), stats
    labels, trials = filter_by_simulation(train, candidates, cfg.top_k, sim_cfg, hand_cfg)
    stats.update(filter_stats(trials, labels, len(train)))
    return labels, stats


def ycb_labels(cfg: LabelConfig) -> tuple[pd.DataFrame, dict]:
    from graspwgan.ranker import load_ranker
    from graspwgan.ycb_candidates import read_images
    from graspwgan.ycb_labels import ranker_labels

    candidates = read_parquet("data/ycb/candidates.parquet", "YCB candidates")
    return ranker_labels(load_ranker("models/ranker.pt"), candidates,
                         read_images("data/ycb/images.npz"), cfg)


@app.command()
def main(dataset: str = "primitives", params: Path = Path("params.yaml")) -> None:
    cfg = load_section(params, f"label.{dataset}", LabelConfig)
    if dataset == "primitives":
        labels, stats = primitive_labels(cfg, params)
    elif dataset == "ycb":
        labels, stats = ycb_labels(cfg)
    else:
        raise typer.BadParameter(f"unknown dataset {dataset!r} (primitives or ycb)")
    out = Path(f"data/labels/{dataset}.parquet")
    write_parquet(labels, out)
    write_json(stats, f"reports/metrics/labels_{dataset}.json")
    passed = (f"; {stats['objects_without_grasp']} objects without a grasp"
              if "objects_without_grasp" in stats else "")
    summary(f"label@{dataset}: {len(labels)} grasps for {labels.object_id.nunique()} "
            f"objects{passed} → {out}")


if __name__ == "__main__":
    app()
