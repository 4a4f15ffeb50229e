"""Figures of the YCB path (issue 6): prep time per object, GPD sampling time per object.

Prints: seconds per object for prep_ycb (clean + CoACD + rest pose; with a cold and a warm
decomposition cache), seconds to produce 5 grasps for one object by the sampling part of
sample-and-rank (GPD candidates, Shadow transform, table check), and, when the pipeline's
models exist (models/ycb/generator.pt, models/ranker.pt), the time to produce 5 grasps for each
YCB test object: GAN vs sample-and-rank (`graspwgan.reports.ycb.time_methods`; goal GAN >= 20x).

    python benchmarks/bench_ycb.py [--objects 4] [--names 025_mug,011_banana] [--prep/--no-prep]
"""

from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np
import typer

from graspwgan.baselines.gpd import shadow_candidates
from graspwgan.core.config import load_section
from graspwgan.core.params import CameraConfig, GpdConfig, PrepYcbConfig
from graspwgan.objects.ycb import objects_from_table, prep_ycb

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"


def main(objects: int = 4, names: str = "", prep: bool = True) -> None:
    cam = load_section(PARAMS, "camera", CameraConfig)
    gpd = load_section(PARAMS, "gpd", GpdConfig)
    if prep:
        bench_prep_and_gpd(objects, names, cam, gpd)
    bench_gan_vs_sample_and_rank(cam, gpd)


def bench_gan_vs_sample_and_rank(cam: CameraConfig, gpd: GpdConfig) -> None:
    """5 grasps per test object from the pipeline's own models and objects, both methods."""
    import pandas as pd

    from graspwgan.baselines.ranker import load_ranker
    from graspwgan.core.params import EvaluateYcbConfig
    from graspwgan.gan.sampling import load_generator
    from graspwgan.reports.ycb import time_methods

    root = PARAMS.parent
    needed = [root / "models/ycb/generator.pt", root / "models/ranker.pt",
              root / "data/ycb/objects.parquet"]
    if not all(p.is_file() for p in needed):
        print("GAN vs sample-and-rank: skipped (run `dvc repro evaluate_ycb` first)")
        return
    cfg = load_section(PARAMS, "evaluate_ycb", EvaluateYcbConfig)
    generator, _ = load_generator(needed[0])
    ranker = load_ranker(needed[1])
    table = pd.read_parquet(needed[2])
    for obj in objects_from_table(table[table["split"] == "test"], root / "data/ycb/meshes"):
        t = time_methods(obj, generator, ranker, cfg, cam, gpd)
        print(f"5 grasps {obj.object_id}: GAN {1000 * t['gan_s']:.1f} ms, sample-and-rank "
              f"{1000 * t['sample_and_rank_s']:.0f} ms ({t['speedup']:.0f}x); given the depth "
              f"images: {1000 * t['gan_given_images_s']:.2f} ms vs "
              f"{1000 * t['sample_and_rank_given_images_s']:.0f} ms "
              f"({t['speedup_given_images']:.0f}x)")


def bench_prep_and_gpd(objects: int, names: str, cam: CameraConfig, gpd: GpdConfig) -> None:
    """prep_ycb per object (cold and warm decomposition cache) and GPD sampling time."""
    cfg = load_section(PARAMS, "prep_ycb", PrepYcbConfig)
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
