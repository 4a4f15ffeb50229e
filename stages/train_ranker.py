"""Stage train_ranker: the discriminative baseline's success predictor, on the train objects."""

import dataclasses
from pathlib import Path

import typer

from graspwgan.atomic import read_parquet
from graspwgan.config import load_section
from graspwgan.depth import CameraConfig
from graspwgan.progress import make_progress, summary
from graspwgan.ranker import RankerConfig, save_ranker
from graspwgan.report import write_json
from graspwgan.ycb_candidates import read_images
from graspwgan.ycb_ranker import fit_ranker

app = typer.Typer(add_completion=False)


@app.command()
def main(params: Path = Path("params.yaml"), out: Path = Path("models/ranker.pt"),
         metrics_out: Path = Path("reports/metrics/ranker.json")) -> None:
    cfg = load_section(params, "ranker", RankerConfig)
    cam = load_section(params, "camera", CameraConfig)
    cfg = dataclasses.replace(cfg, near=cam.near, far=cam.far)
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
    app()
