"""Training batches from the Parquet shards `data/shards/<dataset>/train-*.parquet`.

Small datasets (the default profile) are read once into two numpy arrays and reshuffled by
index each epoch. Datasets above `max_rows_in_memory` are streamed: each epoch visits the
shards in a shuffled order (reading the next one in a background thread) and shuffles the rows
within each shard, carrying partial batches across shard boundaries. The order of epoch `e`
depends only on (seed, e), so a resumed run sees exactly the batches the uninterrupted run
would have.

Batches have exactly `batch_size` rows; the remainder of an epoch (fewer than `batch_size`
rows) is dropped, because batch norm and the critic/generator step pairing expect full batches.

With a heading frame (`train.<dataset>.frame: footprint`), each row's heading is read off its
depth image when its shard is loaded (~0.5 ms a row; once for in-memory data, in the reader
thread when streaming) and comes with the batch.

Each row also comes with its image's label set: its own grasp first, then the grasps of the
other rows of its shard with the same object and rotation (the same depth image), padded to
the dataset's largest set by repeating its own grasp. The generator's nearest-label term needs
them (graspwgan.gan.trainer). And the pushes outcome (the shards' `pushes`, as codes) of each
row and of each grasp of its label set, which `train.<dataset>.pose_labels` and `type_labels`
ask of the labels that teach the pose and the grasp type.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from graspwgan.core.errors import ShardDataError
from graspwgan.core.grasp import GRASP_DIM
from graspwgan.core.params import DEPTH_PIXELS
from graspwgan.data.shards import (
    SHARD_SCHEMA,
    pushes_column_codes,
    read_shard_arrays,
    shard_paths,
)
from graspwgan.gan.heading import HeadingFrame


@dataclass(frozen=True)
class Batch:
    depth: np.ndarray  # (B, 1024) float32, metres
    grasp: np.ndarray  # (B, 11) float32, contract form (metres, unit q, one-hot)
    labels: np.ndarray  # (B, M, 11) float32: the image's label set, `grasp` first
    pushes: np.ndarray  # (B,) int8: 1 the label survived the pushes, 0 not, -1 not run
    label_pushes: np.ndarray  # (B, M) int8: the same of each grasp of `labels`
    heading: np.ndarray | None = None  # (B,) float32 rad, with a heading frame


def epoch_rng(seed: int, epoch: int) -> np.random.Generator:
    return np.random.default_rng([seed, epoch])


def check_schema(path: Path) -> None:
    """Fail early, naming the shard, if a column training reads breaks the contract."""
    schema = pq.read_schema(path)
    for name in ("depth", "grasp", "object_id", "rotation", "pushes"):
        want = SHARD_SCHEMA.field(name).type
        if name not in schema.names or schema.field(name).type != want:
            got = schema.field(name).type if name in schema.names else "missing"
            raise ShardDataError(f"{path}: column {name!r} is {got}, expected {want}")


def load_shard(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Depth, grasp and pushes arrays of one shard, checked for shape and finiteness."""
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
    return depth, grasp, arrays["pushes"]


def image_groups(path: Path) -> np.ndarray:
    """Per row of the shard, an integer naming its (object_id, rotation): rows with one image."""
    table = pq.read_table(path, columns=["object_id", "rotation"])
    ids = table.column("object_id").to_numpy(zero_copy_only=False).astype(str)
    rotation = table.column("rotation").to_numpy().astype(str)
    return np.unique(np.char.add(np.char.add(ids, "\x00"), rotation), return_inverse=True)[1]


def label_set_rows(groups: np.ndarray, size: int) -> np.ndarray:
    """(n, size) row indices of each row's label set: the row itself, then the other rows of
    its group, then itself again. `grasp[rows]` is the label sets, `pushes[rows]` their
    outcomes."""
    rows = np.repeat(np.arange(len(groups))[:, None], size, axis=1)
    order = np.argsort(groups, kind="stable")
    bounds = np.flatnonzero(np.diff(groups[order])) + 1
    for members in np.split(order, bounds):
        for row in members:
            others = members[members != row][:size - 1]
            rows[row, 1:1 + len(others)] = others
    return rows


