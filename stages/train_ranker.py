"""Stage train_ranker: the discriminative baseline's success predictor, on the train objects."""

import dataclasses
from pathlib import Path

import typer

from graspwgan.baselines.ranker import save_ranker
from graspwgan.core.atomic import read_parquet, write_json
from graspwgan.core.params import Params
from graspwgan.core.progress import make_progress, summary
from graspwgan.core.runner import run_app
from graspwgan.ycb.candidates import read_images
from graspwgan.ycb.ranking import fit_ranker

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), out: Path = Path("models/ranker.pt"),
         metrics_out: Path = Path("reports/metrics/ranker.json")) -> None:
    p = Params.load(params)
    cfg = dataclasses.replace(p.train_ranker, near=p.camera.near, far=p.camera.far)
    candidates = read_parquet("data/ycb/candidates.parquet", "YCB candidates")
    images = read_images("data/ycb/images.npz")
    with make_progress() as progress:
        task = progress.add_task("train_ranker", total=cfg.epochs)

        def on_epoch(epoch: int, loss: float) -> None:
            progress.update(task, completed=epoch, description=f"train_ranker loss={loss:.3f}")

        net, metrics = fit_ranker(candidates, images, cfg, on_epoch)
    save_ranker(net, out, {"metrics": metrics})
    write_json(metrics, metrics_out)
    t = metrics.get("test", {})
    summary(f"train_ranker: {metrics['train_examples']} examples; test objects: precision "
            f"{t.get('precision', float('nan')):.2f}, recall {t.get('recall', float('nan')):.2f}, "
            f"AUC {t.get('auc', float('nan')):.2f}, top-5 lift {t.get('top5_success', 0):.2f} "
            f"(base {t.get('base_rate', 0):.2f}) → {out}")


if __name__ == "__main__":
    run_app(app)
