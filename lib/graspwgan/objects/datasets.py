"""Objects of a dataset by name, so dataset-generic stages (augment) stay thin."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from graspwgan.core.atomic import read_parquet
from graspwgan.core.errors import ConfigError, GraspwganError
from graspwgan.core.params import DATASETS
from graspwgan.objects.primitives import objects_from_table as primitive_objects
from graspwgan.objects.ycb import objects_from_table as ycb_objects
from graspwgan.scene.spec import SceneObject


def load_objects(dataset: str, table: pd.DataFrame, data_dir: str | Path = "data"
                 ) -> list[SceneObject]:
    """Scene objects of rows of `data/<dataset>/objects.parquet` (YCB parts resolve against
    `data/ycb/meshes`)."""
    if dataset == "primitives":
        return list(primitive_objects(table))
    if dataset == "ycb":
        return list(ycb_objects(table, Path(data_dir) / "ycb" / "meshes"))
    raise ConfigError(f"unknown dataset {dataset!r} (known: {', '.join(DATASETS)})")


def load_split(dataset: str, split: str, data_dir: str | Path = "data") -> list[SceneObject]:
    """Scene objects of one split ("train" | "test") of `data/<dataset>/objects.parquet`; an
    empty split is an error naming the table (every caller would fail later, or report on
    nothing)."""
    path = Path(data_dir) / dataset / "objects.parquet"
    table = read_parquet(path, f"{dataset} objects table")
    rows = table[table["split"] == split]
    if len(rows) == 0:
        counts = table["split"].value_counts().to_dict() if "split" in table else {}
        raise GraspwganError(f"{path}: no {split} objects (splits there: {counts or 'none'})")
    return load_objects(dataset, rows, data_dir)
