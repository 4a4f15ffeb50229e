"""Stage baselines_primitives: Table 1's Baseline and Baseline with fitting, and the coverage
study's reference sets, simulated on the test objects while the GAN trains."""

from pathlib import Path

import typer

from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.objects.datasets import load_split
from graspwgan.reports.baselines import primitive_baselines, save_primitive_baselines
from graspwgan.sim.engine import trial_engine

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"),
         out: Path = Path("data/evaluation/baselines_primitives")) -> None:
    p = Params.load(params)
    objects = load_split("primitives", "test")
    with trial_engine(p.engine):
        baselines = primitive_baselines(objects, p)
    save_primitive_baselines(baselines, out)
    trials, refs = baselines.trials, baselines.references
    rates = ", ".join(f"{m} {100 * trials.loc[trials['method'] == m, 'success'].mean():.1f}%"
                      for m in trials["method"].unique())
    summary(f"baselines_primitives: {len(objects)} objects: {rates}; {len(refs)} reference "
            f"grasps of {refs['object_id'].nunique()} coverage objects simulated → {out}")


if __name__ == "__main__":
    run_app(app)
