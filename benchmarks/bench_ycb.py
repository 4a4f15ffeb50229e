"""Figures of the YCB path (issue 6): prep time per object, GPD sampling time per object.

Prints: seconds per object for prep_ycb (clean + CoACD + rest pose; with a cold and a warm
decomposition cache), and seconds to produce 5 grasps for one object by the sampling part of
sample-and-rank (GPD candidates, Shadow transform, table check; the ranker is timed once it
exists).

    python benchmarks/bench_ycb.py [--objects 4] [--names 025_mug,011_banana]
"""

from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np
import typer

from graspwgan.config import load_section
from graspwgan.depth import CameraConfig
from graspwgan.gpd import GpdConfig, shadow_candidates
from graspwgan.ycb import PrepYcbConfig, objects_from_table, prep_ycb

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"


def main(objects: int = 4, names: str = "") -> None:
    cfg = load_section(PARAMS, "prep_ycb", PrepYcbConfig)
    cam = load_section(PARAMS, "camera", CameraConfig)
    gpd = load_section(PARAMS, "gpd", GpdConfig)
    with tempfile.TemporaryDirectory() as tmp:
        cfg = dataclasses.replace(cfg, max_objects=objects, cache_dir=f"{tmp}/cache",
                                  names=tuple(n for n in names.split(",") if n))
        for label in ("cold cache", "warm cache"):
            start = time.perf_counter()
            df, _ = prep_ycb(cfg, Path(tmp) / "meshes", progress=False)
            per = (time.perf_counter() - start) / max(1, len(df))
            print(f"prep_ycb ({label}): {per:.2f} s/object over {len(df)} objects")
        shadow_candidates(objects_from_table(df, Path(tmp) / "meshes")[0], cam, gpd,
                          np.random.default_rng(0))  # fills the grip-profile and hand caches
        for obj in objects_from_table(df, Path(tmp) / "meshes"):
            start = time.perf_counter()
            cands, grasps = shadow_candidates(obj, cam, gpd, np.random.default_rng(0))
            grasps = grasps[:5]
            sec = time.perf_counter() - start
            print(f"gpd 5 grasps {obj.object_id}: {sec:.2f} s ({len(cands)} candidates, "
                  f"{len(grasps)} kept)")


if __name__ == "__main__":
    typer.run(main)
