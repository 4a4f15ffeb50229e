"""Objects of a dataset by name, so dataset-generic stages (augment) stay thin."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from graspwgan.scene import SceneObject

DATASETS = ("primitives", "ycb")


def load_objects(dataset: str, table: pd.DataFrame, data_dir: str | Path = "data"
                 ) -> list[SceneObject]:
    """Scene objects of rows of `data/<dataset>/objects.parquet` (YCB parts resolve against
    `data/ycb/meshes`)."""
    if dataset == "primitives":
        from graspwgan.primitives import objects_from_table

        return list(objects_from_table(table))
    if dataset == "ycb":
        from graspwgan.ycb import objects_from_table

        return list(objects_from_table(table, Path(data_dir) / "ycb" / "meshes"))
    raise ValueError(f"unknown dataset {dataset!r} (known: {', '.join(DATASETS)})")


def load_split(dataset: str, split: str, data_dir: str | Path = "data") -> list[SceneObject]:
    """Scene objects of one split ("train" | "test") of `data/<dataset>/objects.parquet`."""
    from graspwgan.atomic import read_parquet

    table = read_parquet(Path(data_dir) / dataset / "objects.parquet", f"{dataset} objects table")
    return load_objects(dataset, table[table["split"] == split], data_dir)
