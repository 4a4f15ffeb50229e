"""prep_ycb on 1 and 2 worker processes, side by side in one run, each from an empty cache:
wall time of the whole prep (decomposition, rest pose, mesh export) and whether the two
objects tables and part files are identical.

    python benchmarks/bench_prep.py [--objects 16] [--params params.yaml]
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

import pandas as pd

from graspwgan.core.config import load_section
from graspwgan.core.params import PrepYcbConfig
from graspwgan.objects.ycb import list_sources, prep_ycb


def timed_prep(cfg: PrepYcbConfig, root: Path, workers: int) -> tuple[pd.DataFrame, float, list]:
    wcfg = dataclasses.replace(cfg, workers=workers, cache_dir=str(root / f"cache{workers}"))
    t0 = time.perf_counter()
    df, _ = prep_ycb(wcfg, root / f"meshes{workers}", progress=False)
    seconds = time.perf_counter() - t0
    parts = [(root / f"meshes{workers}" / p).read_bytes() for row in df.parts for p in row]
    return df, seconds, parts


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--params", default="params.yaml")
    ap.add_argument("--objects", type=int, default=16, help="YCB meshes (seeded order)")
    args = ap.parse_args()
    cfg = load_section(args.params, "prep_ycb", PrepYcbConfig)
    cfg = dataclasses.replace(cfg, max_objects=args.objects)
    print(f"{len(list_sources(cfg))} meshes in the source; preparing the first {args.objects} "
          "(seeded order), empty cache each time")
    with tempfile.TemporaryDirectory() as tmp:
        one, t1, parts1 = timed_prep(cfg, Path(tmp), 1)
        two, t2, parts2 = timed_prep(cfg, Path(tmp), 2)
    same = one.equals(two) and parts1 == parts2
    print(f"{len(one)} objects: 1 worker {t1:.1f} s, 2 workers {t2:.1f} s, speed-up "
          f"{t1 / t2:.2f}x; objects tables and part files identical: {same}")


if __name__ == "__main__":
    main()
