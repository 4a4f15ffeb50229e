"""Benchmark of train@primitives' torch thread count: 1 against 2 threads, alone and beside
a busy core, in alternating rounds of one epoch each on the real shards.

    python benchmarks/bench_train_threads.py [--shards data/shards/primitives] [--rounds 2]

Why: `train.<dataset>.threads` fixes the count because float results depend on it, so the
choice is made once, on speed. A batch of 32 through 32x32 convolutions and 128-wide MLPs
is too small to split well over two threads, and while another stage keeps one core busy
(`graspwgan repro --jobs 2` runs independent stages side by side) two OpenMP threads wait on
each other. "Busy" here is a second process that spins on one core for the whole epoch, as a
trial worker or a second training would. Prints samples/s per round and the medians'
ratios. The shards must exist (`dvc repro augment@primitives`).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import torch

from graspwgan.core.config import load_section
from graspwgan.core.params import CameraConfig, ModelConfig, TrainConfig
from graspwgan.gan.batches import ShardDataset
from graspwgan.gan.heading import HeadingFrame
from graspwgan.gan.networks import DepthRange
from graspwgan.gan.trainer import build_state, run_epoch

SPIN = "while True: pass"


@dataclass(frozen=True)
class Setup:
    """The params' training settings and its data, loaded once for every timed epoch."""

    model: ModelConfig
    cfg: TrainConfig
    cam: CameraConfig
    data: ShardDataset


def load_setup(shards: Path, params: Path) -> Setup:
    cfg = dataclasses.replace(load_section(params, "train.primitives", TrainConfig), device="cpu")
    model = dataclasses.replace(load_section(params, "model", ModelConfig), frame=cfg.frame)
    cam = load_section(params, "camera", CameraConfig)
    frame = HeadingFrame(cfg.frame, model.frame_table_margin, cam)
    data = ShardDataset(shards, cfg.batch_size, cfg.seed, cfg.max_rows_in_memory, frame)
    return Setup(model, cfg, cam, data)


def epoch_rate(setup: Setup, threads: int) -> float:
    """Samples/s of one epoch from fresh networks on `threads` torch threads."""
    torch.set_num_threads(threads)
    cpu = torch.device("cpu")
    state = build_state(setup.model, setup.cfg, DepthRange(setup.cam.near, setup.cam.far), cpu,
                        setup.cam)
    return run_epoch(state, setup.data, setup.cfg, cpu)["samples_per_s"]


def timed(setup: Setup, threads: int, busy: bool) -> float:
    """`epoch_rate`, with a spinning process on the side when `busy`."""
    spinner = subprocess.Popen([sys.executable, "-c", SPIN]) if busy else None
    try:
        return epoch_rate(setup, threads)
    finally:
        if spinner is not None:
            spinner.kill()
            spinner.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shards", type=Path, default=Path("data/shards/primitives"))
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    if not args.shards.is_dir():
        parser.error(f"--shards {args.shards}: no such folder (dvc repro augment@primitives)")
    setup = load_setup(args.shards, args.params)
    rates: dict[tuple[bool, int], list[float]] = {}
    for r in range(args.rounds):
        for busy in (False, True):
            for threads in (1, 2) if r % 2 == 0 else (2, 1):
                rate = timed(setup, threads, busy)
                rates.setdefault((busy, threads), []).append(rate)
                print(f"round {r + 1}: {threads} thread(s), "
                      f"{'one core busy' if busy else 'alone'}: {rate:,.0f} samples/s",
                      flush=True)
    for busy in (False, True):
        one, two = (statistics.median(rates[busy, t]) for t in (1, 2))
        print(f"{'one core busy' if busy else 'alone'}: median 1 thread {one:,.0f}, "
              f"2 threads {two:,.0f} samples/s; 1 thread / 2 threads = {one / two:.2f}")


if __name__ == "__main__":
    main()
