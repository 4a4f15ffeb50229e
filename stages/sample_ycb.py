"""Stage sample_ycb: GPD-style candidates per YCB object, simulated for their success labels."""

from pathlib import Path

import typer

from graspwgan.atomic import read_parquet, write_parquet
from graspwgan.config import load_section
from graspwgan.depth import CameraConfig
from graspwgan.gpd import GpdConfig
from graspwgan.hand import HandConfig
from graspwgan.progress import summary
from graspwgan.trial import SimulationConfig
from graspwgan.ycb import objects_from_table
from graspwgan.ycb_candidates import (
    SampleYcbConfig,
    YcbImages,
    image_angles,
    sample_ycb,
    write_images,
)

app = typer.Typer(add_completion=False)


@app.command()
def main(params: Path = Path("params.yaml"), data: Path = Path("data/ycb")) -> None:
    cfg = load_section(params, "sample_ycb", SampleYcbConfig)
    cam = load_section(params, "camera", CameraConfig)
    gpd_cfg = load_section(params, "gpd", GpdConfig)
    sim_cfg = load_section(params, "simulation", SimulationConfig)
    hand_cfg = load_section(params, "hand", HandConfig)
    table = read_parquet(data / "objects.parquet", "YCB objects table")
    objects = objects_from_table(table, data / "meshes")
    candidates, images = sample_ycb(objects, table["split"].tolist(), cam, gpd_cfg, cfg,
                                    sim_cfg, hand_cfg)
    write_parquet(candidates, data / "candidates.parquet")
    ids = [o.object_id for o in objects]
    write_images(YcbImages(ids, image_angles(cfg.image_rotations), images), data / "images.npz")
    rate = candidates.groupby("split")["success"].agg(["size", "mean"])
    per_split = ", ".join(f"{s}: {int(r['size'])} candidates, {100 * r['mean']:.1f}% lift"
                          for s, r in rate.iterrows())
    summary(f"sample_ycb: {len(objects)} objects; {per_split} → {data / 'candidates.parquet'}")


if __name__ == "__main__":
    app()
