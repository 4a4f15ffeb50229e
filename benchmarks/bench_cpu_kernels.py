"""What another CPU changes in training: the same training run with torch's kernels forced to
another instruction set, beside a repeat and a different thread count.

    python benchmarks/bench_cpu_kernels.py [--shards data/shards/primitives] [--epochs 1 3]

    python benchmarks/bench_cpu_kernels.py --stages

A CPU without AVX2 (or with AVX-512) runs other vectorised kernels with other rounding;
`ATEN_CPU_CAPABILITY` makes torch run those kernels here (`default`: no vector extensions;
`avx512` only where the CPU has it). Each configuration trains the params' GAN on the shards
from the same seed in a fresh process, then samples 32 grasps for each of 64 depth images of
the shards with fixed latents. Printed against the first run: whether the weights are
bit-identical, the largest weight difference, and how far the samples moved (position in mm,
approach in degrees, share whose grasp type changed).

`--stages` runs the stages before training on the tiny profile twice, natively and as on a
CPU without AVX2/FMA (torch, numpy's dispatch, OpenBLAS and glibc's libm all switched down:
`CPU_WITHOUT_AVX2` below), and compares every output file's bytes. MuJoCo's own compiled code
has no such switch (its wheels are built for AVX), so it runs the same instructions in both.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

IMAGES, SAMPLES = 64, 32
CPU_WITHOUT_AVX2 = {"ATEN_CPU_CAPABILITY": "default", "NPY_DISABLE_CPU_FEATURES": "X86_V3",
                    "OPENBLAS_CORETYPE": "Nehalem",
                    "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX"}
STAGES = (["prep_primitives"], ["label_primitives"], ["augment", "--dataset", "primitives"],
          ["prep_ycb"], ["sample_ycb"], ["plan_ycb"])
REPO = Path(__file__).resolve().parent.parent


def worker(shards: Path, epochs: int, threads: int, out: Path) -> None:
    """Train in this process (its torch capability comes from the environment) and save."""
    import torch

    from graspwgan.core.params import Params
    from graspwgan.gan.batches import ShardDataset, load_shard
    from graspwgan.gan.heading import HeadingFrame
    from graspwgan.gan.networks import DepthRange
    from graspwgan.gan.sampling import load_generator, sample_grasps
    from graspwgan.gan.trainer import train

    p = Params.load("params.yaml")
    cfg = dataclasses.replace(p.train["primitives"], epochs=epochs, threads=threads,
                              device="cpu")
    frame = HeadingFrame(cfg.frame, p.model.frame_table_margin, p.camera)
    data = ShardDataset(shards, cfg.batch_size, cfg.seed, cfg.max_rows_in_memory, frame)
    train(data, p.model, cfg, DepthRange(p.camera.near, p.camera.far), out, camera=p.camera)
    depth, *_ = load_shard(sorted(shards.glob("*.parquet"))[0])
    images = depth[np.linspace(0, len(depth) - 1, IMAGES).astype(int)]
    generator, _ = load_generator(out)
    grasps = sample_grasps(generator.eval(), images, SAMPLES, seed=7)
    weights = torch.load(out / "generator.pt", weights_only=True)["state_dict"]
    flat = np.concatenate([v.double().numpy().ravel() for v in weights.values()])
    np.save(out / "grasps.npy", grasps)
    np.save(out / "weights.npy", flat)
    (out / "capability.txt").write_text(torch.backends.cpu.get_cpu_capability())


def run(shards: Path, epochs: int, threads: int, capability: str | None, root: Path) -> Path:
    out = Path(tempfile.mkdtemp(dir=root))
    env = dict(os.environ)
    env.pop("ATEN_CPU_CAPABILITY", None)
    if capability:
        env["ATEN_CPU_CAPABILITY"] = capability
    subprocess.run([sys.executable, __file__, "--worker", str(out), "--shards", str(shards),
                    "--epochs", str(epochs), "--threads", str(threads)], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    return out


def approach(grasps: np.ndarray) -> np.ndarray:
    """The palm normal (the quaternion's z axis) of each grasp."""
    w, x, y, z = np.moveaxis(grasps[..., 3:7], -1, 0)
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], -1)


def compare(ref: Path, other: Path) -> dict[str, object]:
    a, b = np.load(ref / "weights.npy"), np.load(other / "weights.npy")
    ga, gb = np.load(ref / "grasps.npy"), np.load(other / "grasps.npy")
    moved = 1e3 * np.linalg.norm(ga[..., :3] - gb[..., :3], axis=-1)
    cos = np.clip(np.sum(approach(ga) * approach(gb), -1), -1, 1)
    turned = np.degrees(np.arccos(cos))
    return {"identical": bool(np.array_equal(a, b)),
            "max_weight_diff": float(np.abs(a - b).max()),
            "position_mm_median": float(np.median(moved)), "position_mm_p95":
            float(np.percentile(moved, 95)), "approach_deg_median": float(np.median(turned)),
            "type_changed": float(np.mean(ga[..., 7:].argmax(-1) != gb[..., 7:].argmax(-1)))}


