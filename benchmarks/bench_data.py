"""Figures of the primitives data path (issue 2).

Prints: depth images per second per core (32x32); wall time of prep + label + augment for the
default profile and at paper scale (6608 objects x 2 grasps x 16 rotations); bytes per shard
row. Label here is the planner alone (no simulation filter), the part the data path owns.

    python benchmarks/bench_data.py [--paper/--no-paper]
"""

from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np
import typer

from graspwgan.core.config import load_section
from graspwgan.core.params import (
    AugmentConfig,
    CameraConfig,
    PlannerConfig,
    PrimitivesConfig,
)
from graspwgan.data.augment import augment_objects, rotation_angles
from graspwgan.data.labels import keep_top_k, planner_labels
from graspwgan.data.shards import write_shards
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from graspwgan.scene.depth import DepthRenderer

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"


def depth_rate(cam: CameraConfig, objects: list, n_yaws: int = 16) -> float:
    renderer = DepthRenderer(cam)
    yaws = rotation_angles(n_yaws)
    start = time.perf_counter()
    for obj in objects:
        renderer.render_rotations(obj, yaws)
    return len(objects) * n_yaws / (time.perf_counter() - start)


def data_path(prim: PrimitivesConfig, aug: AugmentConfig, top_k: int) -> dict[str, float]:
    cam = load_section(PARAMS, "camera", CameraConfig)
    planner = load_section(PARAMS, "planner", PlannerConfig)
    times = {}
    t0 = time.perf_counter()
    table = sample_primitives(prim)
    times["prep_s"] = time.perf_counter() - t0
    train = objects_from_table(table[table.split == "train"])
    t0 = time.perf_counter()
    labels = keep_top_k(planner_labels(train, planner, progress=False), top_k)
    times["label_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    rows = augment_objects(train, labels, cam, aug, "primitives", progress=False)
    with tempfile.TemporaryDirectory() as tmp:
        paths = write_shards(rows, Path(tmp) / "shards", aug.rows_per_shard)
        size = sum(p.stat().st_size for p in paths)
    times["augment_s"] = time.perf_counter() - t0
    times["rows"] = len(rows)
    times["bytes_per_row"] = size / len(rows)
    times["total_s"] = times["prep_s"] + times["label_s"] + times["augment_s"]
    return times


def main(paper: bool = True) -> None:
    prim = load_section(PARAMS, "prep_primitives", PrimitivesConfig)
    aug = load_section(PARAMS, "augment.primitives", AugmentConfig)
    top_k = 2  # the paper's top 2 per object
    cam = load_section(PARAMS, "camera", CameraConfig)
    objs = objects_from_table(sample_primitives(dataclasses.replace(prim, n_train=300)))[:300]
    print(f"depth images/s/core (32x32, 16 yaws per compiled scene): {depth_rate(cam, objs):,.0f}")
    profiles = [("default", prim, aug)]
    if paper:
        profiles.append(("paper", dataclasses.replace(prim, n_train=6608, n_test_per_shape=1000),
                         dataclasses.replace(aug, rotations=16)))
    for name, p, a in profiles:
        t = data_path(p, a, top_k)
        print(f"{name}: prep {t['prep_s']:.1f}s + label {t['label_s']:.1f}s + augment "
              f"{t['augment_s']:.1f}s = {t['total_s']:.1f}s for {t['rows']:,} rows; "
              f"{t['bytes_per_row']:,.0f} bytes/row (zstd)")
    print(f"numpy {np.__version__}; single process")


if __name__ == "__main__":
    typer.run(main)
