"""Does the generator turn each grasp type with the box? Approach headings on boxes, GAN
against its labels.

On a box a grasp's heading matters: a side power wrap approaches along the long axis, palm
to an end face, and a wrap turned 30 degrees off closes on the corners. For every grasp type,
this takes the training boxes that carry a label of that type (and, apart, the test boxes),
renders each at seeded yaws, places the generator's grasp of that type at `--latents` seeded
latents (the type given, as the type draw hands it over: graspwgan.gan.networks) and measures
the heading of the palm's z axis in the box's frame, folded to [0, 45] degrees: 0 is square to
a face, 45 across a corner. The labels' own headings are measured the same way. Where the
generator learnt the type on boxes, its heading distribution follows the labels'; where it
did not, it spreads. No simulation:

    python benchmarks/bench_type_headings.py [--model models/primitives] [--latents 8]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from bench_type_choice import image_headings, placed_grasps
from scipy.spatial.transform import Rotation

from graspwgan.core.grasp import GRASP_TYPES, QUAT
from graspwgan.core.params import Params
from graspwgan.gan.sampling import load_generator
from graspwgan.objects.primitives import objects_from_table
from graspwgan.scene.depth import object_yaws, render_at_yaws

PERCENTILES = (50, 90)


def folded_headings(grasps: np.ndarray, yaws: np.ndarray) -> np.ndarray:
    """Degrees in [0, 45] between the palm z axis, seen from above in the box's frame, and the
    nearest face normal."""
    palm_z = (Rotation.from_euler("z", -yaws[:, None])
              * Rotation.from_quat(grasps[:, QUAT], scalar_first=True)).as_matrix()[:, :, 2]
    heading = np.degrees(np.arctan2(palm_z[:, 1], palm_z[:, 0])) % 90.0
    return np.minimum(heading, 90.0 - heading)


def gan_headings(generator, boxes: pd.DataFrame, grasp_type: int, latents: int,
                 p: Params) -> np.ndarray:
    """The folded headings of the generator's grasps of `grasp_type` on `boxes`, each box at
    a seeded yaw, at `latents` seeded latents."""
    objects = objects_from_table(boxes)
    yaws = object_yaws(len(objects), p.evaluate_primitives.seed)
    images = render_at_yaws(objects, yaws, p.camera)
    depth = torch.from_numpy(images.reshape(len(images), -1).astype(np.float32))
    with torch.inference_mode():
        features = generator.encode(depth)
    heading = image_headings(generator, depth)
    types = torch.eye(len(GRASP_TYPES))[np.full(len(objects), grasp_type)]
    out = []
    for seed in range(latents):
        z = np.random.default_rng(seed).uniform(-1, 1, (len(objects), generator.cfg.latent_dim))
        grasps = placed_grasps(generator, features, heading, types,
                               torch.from_numpy(z.astype(np.float32)))
        out.append(folded_headings(grasps, yaws))
    return np.concatenate(out)


def spread(values: np.ndarray) -> str:
    cells = ", ".join(f"p{q} {np.percentile(values, q):4.1f}" for q in PERCENTILES)
    return f"{cells}; within 10 deg {100 * np.mean(values < 10):3.0f} %"


def run(params: Path, model: Path, latents: int) -> None:
    p = Params.load(params)
    generator, _ = load_generator(model, sampling=p.sampling)
    objects = pd.read_parquet(Path("data/primitives/objects.parquet")).set_index(
        "object_id", drop=False)
    labels = pd.read_parquet(Path("data/labels/primitives.parquet"))
    boxes = objects[objects["shape"] == "box"]
    test = boxes[boxes["split"] == "test"]
    print(f"folded approach heading on boxes (deg; 0 square to a face, 45 across a corner), "
          f"{latents} latents per box")
    for t, name in enumerate(GRASP_TYPES):
        own = labels[(labels["grasp_type"] == t) & labels["object_id"].isin(boxes.index)]
        if own.empty:
            print(f"{name}: no labels on boxes")
            continue
        label_headings = folded_headings(np.stack(own["grasp"].to_numpy()), np.zeros(len(own)))
        trained = boxes.loc[own["object_id"].unique()]
        print(f"{name}: labels ({len(own)} on {len(trained)} training boxes) "
              f"{spread(label_headings)} | GAN on those boxes "
              f"{spread(gan_headings(generator, trained, t, latents, p))} | GAN on the "
              f"{len(test)} test boxes {spread(gan_headings(generator, test, t, latents, p))}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--model", type=Path, default=Path("models/primitives"))
    parser.add_argument("--latents", type=int, default=8)
    args = parser.parse_args()
    run(args.params, args.model, args.latents)


if __name__ == "__main__":
    main()
