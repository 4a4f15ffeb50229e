"""Stage plan_ycb: the planner on superquadrics fitted to the YCB training objects, simulated."""

from pathlib import Path

import typer

from graspwgan.atomic import read_parquet, write_parquet
from graspwgan.config import load_section
from graspwgan.depth import CameraConfig
from graspwgan.hand import HandConfig
from graspwgan.planner import PlannerConfig
from graspwgan.progress import summary
from graspwgan.superquadric import FitConfig
from graspwgan.trial import SimulationConfig
from graspwgan.ycb import objects_from_table
from graspwgan.ycb_candidates import read_images
from graspwgan.ycb_plans import PlanYcbConfig, plan_ycb

app = typer.Typer(add_completion=False)


@app.command()
def main(params: Path = Path("params.yaml"), data: Path = Path("data/ycb")) -> None:
    cfg = load_section(params, "plan_ycb", PlanYcbConfig)
    cam = load_section(params, "camera", CameraConfig)
    fit_cfg = load_section(params, "fitting", FitConfig)
    planner_cfg = load_section(params, "planner", PlannerConfig)
    sim_cfg = load_section(params, "simulation", SimulationConfig)
    hand_cfg = load_section(params, "hand", HandConfig)
    table = read_parquet(data / "objects.parquet", "YCB objects table")
    train = table[table["split"] == "train"].reset_index(drop=True)
    objects = objects_from_table(train, data / "meshes")
    plans = plan_ycb(objects, read_images(data / "images.npz"), cam, fit_cfg, planner_cfg, cfg,
                     sim_cfg, hand_cfg)
    write_parquet(plans, data / "plans.parquet")
    lifted = int(plans["success"].sum()) if len(plans) else 0
    summary(f"plan_ycb: {len(objects)} training objects, {len(plans)} planned grasps, "
            f"{lifted} lifted → {data / 'plans.parquet'}")


if __name__ == "__main__":
    app()
