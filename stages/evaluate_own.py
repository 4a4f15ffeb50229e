"""Stage evaluate_own@<name>: a folder of your own meshes as test objects of the YCB models
(GAN, sample-and-rank, fitted planner), best of k, into reports/own/<name>.md."""

from pathlib import Path

import numpy as np
import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.atomic import atomic_dir, write_json, write_parquet, write_text
from graspwgan.core.errors import UsageError
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.objects.ycb import write_skipped
from graspwgan.reports.own import evaluate_own
from graspwgan.reports.ycb import METHODS, load_ycb_gan, ycb_cells, ycb_markdown, ycb_metrics
from graspwgan.sim.engine import trial_engine

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(name: str = typer.Option(..., help="the own_objects entry of params.yaml"),
         params: Path = Path("params.yaml"), model: Path = Path("models/ycb"),
         ranker_path: Path = Path("models/ranker.pt"), reports: Path = Path("reports")) -> None:
    p = Params.load(params)
    if name not in p.own_objects:
        raise UsageError(f"--name {name!r}: not in params.yaml own_objects "
                         f"({', '.join(p.own_objects) or 'none defined'})")
    gan = load_ycb_gan(model, p)
    ranker = load_ranker(ranker_path)
    data = Path("data") / "own" / name
    with atomic_dir(data / "meshes") as meshes, trial_engine(p.engine):
        result = evaluate_own(name, p, gan, ranker, meshes)
        write_skipped(result.skipped, meshes)
    write_parquet(result.objects, data / "objects.parquet")
    trials = result.trials.assign(grasp=[np.asarray(g).tolist() for g in result.trials["grasp"]])
    write_parquet(trials, data / "trials.parquet")
    write_text(ycb_cells(result.scenes).to_csv(index=False), reports / "own" / f"{name}.csv")
    write_text(ycb_markdown(result.trials, result.scenes, result.timing, p.evaluate_ycb,
                            title=f"Own objects '{name}' ({p.own_objects[name].root})",
                            beside_paper=False), reports / "own" / f"{name}.md")
    metrics = ycb_metrics(result.scenes, result.timing)
    write_json(metrics, reports / "metrics" / f"own_{name}.json")
    rates = ", ".join(f"{m} best-of-{p.evaluate_ycb.grasps} {100 * metrics[m]['best_of_k']:.1f}%"
                      for m in METHODS)
    summary(f"evaluate_own@{name}: {len(result.objects)} objects "
            f"({len(result.skipped)} skipped): {rates} → {reports / 'own' / f'{name}.md'}")


if __name__ == "__main__":
    run_app(app)
