"""Stage train@<dataset>: the conditional WGAN-GP on the dataset's Parquet shards.

Writes models/<dataset>/{generator,critic}.pt (config embedded) and checkpoint.pt (resumed
when the run was interrupted), and dvclive metrics under reports/train/<dataset>/. With
`train.<dataset>.init_from` the networks start from models/<init_from>/.
"""

from pathlib import Path

import typer

from graspwgan.core.errors import ConfigError
from graspwgan.core.params import Params, dataset_key
from graspwgan.core.progress import console, make_progress, summary
from graspwgan.core.runner import run_app
from graspwgan.gan.batches import ShardDataset
from graspwgan.gan.heading import HeadingFrame
from graspwgan.gan.networks import DepthRange
from graspwgan.gan.trainer import train

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(dataset: str = "primitives", params: Path = Path("params.yaml")) -> None:
    p = Params.load(params)
    train_cfg, model_cfg, cam = p.train[dataset_key(dataset)], p.model, p.camera
    if train_cfg.init_from == dataset:
        raise ConfigError(f"train.{dataset}.init_from names the dataset itself")
    init_dir = Path("models") / train_cfg.init_from if train_cfg.init_from else None
    frame = HeadingFrame(train_cfg.frame, model_cfg.frame_table_margin, cam)
    data = ShardDataset(Path("data/shards") / dataset, train_cfg.batch_size, train_cfg.seed,
                        train_cfg.max_rows_in_memory, frame)
    out = Path("models") / dataset
    with make_progress() as progress:
        task = progress.add_task(f"train@{dataset}", total=train_cfg.epochs)

        def on_epoch(epoch: int, m: dict[str, float]) -> None:
            progress.update(task, completed=epoch, description=(
                f"train@{dataset} W={m['wasserstein']:.3f} GP={m['gradient_penalty']:.3f}"))

        result = train(data, model_cfg, train_cfg, DepthRange(cam.near, cam.far), out,
                       camera=cam, live_dir=Path("reports/train") / dataset,
                       init_dir=init_dir, on_epoch=on_epoch)
    console.print(result.note)
    last = result.history[-1]
    if result.epochs_run == 0:
        summary(f"train@{dataset}: checkpoint already complete ({len(result.history)} epochs), "
                f"final W={last['wasserstein']:.4f}; models re-exported → {out}")
        return
    summary(f"train@{dataset}: {data.num_rows} rows, {result.epochs_run} epochs in "
            f"{result.seconds:.0f} s ({result.samples_per_s:.0f} samples/s, data wait "
            f"{100 * result.data_wait_fraction:.1f}%), final W={last['wasserstein']:.4f} "
            f"→ {out}")


if __name__ == "__main__":
    run_app(app)
