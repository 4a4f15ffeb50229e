"""Training curves from the DVCLive files the train stages write (one TSV per metric)."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from graspwgan.plots.canvas import pyplot, save_figure

# Drawn in this order when present; other metrics follow by name.
PREFERRED = ("wasserstein", "critic_loss", "generator_loss", "gradient_penalty",
             "best_of_many", "nearest_label", "samples_per_s", "data_wait_fraction")


def read_curves(metrics_dir: str | Path) -> dict[str, pd.DataFrame]:
    """Each `<metric>.tsv` under `metrics_dir` (DVCLive's plots/metrics) as (step, value)."""
    files = {p.stem: p for p in sorted(Path(metrics_dir).rglob("*.tsv"))}
    order = [n for n in PREFERRED if n in files] + sorted(set(files) - set(PREFERRED))
    return {name: pd.read_csv(files[name], sep="\t") for name in order}


def training_curves(metrics_dir: str | Path, path: str | Path, title: str) -> Path:
    """A grid of one panel per metric, against the training step (epoch)."""
    curves = read_curves(metrics_dir)
    if not curves:
        raise FileNotFoundError(f"no DVCLive metric files (*.tsv) under {metrics_dir}")
    plt = pyplot()
    cols = 4
    rows = math.ceil(len(curves) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.5 * rows), squeeze=False)
    for ax, (name, df) in zip(axes.ravel(), curves.items(), strict=False):
        ax.plot(df["step"], df[name], lw=1.2, color="tab:blue")
        ax.set_title(name.replace("_", " "), fontsize=9)
        ax.set_xlabel("epoch", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(curves):]:
        ax.axis("off")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