def shards_digest(paths: list[Path]) -> str:
    """sha256 of the shard files' bytes, in order."""
    digest = hashlib.sha256()
    for path in paths:
        with path.open("rb") as f:
            while chunk := f.read(1 << 24):
                digest.update(chunk)
    return digest.hexdigest()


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
        groups = {p: image_groups(p) for p in self.paths}
        self.label_set_size = max(int(np.bincount(g).max()) for g in groups.values())
        self._set_rows = {p: label_set_rows(g, self.label_set_size) for p, g in groups.items()}
        self._headings: dict[Path, np.ndarray] = {}
        self._reader = ThreadPoolExecutor(max_workers=1, thread_name_prefix="shard-reader")
        self._ahead: tuple[int, int, Future] | None = None  # (epoch, shard, its reading)
        self.streaming = self.num_rows > max_rows_in_memory
        self._arrays = None if self.streaming else self._load_all()

    def _load(self, path: Path) -> list[np.ndarray]:
        """[depth, grasp, labels, pushes, label_pushes] of one shard, plus the headings with a
        heading frame.

        Streaming reads every shard again each epoch; its headings (4 bytes a row, most of
        a shard's reading time) and its label sets' rows are kept from the first time instead
        of found again."""
        depth, grasp, pushes = load_shard(path)
        rows = self._set_rows[path]
        arrays = [depth, grasp, grasp[rows], pushes, pushes[rows]]
        if self.frame is None:
            return arrays
        if path not in self._headings:
            self._headings[path] = self.frame.headings(depth)
        return [*arrays, self._headings[path]]

    def _load_all(self) -> list[np.ndarray]:
        parts = [self._load(p) for p in self.paths]
        return [np.concatenate(column) for column in zip(*parts, strict=True)]

    @staticmethod
    def _batch(arrays: list[np.ndarray], rows: np.ndarray | slice) -> Batch:
        depth, grasp, labels, pushes, label_pushes, *heading = (a[rows] for a in arrays)
        return Batch(depth, grasp, labels, pushes, label_pushes, heading[0] if heading else None)

    def __len__(self) -> int:
        """Batches per epoch."""
        return self.num_rows // self.batch_size

    def pushes_counts(self) -> tuple[int, int, int]:
        """How many rows' labels survived the pushes, failed them, and were never pushed;
        read from the shards' pushes column alone."""
        codes = np.concatenate([pushes_column_codes(pq.read_table(p, columns=["pushes"])
                                                    .column("pushes")) for p in self.paths])
        return int((codes == 1).sum()), int((codes == 0).sum()), int((codes < 0).sum())

    def fingerprint(self) -> dict[str, object]:
        """What identifies this data for resuming: shard names, row counts and a hash of the
        shards' bytes. Names and counts alone let a checkpoint trained on other data of the
        same size (another augment seed, say) pass for this data's; a pyarrow that writes other
        bytes for the same rows costs a fresh run, never a stale one."""
        return {"shards": [p.name for p in self.paths], "rows": list(self.rows_per_shard),
                "batch_size": self.batch_size, "sha256": shards_digest(self.paths)}

    def epoch(self, epoch: int) -> Iterator[Batch]:
        """The batches of epoch `epoch` (0-based), in an order fixed by (seed, epoch)."""
        rng = epoch_rng(self.seed, epoch)
        if self._arrays is not None:
            order = rng.permutation(self.num_rows)
            for i in range(len(self)):
                idx = np.sort(order[i * self.batch_size:(i + 1) * self.batch_size])
                yield self._batch(self._arrays, idx)
        else:
            yield from self._stream(rng, epoch)

    def _stream(self, rng: np.random.Generator, epoch: int) -> Iterator[Batch]:
        """Shard by shard; the next shard is read in a thread while this one is trained on,
        and while the last one is, the next epoch's first shard."""
        carry: list[np.ndarray] | None = None
        order = rng.permutation(len(self.paths))
        emitted = 0
        pending = self._first_shard(epoch, int(order[0]))
        for j in range(len(order)):
            arrays = pending.result()
            if j + 1 < len(order):
                pending = self._reader.submit(self._load, self.paths[order[j + 1]])
            else:
                self._prefetch_epoch(epoch + 1)
            rows = rng.permutation(len(arrays[0]))
            if carry is None:
                carry = [a[:0] for a in arrays]
            carry = [np.concatenate([c, a[rows]]) for c, a in zip(carry, arrays, strict=True)]
            n_full = len(carry[0]) // self.batch_size
            for i in range(n_full):
                yield self._batch(carry, slice(i * self.batch_size, (i + 1) * self.batch_size))
            emitted += n_full
            carry = [c[n_full * self.batch_size:] for c in carry]
        assert emitted == len(self), "streaming produced a different number of batches"

    def _first_shard(self, epoch: int, shard: int) -> Future:
        """The epoch's first shard: the one read ahead at the end of the last epoch, if that
        was this one, or read now."""
        ahead, self._ahead = self._ahead, None
        if ahead is not None and ahead[:2] == (epoch, shard):
            return ahead[2]
        return self._reader.submit(self._load, self.paths[shard])

    def _prefetch_epoch(self, epoch: int) -> None:
        """Start reading `epoch`'s first shard (its order is fixed by (seed, epoch)), so an
        epoch does not begin by waiting for a whole shard."""
        shard = int(epoch_rng(self.seed, epoch).permutation(len(self.paths))[0])
        self._ahead = (epoch, shard, self._reader.submit(self._load, self.paths[shard]))
