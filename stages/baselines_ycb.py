"""Stage baselines_ycb: the YCB report's sample-and-rank (GPD + ranker) and planner on a fitted
superquadric, simulated in every test scene while the GAN trains."""

from pathlib import Path

import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.objects.datasets import load_split
from graspwgan.reports.ycb_baselines import save_ycb_baselines, ycb_baselines
from graspwgan.sim.engine import trial_engine

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), ranker_path: Path = Path("models/ranker.pt"),
         out: Path = Path("data/evaluation/baselines_ycb")) -> None:
    p = Params.load(params)
    ranker = load_ranker(ranker_path)
    objects = load_split("ycb", "test")
    with trial_engine(p.engine):
        baselines = ycb_baselines(objects, ranker, p)
    save_ycb_baselines(baselines, out)
    trials = baselines.trials
    counts = ", ".join(f"{m} {int((trials['method'] == m).sum())}"
                       for m in trials["method"].unique())
    summary(f"baselines_ycb: {len(baselines.scenes)} scenes of {len(objects)} objects; grasps "
            f"simulated: {counts} → {out}")


if __name__ == "__main__":
    run_app(app)
