"""Benchmark of the WGAN: training throughput, data-wait share, generation latency/throughput.

    python benchmarks/bench_wgan.py [--rows 4096] [--threads 2] [--params params.yaml]
    python benchmarks/bench_wgan.py --shards data/shards/primitives
    python benchmarks/bench_wgan.py --generation-only

Synthetic shards shaped like the real ones (random depth images, valid random grasps) are
written to a temporary directory, or `--shards` trains on real ones (which repeat their
images: the footprint frame reads each distinct image once); model and train settings come
from params.yaml (device forced to CPU). Goals: data wait < 10% of training time; >= 100,000
grasps/s generated on CPU for 1,024 images x 10 in the footprint frame (issue 18), timed on
random images and on rendered test primitives (their outlines make the costlier hulls).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from graspwgan.core.config import load_section
from graspwgan.core.grasp import make_grasp
from graspwgan.core.params import CameraConfig, ModelConfig, PrimitivesConfig, TrainConfig
from graspwgan.data.shards import ShardRows, write_shards
from graspwgan.gan.batches import ShardDataset
from graspwgan.gan.heading import HeadingFrame
from graspwgan.gan.inference import inference_form
from graspwgan.gan.networks import DepthRange
from graspwgan.gan.sampling import sample_grasps
from graspwgan.gan.trainer import build_state, run_epoch
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from graspwgan.scene.depth import object_yaws, render_at_yaws

PAPER_ROWS = 211_000


def synthetic_shards(out: Path, rows: int, rows_per_shard: int, near: float, far: float) -> None:
    """Random rows in the shard schema; contents are irrelevant to speed."""
    rng = np.random.default_rng(0)
    grasps = np.array([make_grasp(rng.uniform(-0.2, 0.2, 3), rng.normal(size=4),
                                  int(rng.integers(4))) for _ in range(rows)])
    write_shards(ShardRows(
        object_id=[f"o{i % 150}" for i in range(rows)], dataset=["bench"] * rows,
        rotation=np.zeros(rows, np.int16), angle=np.zeros(rows, np.float32),
        depth=rng.uniform(near, far, (rows, 1024)).astype(np.float32),
        grasp=np.array(grasps, np.float32), grasp_type=np.argmax(grasps[:, 7:], 1).astype(np.int8),
        source=["bench"] * rows), out, rows_per_shard)


def bench_training(shards: Path, model: ModelConfig, cfg: TrainConfig, cam: CameraConfig,
                   streaming: bool) -> dict[str, float]:
    """Second epoch's figures (the first one pays for warm-up)."""
    limit = 1 if streaming else cfg.max_rows_in_memory
    frame = HeadingFrame(cfg.frame, model.frame_table_margin, cam)
    data = ShardDataset(shards, cfg.batch_size, cfg.seed, limit, frame)
    state = build_state(model, cfg, DepthRange(cam.near, cam.far), torch.device("cpu"), cam)
    run_epoch(state, data, cfg, torch.device("cpu"))
    return run_epoch(state, data, cfg, torch.device("cpu"))


