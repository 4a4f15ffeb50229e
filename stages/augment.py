"""Stage augment@<dataset>: rotate labelled object-grasp pairs, re-render depth, write shards."""

from pathlib import Path

import typer

from graspwgan.atomic import read_parquet
from graspwgan.augment import AugmentConfig, augment_objects
from graspwgan.config import load_section
from graspwgan.datasets import load_split
from graspwgan.depth import CameraConfig
from graspwgan.progress import summary
from graspwgan.shards import write_shards

app = typer.Typer(add_completion=False)


@app.command()
def main(dataset: str = "primitives", params: Path = Path("params.yaml")) -> None:
    cfg = load_section(params, f"augment.{dataset}", AugmentConfig)
    cam = load_section(params, "camera", CameraConfig)
    train = load_split(dataset, "train")
    labels = read_parquet(f"data/labels/{dataset}.parquet", f"{dataset} grasp labels")
    rows = augment_objects(train, labels, cam, cfg, dataset)
    out = Path(f"data/shards/{dataset}")
    paths = write_shards(rows, out, cfg.rows_per_shard)
    summary(f"augment@{dataset}: {len(rows)} rows ({cfg.rotations} rotations) "
            f"in {len(paths)} shards → {out}")


if __name__ == "__main__":
    app()
