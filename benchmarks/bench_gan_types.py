"""Does the GAN reproduce its labels' grasp-type mix on its own training images?

For the training images whose label set holds a given grasp type (default: the two-finger
pinch), compare the share of each type among the labels with the share among the GAN's samples
(the executed type: the argmax), and say how crisp the samples' types are (the median of
their largest type probability) and how many samples give the type any weight at all. A type
the labels hold but the samples never take has been dropped, not merely outvoted by argmax.
Needs a trained model and the augmented shards (`dvc repro train@primitives`):

    python benchmarks/bench_gan_types.py [--model models/primitives] [--type 0] [--images 120]
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import typer

from graspwgan.core.grasp import GRASP_TYPES, TYPE
from graspwgan.data.shards import shard_paths
from graspwgan.gan.sampling import load_generator, sample_grasps


def shares(types: np.ndarray) -> str:
    counts = np.bincount(np.asarray(types).ravel(), minlength=len(GRASP_TYPES))
    return " / ".join(f"{100 * c / counts.sum():.1f}" for c in counts)


def main(model: Path = Path("models/primitives"), shards: Path = Path("data/shards/primitives"),
         type_index: Annotated[int, typer.Option("--type", help="grasp type index")] = 0,
         images: int = 120, samples: int = 32, seed: int = 0) -> None:
    rows = pd.concat(pq.read_table(p, columns=["object_id", "rotation", "depth", "grasp_type"])
                     .to_pandas() for p in shard_paths(shards))
    holders = set(rows.object_id[rows.grasp_type == type_index])
    chosen = rows[rows.object_id.isin(holders)].drop_duplicates(["object_id", "rotation"])
    chosen = chosen.groupby("object_id").head(1).head(images)
    labels = rows.merge(chosen[["object_id", "rotation"]], on=["object_id", "rotation"])
    generator, _ = load_generator(model)
    probs = sample_grasps(generator, np.stack(chosen.depth.to_numpy()), n_per_image=samples,
                          seed=seed)[..., TYPE]
    name = GRASP_TYPES[type_index]
    print(f"type order: {', '.join(GRASP_TYPES)}")
    print(f"all training rows, label types %: {shares(rows.grasp_type.to_numpy())}")
    print(f"{len(chosen)} training images whose labels hold {name} ({len(holders)} objects):")
    print(f"  label types %: {shares(labels.grasp_type.to_numpy())}")
    print(f"  GAN sample types % ({samples} a image, argmax): {shares(probs.argmax(-1))}")
    print(f"  median largest type probability {np.median(probs.max(-1)):.3f}; samples giving "
          f"{name} more than 1 %: {100 * np.mean(probs[..., type_index] > 0.01):.1f} %")


if __name__ == "__main__":
    typer.run(main)
