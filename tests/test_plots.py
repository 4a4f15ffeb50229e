"""The plots stage's figures: what they count, and that each is a PNG (the stage itself runs
in the end-to-end test on the tiny profile)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from graspwgan.plots.gallery import best_grasps
from graspwgan.plots.outcomes import (
    failure_reasons,
    reason_table,
    success_by_width,
    type_confusion,
)
from graspwgan.plots.training import read_curves, training_curves

NAMES = {"baseline": "Baseline", "gan": "GAN"}
PNG = b"\x89PNG\r\n\x1a\n"


def _records() -> pd.DataFrame:
    rows = []
    for k in range(12):
        for method, gtype in (("baseline", "power"), ("gan", "two_finger_precision")):
            ok = k % 3 != 0 if method == "baseline" else k % 2 == 0
            rows.append({"object_id": f"o{k}", "method": method, "grasp_type": gtype,
                         "success": ok, "disturb_success": ok and k % 4 != 0,
                         "reason": None if ok else ("slipped" if k % 2 else "not_lifted")})
    return pd.DataFrame(rows)


def _objects() -> pd.DataFrame:
    return pd.DataFrame({"object_id": [f"o{k}" for k in range(12)],
                         "size_x": np.linspace(0.03, 0.09, 12), "size_y": np.full(12, 0.08)})


def test_reason_table_splits_firm_grasps_the_pushes_break_from_failures():
    table = reason_table(_records(), NAMES)
    base = table.loc["baseline"]
    assert base.sum() == 12 and base["not_lifted"] + base["slipped"] == 4  # k = 0, 3, 6, 9
    assert base["pushed out"] == 2 and base["success"] == 6  # k = 4, 8 held but pushed out
    assert list(table.index) == ["baseline", "gan"] and table.columns[0] == "success"


def test_best_grasp_is_the_first_success_in_the_first_scene_else_the_first_grasp():
    trials = pd.DataFrame({
        "method": ["gan"] * 5 + ["discriminative"],
        "object_id": ["a", "a", "a", "b", "b", "b"], "scene": [0, 0, 1, 0, 0, 0],
        "rank": [0, 1, 0, 1, 0, 0], "success": [False, True, True, False, False, True],
        "yaw": 0.0, "grasp": [np.zeros(11)] * 6})
    best = best_grasps(trials).set_index("object_id")
    assert best.loc["a", "rank"] == 1 and best.loc["a", "scene"] == 0
    assert best.loc["b", "rank"] == 0 and not best.loc["b", "success"]


def test_each_figure_is_a_png(tmp_path: Path):
    metrics = tmp_path / "metrics" / "train"
    metrics.mkdir(parents=True)
    for name in ("critic_loss", "wasserstein", "extra_metric"):
        pd.DataFrame({"step": range(5), name: np.arange(5.0)}).to_csv(
            metrics / f"{name}.tsv", sep="\t", index=False)
    assert list(read_curves(tmp_path / "metrics")) == ["wasserstein", "critic_loss",
                                                        "extra_metric"]
    paths = [training_curves(tmp_path / "metrics", tmp_path / "t.png", "train"),
             success_by_width(_records(), _objects(), NAMES, tmp_path / "w.png", "T"),
             failure_reasons(_records(), NAMES, tmp_path / "f.png", "T"),
             type_confusion(_records(), tmp_path / "c.png")]
    for p in paths:
        assert p.read_bytes()[:8] == PNG and p.stat().st_size > 5000


@pytest.mark.parametrize("ok", [True, False])
def test_success_by_width_draws_bins_that_all_succeed_or_all_fail(tmp_path, ok):
    """At a rate of 1 (or 0) the Wilson interval's end differs from the rate by rounding
    only; the error bars must still be drawn (the paper-scale run's 3,000 objects hit it)."""
    records = _records().assign(success=ok, disturb_success=ok)
    path = success_by_width(records, _objects(), NAMES, tmp_path / "w.png", "T")
    assert path.read_bytes()[:8] == PNG
