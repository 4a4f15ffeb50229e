"""Parquet shards of (object, rotation, grasp) rows: the training data contract.

Schema (one row per object, rotation and grasp), from the design notes:
object_id string, dataset string, rotation int16, angle float32,
depth fixed_size_list<float32>[1024], grasp fixed_size_list<float32>[11], grasp_type int8,
source string; and one column beyond the design notes', pushes bool (null: not run): the label
also survived protocol 2's six pushes, which `train.<dataset>.type_labels: pushes` asks of the
labels that teach the grasp type (docs/architecture.md). Shards are `<dir>/train-00000.parquet`,
... of `rows_per_shard` rows each.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from graspwgan.core.atomic import atomic_dir
from graspwgan.core.errors import ShardDataError
from graspwgan.core.grasp import GRASP_DIM
from graspwgan.core.params import DEPTH_PIXELS

SHARD_SCHEMA = pa.schema([
    ("object_id", pa.string()),
    ("dataset", pa.string()),
    ("rotation", pa.int16()),
    ("angle", pa.float32()),
    ("depth", pa.list_(pa.float32(), DEPTH_PIXELS)),
    ("grasp", pa.list_(pa.float32(), GRASP_DIM)),
    ("grasp_type", pa.int8()),
    ("source", pa.string()),
    ("pushes", pa.bool_()),
])

PUSHES_UNKNOWN = -1  # a row's pushes code where its labeller did not run them


def pushes_codes(values) -> np.ndarray:
    """int8 codes of pushes outcomes (True, False or None each): 1 survived, 0 failed,
    PUSHES_UNKNOWN not run."""
    return np.array([PUSHES_UNKNOWN if v is None or v != v else int(bool(v)) for v in values],
                    dtype=np.int8)


@dataclass
class ShardRows:
    """Column arrays of many shard rows (the in-memory form of a shard)."""

    object_id: list[str]
    dataset: list[str]
    rotation: np.ndarray   # (n,) int16
    angle: np.ndarray      # (n,) float32
    depth: np.ndarray      # (n, 1024) float32
    grasp: np.ndarray      # (n, 11) float32
    grasp_type: np.ndarray  # (n,) int8
    source: list[str]
    pushes: np.ndarray | None = None  # (n,) int8 `pushes_codes`; None: none run

    def __len__(self) -> int:
        return len(self.object_id)

    def to_table(self, start: int = 0, stop: int | None = None) -> pa.Table:
        """A pyarrow table of rows [start, stop) in the shard schema."""
        sl = slice(start, stop)
        depth = np.ascontiguousarray(self.depth[sl], dtype=np.float32)
        grasp = np.ascontiguousarray(self.grasp[sl], dtype=np.float32)
        if not np.all(np.isfinite(grasp)):
            raise ValueError("shard rows contain non-finite grasp values")
        return pa.table({
            "object_id": pa.array(self.object_id[sl], pa.string()),
            "dataset": pa.array(self.dataset[sl], pa.string()),
            "rotation": pa.array(self.rotation[sl].astype(np.int16)),
            "angle": pa.array(self.angle[sl].astype(np.float32)),
            "depth": pa.FixedSizeListArray.from_arrays(depth.ravel(), DEPTH_PIXELS),
            "grasp": pa.FixedSizeListArray.from_arrays(grasp.ravel(), GRASP_DIM),
            "grasp_type": pa.array(self.grasp_type[sl].astype(np.int8)),
            "source": pa.array(self.source[sl], pa.string()),
            "pushes": self._pushes_array(sl),
        }, schema=SHARD_SCHEMA)

    def _pushes_array(self, sl: slice) -> pa.Array:
        """The pushes column of rows `sl`: bool, null where not run."""
        codes = (np.full(len(self.object_id[sl]), PUSHES_UNKNOWN, np.int8) if self.pushes is None
                 else np.asarray(self.pushes[sl], np.int8))
        return pa.array(codes == 1, pa.bool_(), mask=codes == PUSHES_UNKNOWN)


def shard_name(index: int) -> str:
    return f"train-{index:05d}.parquet"


def write_shards(rows: ShardRows, out_dir: str | Path, rows_per_shard: int) -> list[Path]:
    """Write `rows` as shards of `rows_per_shard` rows into `out_dir`, atomically as a whole."""
    if len(rows) == 0:
        raise ShardDataError(f"no rows to write to {out_dir}: the labels table is empty (no "
                             "grasp passed the label stage)")
    out_dir = Path(out_dir)
    names = []
    with atomic_dir(out_dir) as tmp:
        for i, start in enumerate(range(0, len(rows), rows_per_shard)):
            table = rows.to_table(start, start + rows_per_shard)
            pq.write_table(table, tmp / shard_name(i), compression="zstd")
            names.append(shard_name(i))
    return [out_dir / n for n in names]


def shard_paths(shard_dir: str | Path) -> list[Path]:
    """The shard files of a dataset, in order; a clear error if there are none."""
    shard_dir = Path(shard_dir)
    paths = sorted(shard_dir.glob("train-*.parquet"))
    if not paths:
        raise FileNotFoundError(f"no shards (train-*.parquet) in {shard_dir}: run augment first")
    return paths


def read_shard_arrays(path: str | Path) -> dict[str, np.ndarray]:
    """Depth (n, 1024), grasp (n, 11), grasp_type (n,) and pushes (n,) (`pushes_codes`) of one
    shard as numpy arrays."""
    try:
        table = pq.read_table(path, columns=["depth", "grasp", "grasp_type", "pushes"])
    except (OSError, ValueError, pa.ArrowException) as exc:  # truncated or not Parquet
        raise ShardDataError(f"shard {path} is unreadable (truncated or not a shard): "
                             f"{exc}") from exc
    if table.schema.field("depth").type != SHARD_SCHEMA.field("depth").type:
        raise ShardDataError(f"{path}: depth column is not "
                             f"fixed_size_list<float32>[{DEPTH_PIXELS}]")
    depth = table.column("depth").combine_chunks().flatten().to_numpy()
    grasp = table.column("grasp").combine_chunks().flatten().to_numpy()
    return {
        "depth": depth.reshape(-1, DEPTH_PIXELS),
        "grasp": grasp.reshape(-1, GRASP_DIM),
        "grasp_type": table.column("grasp_type").to_numpy(),
        "pushes": pushes_column_codes(table.column("pushes")),
    }


def pushes_column_codes(column: pa.ChunkedArray) -> np.ndarray:
    """`pushes_codes` of a shard's pushes column, without a Python object per row."""
    column = column.combine_chunks()
    survived = column.fill_null(False).to_numpy(zero_copy_only=False).astype(np.int8)
    return np.where(column.is_valid().to_numpy(zero_copy_only=False), survived, PUSHES_UNKNOWN
                    ).astype(np.int8)


def validate_shards(shard_dir: str | Path) -> int:
    """Check every shard's schema and values; return the total row count."""
    total = 0
    for path in shard_paths(shard_dir):
        schema = pq.read_schema(path)
        if not schema.equals(SHARD_SCHEMA, check_metadata=False):
            raise ValueError(f"{path}: schema differs from the shard contract:\n{schema}")
        arrays = read_shard_arrays(path)
        g = arrays["grasp"]
        if not np.all(np.isfinite(g)) or not np.all(np.isfinite(arrays["depth"])):
            raise ValueError(f"{path}: non-finite values")
        if not np.allclose(np.linalg.norm(g[:, 3:7], axis=1), 1.0, atol=1e-4):
            raise ValueError(f"{path}: grasp quaternions are not unit length")
        if np.any(g[:, 3] < 0):
            raise ValueError(f"{path}: grasp quaternions with qw < 0")
        total += len(g)
    return total
