"""Stage latent: latent-grid maps of grasps (paper Fig. 3), simulated and measured."""

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # trial pictures; read when MuJoCo is first imported

import typer

from graspwgan.config import load_section
from graspwgan.datasets import load_split
from graspwgan.depth import CameraConfig
from graspwgan.hand import HandConfig
from graspwgan.latent import LatentConfig, latent_study
from graspwgan.progress import summary
from graspwgan.report import write_json
from graspwgan.sampling import load_generator
from graspwgan.trial import SimulationConfig

app = typer.Typer(add_completion=False)


@app.command()
def main(params: Path = Path("params.yaml"), model: Path = Path("models/primitives"),
         reports: Path = Path("reports")) -> None:
    cfg = load_section(params, "latent", LatentConfig)
    cam = load_section(params, "camera", CameraConfig)
    sim_cfg = load_section(params, "simulation", SimulationConfig)
    hand_cfg = load_section(params, "hand", HandConfig)
    generator, _ = load_generator(model)
    objects = load_split("primitives", "test")
    fig_dir = reports / "figures" / "latent"
    fig_dir.mkdir(parents=True, exist_ok=True)
    metrics, _ = latent_study(objects, generator, cfg, cam, sim_cfg, hand_cfg, fig_dir)
    write_json(metrics, reports / "metrics" / "latent.json")
    m = metrics["mean"]
    summary(f"latent: {len(metrics['objects'])} objects, {cfg.grid}x{cfg.grid} grid; quadrant "
            f"type purity {m['quadrant_type_purity']:.2f}; position change per unit z "
            f"{100 * m['pos_per_z_within_m']:.1f} cm within vs "
            f"{100 * m['pos_per_z_across_m']:.1f} cm across a sign change → {fig_dir}")


if __name__ == "__main__":
    app()
