"""Every figure of the plots stage, from the evaluation outputs and the training logs."""

from __future__ import annotations

from pathlib import Path

from graspwgan.core.atomic import read_parquet
from graspwgan.core.params import Params
from graspwgan.objects.datasets import load_split
from graspwgan.plots.gallery import ycb_gallery
from graspwgan.plots.outcomes import failure_reasons, success_by_width, type_confusion
from graspwgan.plots.training import training_curves
from graspwgan.reports.table1 import METHOD_NAMES as PRIMITIVE_METHODS
from graspwgan.reports.ycb import METHOD_NAMES as YCB_METHODS

TRAINED = ("primitives", "ycb")


def all_figures(params: Params, data: Path, reports: Path, out: Path,
                progress: bool = True) -> list[Path]:
    """Draw every figure into `out`; the written paths. Reads data/evaluation/*_trials.parquet,
    the objects tables and reports/train/<dataset>/plots/metrics."""
    evaluation = data / "evaluation"
    prim = read_parquet(evaluation / "primitives_trials.parquet", "Table 1 trials")
    prim_objects = read_parquet(data / "primitives" / "objects.parquet", "primitives objects")
    ycb = read_parquet(evaluation / "ycb_trials.parquet", "YCB trials")
    ycb_objects = read_parquet(data / "ycb" / "objects.parquet", "YCB objects")
    ycb_name = "YCB, every proposed grasp"
    return [
        *(training_curves(reports / "train" / d / "plots" / "metrics", out / f"training_{d}.png",
                          f"train@{d}") for d in TRAINED),
        success_by_width(prim, prim_objects, PRIMITIVE_METHODS,
                         out / "table1_success_by_width.png", "Table 1"),
        success_by_width(ycb, ycb_objects, YCB_METHODS, out / "ycb_success_by_width.png",
                         ycb_name),
        failure_reasons(prim, PRIMITIVE_METHODS, out / "table1_outcomes.png", "Table 1"),
        failure_reasons(ycb, YCB_METHODS, out / "ycb_outcomes.png", ycb_name),
        type_confusion(prim, out / "table1_type_confusion.png"),
        ycb_gallery(load_split("ycb", "test", data), ycb, params.hand, params.simulation,
                    out / "ycb_gallery.png", progress),
    ]
