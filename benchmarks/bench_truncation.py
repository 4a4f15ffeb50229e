"""Does a narrower latent lift the GAN's random sample? (the truncation trick, measured)

A GAN's samples near the centre of its latent are often its most typical ones (BigGAN's
truncation trick), so sampling z from a narrower box might trade diversity for success. This
draws one seeded z ~ U[-1,1]^n per Table 1 test object (the stage's objects and yaws), scales
it by each factor (0: every object's grasp at z = 0) and simulates the grasps under both
protocols. Needs the trained generator (`dvc repro train@primitives`):

    python benchmarks/bench_truncation.py [--scales 1 0.5 0]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index
from graspwgan.core.params import Params
from graspwgan.gan.sampling import load_generator, sample_grasps, types_to_one_hot
from graspwgan.objects.datasets import load_split
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import evaluate_trials


def run(params: Path, model: Path, scales: list[float], seed: int) -> None:
    """Print each scale's success under both protocols and its grasp types."""
    p = Params.load(params)
    generator, _ = load_generator(model)
    objects = load_split("primitives", "test")
    yaws = object_yaws(len(objects), p.evaluate_primitives.seed)
    images = render_at_yaws(objects, yaws, p.camera)
    z = np.random.default_rng(seed).uniform(-1, 1, (len(objects), 1, generator.cfg.latent_dim))
    for scale in scales:
        grasps = types_to_one_hot(sample_grasps(generator, images, z=(scale * z).astype(
            np.float32)))[:, 0]
        trials = evaluate_trials(objects, grasps, yaws, p.simulation, p.hand, progress=False)
        types = np.bincount(grasp_type_index(grasps), minlength=len(GRASP_TYPES))
        print(f"z × {scale:g}: holds {100 * trials['success'].mean():.1f} %, survives the "
              f"pushes {100 * trials['disturb_success'].mean():.1f} % of {len(objects)}; types "
              + ", ".join(f"{t} {n}" for t, n in zip(GRASP_TYPES, types, strict=True)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--model", type=Path, default=Path("models/primitives"))
    parser.add_argument("--scales", type=float, nargs="+", default=[1.0, 0.5, 0.0])
    parser.add_argument("--seed", type=int, default=7, help="of the latents")
    args = parser.parse_args()
    run(args.params, args.model, args.scales, args.seed)


if __name__ == "__main__":
    main()