def stage_outputs(env_extra: dict[str, str], root: Path) -> tuple[Path, dict[str, str]]:
    """Run STAGES on the tiny profile in a fresh folder: the folder and the sha256 of every
    file they wrote."""
    import hashlib

    from graspwgan.core.config import read_yaml
    from graspwgan.core.profiles import write_profile

    work = Path(tempfile.mkdtemp(dir=root))
    (work / "stages").symlink_to(REPO / "stages")
    (work / "tests").symlink_to(REPO / "tests")
    write_profile(REPO / "params.yaml", read_yaml(REPO / "params-tiny.yaml"), work / "params.yaml")
    env = {**os.environ, **env_extra}
    for stage in STAGES:
        subprocess.run([sys.executable, "-m", f"stages.{stage[0]}", *stage[1:]], cwd=work,
                       env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return work, {str(f.relative_to(work)): hashlib.sha256(f.read_bytes()).hexdigest()
                  for f in sorted((work / "data").rglob("*")) if f.is_file()}


def table_difference(a: Path, b: Path) -> str:
    """How two versions of a Parquet table differ: per differing column, the largest
    difference of a number or the share of rows that changed."""
    import pandas as pd

    x, y = pd.read_parquet(a), pd.read_parquet(b)
    if len(x) != len(y) or list(x.columns) != list(y.columns):
        return f"{len(x)} vs {len(y)} rows"
    parts = []
    for col in x.columns:
        u, v = x[col], y[col]
        if pd.api.types.is_numeric_dtype(u) and pd.api.types.is_numeric_dtype(v):
            diff = np.abs(u.to_numpy(float) - v.to_numpy(float))
            if np.nanmax(diff, initial=0) > 0:
                parts.append(f"{col} by ≤ {np.nanmax(diff):.1e}")
        else:
            changed = np.mean([str(p) != str(q) for p, q in zip(u, v, strict=True)])
            if changed:
                parts.append(f"{col}: {100 * changed:.0f} % of rows")
    return "; ".join(parts) or "same values, other bytes"


def compare_stages() -> None:
    with tempfile.TemporaryDirectory() as root:
        runs = [stage_outputs(env, Path(root)) for env in ({}, {}, CPU_WITHOUT_AVX2)]
        (base, native), (_, repeat), (work, other) = runs
        by_stage: dict[str, list[tuple[str, bool, bool]]] = {}
        for path in sorted(set(native) | set(other)):
            by_stage.setdefault("/".join(path.split("/")[:3]), []).append(
                (path, native.get(path) == repeat.get(path), native.get(path) == other.get(path)))
        print("| output (tiny profile) | files | identical on a repeat | identical without "
              "AVX2/FMA | what differs |")
        print("|---|---|---|---|---|")
        for folder, rows in by_stage.items():
            differs = [table_difference(base / p, work / p) for p, _, same in rows
                       if not same and p.endswith(".parquet") and (work / p).is_file()]
            print(f"| {folder} | {len(rows)} | {sum(r[1] for r in rows)} | "
                  f"{sum(r[2] for r in rows)} | {'; '.join(differs)} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shards", type=Path, default=Path("data/shards/primitives"))
    ap.add_argument("--epochs", type=int, nargs="+", default=[1, 3])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--stages", action="store_true", help="compare the stages before training")
    ap.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.stages:
        compare_stages()
        return
    if args.worker:
        worker(args.shards, args.epochs[0], args.threads, args.worker)
        return
    if not any(args.shards.glob("*.parquet")):
        raise SystemExit(f"--shards {args.shards}: no shards; run `dvc repro augment@primitives`")
    flags = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    kernels = ["default"] + (["avx512"] if " avx512f" in flags else [])
    rows = []
    with tempfile.TemporaryDirectory() as root:
        for epochs in args.epochs:
            ref = run(args.shards, epochs, args.threads, None, Path(root))
            native = (ref / "capability.txt").read_text()
            runs = [("repeat, same kernels", args.threads, None)]
            runs += [(f"kernels {k}", args.threads, k) for k in kernels]
            runs += [(f"{1 if args.threads != 1 else 2} thread(s)", 1 if args.threads != 1
                      else 2, None)]
            for name, threads, capability in runs:
                out = run(args.shards, epochs, threads, capability, Path(root))
                row = {"epochs": epochs, "against": f"{native}, {args.threads} threads",
                       "run": f"{name} ({(out / 'capability.txt').read_text()})",
                       **compare(ref, out)}
                rows.append(row)
                print(json.dumps(row), flush=True)
    print("\n| epochs | run (against the native kernels) | weights identical | max weight diff "
          "| position moved, median / p95 | approach, median | type changed |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['epochs']} | {r['run']} | {'yes' if r['identical'] else 'no'} | "
              f"{r['max_weight_diff']:.2e} | {r['position_mm_median']:.2f} / "
              f"{r['position_mm_p95']:.2f} mm | {r['approach_deg_median']:.2f}° | "
              f"{100 * r['type_changed']:.1f} % |")


if __name__ == "__main__":
    main()