def rendered_test_images(params: Path, cam: CameraConfig, n: int = 1024) -> np.ndarray:
    """`n` depth images of the test primitives (each at seeded yaws, in turn): what
    evaluation feeds the generator. Their hulls are the costly part of the footprint frame
    (a sphere's outline has up to ~160 vertices; random images' hulls ~16)."""
    table = sample_primitives(load_section(params, "prep_primitives", PrimitivesConfig))
    objects = objects_from_table(table[table["split"] == "test"])
    turns = -(-n // len(objects))
    chosen = (objects * turns)[:n]
    return render_at_yaws(chosen, object_yaws(len(chosen), 0), cam)


def generation_images(params: Path, cam: CameraConfig) -> dict[str, np.ndarray]:
    """The two batches generation is timed on: 1,024 random images and 1,024 rendered test
    primitives."""
    return {"random": np.random.default_rng(1).uniform(cam.near, cam.far, (1024, 32, 32)),
            "rendered": rendered_test_images(params, cam)}


def grasps_per_s(generator, batch: np.ndarray, seed: int, n: int = 10) -> float:
    """Grasps/s of `n` grasps for each image of `batch`, timed after one warm-up call."""
    sample_grasps(generator, batch, n, seed=seed)
    t0 = time.perf_counter()
    sample_grasps(generator, batch, n, seed=seed)
    return len(batch) * n / (time.perf_counter() - t0)


def bench_sampling(model: ModelConfig, cam: CameraConfig, images: dict[str, np.ndarray],
                   rounds: int = 3) -> tuple[float, dict[str, list[float]]]:
    """(median latency in ms of 5 grasps for one image; per round, grasps/s for each image
    set x 10 grasps in each frame and headings/s of the set alone: keys `<set> <frame>`,
    `<set> headings`); frames and sets alternate within each round."""
    from graspwgan.gan.networks import Generator

    depth = DepthRange(cam.near, cam.far)
    generator = inference_form(Generator(model, depth, cam))  # as load_generator gives it
    one = np.full((1, 32, 32), depth.far, np.float32)
    sample_grasps(generator, one, 5)
    times = []
    for i in range(50):
        t0 = time.perf_counter()
        sample_grasps(generator, one, 5, seed=i)
        times.append(time.perf_counter() - t0)
    frames = {kind: inference_form(Generator(dataclasses.replace(model, frame=kind), depth, cam))
              for kind in ("world", "footprint")}
    rates: dict[str, list[float]] = {}
    for r in range(rounds):
        for name, batch in images.items():
            for kind, gen in frames.items():
                rates.setdefault(f"{name} {kind}", []).append(grasps_per_s(gen, batch, r))
            t0 = time.perf_counter()
            frames["footprint"].frame.headings(batch)
            rates.setdefault(f"{name} headings", []).append(
                len(batch) / (time.perf_counter() - t0))
    return 1e3 * statistics.median(times), rates


def report_generation(model: ModelConfig, cam: CameraConfig, params: Path) -> None:
    """Print `bench_sampling`'s figures for 1,024 random images and 1,024 rendered test
    primitives."""
    latency, rates = bench_sampling(model, cam, generation_images(params, cam))
    print(f"generation: 5 grasps for one image {latency:.2f} ms (median of 50), "
          f"{model.frame} frame")
    labels = {"random": "1,024 random images", "rendered": "1,024 rendered test primitives"}
    for name, label in labels.items():
        for kind in ("world", "footprint"):
            print(f"generation, {label} x 10 grasps, {kind} frame: "
                  + ", ".join(f"{r:,.0f}" for r in rates[f"{name} {kind}"])
                  + " grasps/s (goal >= 100,000)")
        print(f"footprint headings of those {label} alone: "
              + ", ".join(f"{r:,.0f}" for r in rates[f"{name} headings"]) + " images/s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=4096)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--shards", type=Path, default=None,
                        help="train on these shards instead of synthetic ones")
    parser.add_argument("--generation-only", action="store_true",
                        help="time the generation alone, in both frames")
    parser.add_argument("--batch-size", type=int, default=None,
                        help="override train.primitives.batch_size (the README's 7,731 "
                             "samples/s were measured at 128)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    cfg = dataclasses.replace(load_section(args.params, "train.primitives", TrainConfig),
                              device="cpu")
    model = dataclasses.replace(load_section(args.params, "model", ModelConfig), frame=cfg.frame)
    if args.batch_size is not None:
        cfg = dataclasses.replace(cfg, batch_size=args.batch_size)
    cam = load_section(args.params, "camera", CameraConfig)
    if args.generation_only:
        report_generation(model, cam, args.params)
        return
    with tempfile.TemporaryDirectory() as tmp:
        shards = args.shards or Path(tmp) / "bench"
        if args.shards is None:
            synthetic_shards(shards, args.rows, args.rows // 4, cam.near, cam.far)
        for streaming in (False, True):
            m = bench_training(shards, model, cfg, cam, streaming)
            mode = "streaming shards" if streaming else "in memory"
            print(f"training ({mode}, batch {cfg.batch_size}, n_critic {cfg.n_critic}, "
                  f"{args.threads} threads): {m['samples_per_s']:.0f} samples/s, data wait "
                  f"{100 * m['data_wait_fraction']:.1f}% (goal < 10%); paper-scale epoch "
                  f"({PAPER_ROWS} rows) ≈ {PAPER_ROWS / m['samples_per_s']:.0f} s, "
                  f"500 epochs ≈ {500 * PAPER_ROWS / m['samples_per_s'] / 3600:.1f} h")
    report_generation(model, cam, args.params)


if __name__ == "__main__":
    main()
