"""Stage plan_ycb: the planner on superquadrics fitted to the YCB training objects, simulated."""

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
from graspwgan.ycb.candidates import read_images
from graspwgan.ycb.plans import plan_ycb

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), data: Path = Path("data/ycb")) -> None:
    p = Params.load(params)
    table = read_parquet(data / "objects.parquet", "YCB objects table")
    train = table[table["split"] == "train"].reset_index(drop=True)
    objects = objects_from_table(train, data / "meshes")
    with trial_engine(p.engine):
        plans = plan_ycb(objects, read_images(data / "images.npz"), p)
    write_parquet(plans, data / "plans.parquet")
    lifted = int(plans["success"].sum()) if len(plans) else 0
    summary(f"plan_ycb: {len(objects)} training objects, {len(plans)} planned grasps, "
            f"{lifted} lifted → {data / 'plans.parquet'}")


if __name__ == "__main__":
    run_app(app)
