"""Stage augment@<dataset>: rotate labelled object-grasp pairs, re-render depth, write shards."""

from pathlib import Path

import typer

from graspwgan.core.atomic import read_parquet
from graspwgan.core.params import Params, dataset_key
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.data.augment import augment_objects
from graspwgan.data.shards import write_shards
from graspwgan.objects.datasets import load_split

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(dataset: str = "primitives", params: Path = Path("params.yaml")) -> None:
    p = Params.load(params)
    cfg, cam = p.augment[dataset_key(dataset)], p.camera
    train = load_split(dataset, "train")
    labels = read_parquet(f"data/labels/{dataset}.parquet", f"{dataset} grasp labels")
    rows = augment_objects(train, labels, cam, cfg, dataset)
    out = Path(f"data/shards/{dataset}")
    paths = write_shards(rows, out, cfg.rows_per_shard)
    summary(f"augment@{dataset}: {len(rows)} rows ({cfg.rotations} rotations) "
            f"in {len(paths)} shards → {out}")


if __name__ == "__main__":
    run_app(app)
