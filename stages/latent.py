"""Stage latent: latent-grid maps of grasps (paper Fig. 3), simulated and measured."""

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # trial pictures; read when MuJoCo is first imported

import typer

from graspwgan.core.atomic import write_json
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.gan.holding import attach_hold_head
from graspwgan.gan.sampling import load_generator
from graspwgan.objects.datasets import load_split
from graspwgan.reports.latent import latent_study
from graspwgan.sim.engine import trial_engine

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), model: Path = Path("models/primitives"),
         hold: Path = Path("models/success/hold.pt"), reports: Path = Path("reports")) -> None:
    p = Params.load(params)
    generator = attach_hold_head(load_generator(model, sampling=p.sampling)[0], hold,
                                 p.sampling.hold_weight)
    objects = load_split("primitives", "test")
    fig_dir = reports / "figures" / "latent"
    fig_dir.mkdir(parents=True, exist_ok=True)
    with trial_engine(p.engine):
        metrics, _ = latent_study(objects, generator, p, fig_dir)
    write_json(metrics, reports / "metrics" / "latent.json")
    m = metrics["mean"]
    grid = p.latent.grid
    summary(f"latent: {len(metrics['objects'])} objects, {grid}x{grid} grid; quadrant "
            f"type purity {m['quadrant_type_purity']:.2f}; position change per unit z "
            f"{100 * m['pos_per_z_within_m']:.1f} cm within vs "
            f"{100 * m['pos_per_z_across_m']:.1f} cm across a sign change → {fig_dir}")


if __name__ == "__main__":
    run_app(app)
