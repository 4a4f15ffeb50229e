"""Stage label@<dataset>: ranked grasp labels for the training objects.

primitives: the planner's candidates (optionally filtered by simulation); ycb: the ranker's top
candidates among those sample_ycb simulated, plus plan_ycb's lifting grasps
(`graspwgan.ycb_labels`).
"""

from pathlib import Path

import typer

from graspwgan.atomic import write_parquet
from graspwgan.config import load_section
from graspwgan.labels import LabelConfig, primitive_labels
from graspwgan.progress import summary
from graspwgan.report import write_json
from graspwgan.ycb_labels import YcbLabelConfig, ycb_labels

app = typer.Typer(add_completion=False)


@app.command()
def main(dataset: str = "primitives", params: Path = Path("params.yaml")) -> None:
    if dataset == "primitives":
        labels, stats = primitive_labels(load_section(params, "label.primitives", LabelConfig),
                                         params)
    elif dataset == "ycb":
        labels, stats = ycb_labels(load_section(params, "label.ycb", YcbLabelConfig))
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
