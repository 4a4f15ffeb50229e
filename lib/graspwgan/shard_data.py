"""Training batches from the Parquet shards `data/shards/<dataset>/train-*.parquet`.

Small datasets (the default profile) are read once into two numpy arrays and reshuffled by
index each epoch. Datasets above `max_rows_in_memory` are streamed: each epoch visits the
shards in a shuffled order (reading the next one in a background thread) and shuffles the rows
within each shard, carrying partial batches across shard boundaries. The order of epoch `e`
depends only on (seed, e), so a resumed run sees exactly the batches the uninterrupted run
would have.

Batches have exactly `batch_size` rows; the remainder of an epoch (fewer than `batch_size`
rows) is dropped, because batch norm and the critic/generator step pairing expect full batches.

With a heading frame (`model.frame: footprint`), each row's heading is read off its depth image
when its shard is loaded (~0.5 ms a row; once for in-memory data, in the reader thread when
streaming) and comes with the batch.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from graspwgan.grasp import GRASP_DIM
from graspwgan.heading import HeadingFrame
from graspwgan.shards import DEPTH_PIXELS, SHARD_SCHEMA, read_shard_arrays, shard_paths


class ShardDataError(ValueError):
    """Shard contents that training cannot use (NaN, wrong shape, no rows)."""


@dataclass(frozen=True)
class Batch:
    depth: np.ndarray  # (B, 1024) float32, metres
    grasp: np.ndarray  # (B, 11) float32, contract form (metres, unit q, one-hot)
    heading: np.ndarray | None = None  # (B,) float32 rad, with a heading frame


def epoch_rng(seed: int, epoch: int) -> np.random.Generator:
    return np.random.default_rng([seed, epoch])


def check_schema(path: Path) -> None:
    """Fail early, naming the shard, if its depth or grasp column breaks the contract."""
    schema = pq.read_schema(path)
    for name in ("depth", "grasp"):
        want = SHARD_SCHEMA.field(name).type
        if name not in schema.names or schema.field(name).type != want:
            got = schema.field(name).type if name in schema.names else "missing"
            raise ShardDataError(f"{path}: column {name!r} is {got}, expected {want}")


def load_shard(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Depth and grasp arrays of one shard, checked for shape and finiteness."""
    arrays = read_shard_arrays(path)
    depth = np.ascontiguousarray(arrays["depth"], dtype=np.float32)
    grasp = np.ascontiguousarray(arrays["grasp"], dtype=np.float32)
    if depth.shape[1:] != (DEPTH_PIXELS,) or grasp.shape[1:] != (GRASP_DIM,):
        raise ShardDataError(f"{path}: depth {depth.shape} / grasp {grasp.shape} have the wrong "
                             f"row shape (want {DEPTH_PIXELS} and {GRASP_DIM} values)")
    if len(depth) != len(grasp):
        raise ShardDataError(f"{path}: {len(depth)} depth rows but {len(grasp)} grasp rows")
    for name, values in (("depth", depth), ("grasp", grasp)):
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            raise ShardDataError(f"{path}: {int(bad.sum())} rows with NaN/inf in column "
                                 f"{name!r} (first at row {int(np.argmax(bad))})")
    return depth, grasp


class ShardDataset:
    """Shuffled fixed-size batches over all shards of one dataset directory."""

    def __init__(self, shard_dir: str | Path, batch_size: int, seed: int,
                 max_rows_in_memory: int, frame: HeadingFrame | None = None) -> None:
        shard_dir = Path(shard_dir)
        if not shard_dir.is_dir():
            raise FileNotFoundError(f"shard directory {shard_dir} does not exist: run augment")
        self.paths = shard_paths(shard_dir)
        for path in self.paths:
            check_schema(path)
        self.rows_per_shard = [pq.ParquetFile(p).metadata.num_rows for p in self.paths]
        self.num_rows = sum(self.rows_per_shard)
        if self.num_rows < batch_size:
            raise ShardDataError(f"{shard_dir}: {self.num_rows} rows, fewer than one batch "
                                 f"of {batch_size}")
        self.batch_size, self.seed = batch_size, seed
        self.frame = frame if frame is not None and frame.kind != "world" else None
        self.streaming = self.num_rows > max_rows_in_memory
        self._arrays = None if self.streaming else self._load_all()

    def _load(self, path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        depth, grasp = load_shard(path)
        return depth, grasp, None if self.frame is None else self.frame.headings(depth)

    def _load_all(self) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        parts = [self._load(p) for p in self.paths]
        headings = None if self.frame is None else np.concatenate([h for *_, h in parts])
        return (np.concatenate([d for d, _, _ in parts]),
                np.concatenate([g for _, g, _ in parts]), headings)

    def __len__(self) -> int:
        """Batches per epoch."""
        return self.num_rows // self.batch_size

    def fingerprint(self) -> dict[str, object]:
        """What identifies this data for resuming: shard names and row counts."""
        return {"shards": [p.name for p in self.paths], "rows": list(self.rows_per_shard),
                "batch_size": self.batch_size}

    def epoch(self, epoch: int) -> Iterator[Batch]:
        """The batches of epoch `epoch` (0-based), in an order fixed by (seed, epoch)."""
        rng = epoch_rng(self.seed, epoch)
        if self._arrays is not None:
            depth, grasp, heading = self._arrays
            order = rng.permutation(self.num_rows)
            for i in range(len(self)):
                idx = np.sort(order[i * self.batch_size:(i + 1) * self.batch_size])
                yield Batch(depth[idx], grasp[idx], None if heading is None else heading[idx])
        else:
            yield from self._stream(rng)

    def _stream(self, rng: np.random.Generator) -> Iterator[Batch]:
        """Shard by shard; the next shard is read in a thread while this one is trained on."""
        carry_d = np.empty((0, DEPTH_PIXELS), np.float32)
        carry_g = np.empty((0, GRASP_DIM), np.float32)
        carry_h = np.empty(0, np.float32)
        order = rng.permutation(len(self.paths))
        emitted = 0
        with ThreadPoolExecutor(max_workers=1) as pool:
            pending = pool.submit(self._load, self.paths[order[0]])
            for j in range(len(order)):
                depth, grasp, heading = pending.result()
                if j + 1 < len(order):
                    pending = pool.submit(self._load, self.paths[order[j + 1]])
                rows = rng.permutation(len(depth))
                carry_d = np.concatenate([carry_d, depth[rows]])
                carry_g = np.concatenate([carry_g, grasp[rows]])
                if heading is not None:
                    carry_h = np.concatenate([carry_h, heading[rows]])
                n_full = len(carry_d) // self.batch_size
                for i in range(n_full):
                    sl = slice(i * self.batch_size, (i + 1) * self.batch_size)
                    yield Batch(carry_d[sl], carry_g[sl], carry_h[sl] if self.frame else None)
                emitted += n_full
                carry_d = carry_d[n_full * self.batch_size:]
                carry_g = carry_g[n_full * self.batch_size:]
                carry_h = carry_h[n_full * self.batch_size:]
        assert emitted == len(self), "streaming produced a different number of batches"
