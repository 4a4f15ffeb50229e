"""Stage sample_ycb: GPD-style candidates per YCB object, simulated for their success labels."""

from pathlib import Path

import typer

from graspwgan.core.atomic import read_parquet, write_parquet
from graspwgan.core.params import (
    Params,
)
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.objects.ycb import objects_from_table
from graspwgan.sim.engine import trial_engine
from graspwgan.ycb.candidates import YcbImages, image_angles, sample_ycb, write_images

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), data: Path = Path("data/ycb")) -> None:
    p = Params.load(params)
    cfg = p.sample_ycb
    table = read_parquet(data / "objects.parquet", "YCB objects table")
    objects = objects_from_table(table, data / "meshes")
    with trial_engine(p.engine):
        candidates, images = sample_ycb(objects, table["split"].tolist(), p)
    write_parquet(candidates, data / "candidates.parquet")
    ids = [o.object_id for o in objects]
    write_images(YcbImages(ids, image_angles(cfg.image_rotations), images), data / "images.npz")
    rate = candidates.groupby("split")["success"].agg(["size", "mean"])
    per_split = ", ".join(f"{s}: {int(r['size'])} candidates, {100 * r['mean']:.1f}% lift"
                          for s, r in rate.iterrows())
    summary(f"sample_ycb: {len(objects)} objects; {per_split} → {data / 'candidates.parquet'}")


if __name__ == "__main__":
    run_app(app)
