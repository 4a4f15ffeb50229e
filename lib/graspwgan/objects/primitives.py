"""Seeded sampling of the geometric primitives (boxes, upright cylinders, spheres).

Sizes are drawn uniformly from the ranges in `params.yaml` (`primitives.*`), which span what
the Shadow hand can grasp and a little beyond, so some objects are hard. The test set is drawn
from a separate random stream and rejected if any object duplicates a training object.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from graspwgan.core.params import PrimitivesConfig
from graspwgan.scene.spec import SHAPES, PrimitiveObject

OBJECT_COLUMNS = ["object_id", "shape", "size_x", "size_y", "size_z", "mass", "friction", "split"]


def _volume(shape: str, size: np.ndarray) -> float:
    if shape == "box":
        return float(np.prod(size))
    if shape == "cylinder":
        return float(np.pi * (size[0] / 2) ** 2 * size[2])
    return float(4.0 / 3.0 * np.pi * (size[0] / 2) ** 3)


def _sample_size(rng: np.random.Generator, shape: str, cfg: PrimitivesConfig) -> np.ndarray:
    if shape == "box":
        return rng.uniform(*cfg.box_edge, size=3)
    if shape == "cylinder":
        d = rng.uniform(*cfg.cylinder_diameter)
        return np.array([d, d, rng.uniform(*cfg.cylinder_height)])
    d = rng.uniform(*cfg.sphere_diameter)
    return np.array([d, d, d])


def _draw(rng: np.random.Generator, shapes: list[str], split: str, cfg: PrimitivesConfig,
          taken: set[tuple]) -> list[dict]:
    rows = []
    for shape in shapes:
        size = _sample_size(rng, shape, cfg)
        while (shape, *size.tolist()) in taken:  # exact repeats are vanishingly rare
            size = _sample_size(rng, shape, cfg)
        taken.add((shape, *size.tolist()))
        rows.append({
            "object_id": f"{split}-{shape}-{len(rows):05d}",
            "shape": shape,
            "size_x": size[0], "size_y": size[1], "size_z": size[2],
            "mass": cfg.density * _volume(shape, size),
            "friction": cfg.friction,
            "split": split,
        })
    return rows


def sample_primitives(cfg: PrimitivesConfig) -> pd.DataFrame:
    """The objects table: `n_train` training objects (shapes in turn) and a disjoint test set.

    The test set is drawn first, from its own random stream, so it is the same whatever
    `n_train` is: results of profiles with more training objects stay comparable.
    """
    seeds = np.random.SeedSequence(cfg.seed).spawn(2)
    rng_train, rng_test = (np.random.default_rng(s) for s in seeds)
    taken: set[tuple] = set()
    test_shapes = [s for s in SHAPES for _ in range(cfg.n_test_per_shape)]
    test = _draw(rng_test, test_shapes, "test", cfg, taken)
    train_shapes = [SHAPES[i % len(SHAPES)] for i in range(cfg.n_train)]
    train = _draw(rng_train, train_shapes, "train", cfg, taken)
    df = pd.DataFrame(train + test, columns=OBJECT_COLUMNS)
    return df.astype({"size_x": "float64", "size_y": "float64", "size_z": "float64"})


def objects_from_table(df: pd.DataFrame) -> list[PrimitiveObject]:
    """PrimitiveObject instances from rows of the objects table."""
    missing = set(OBJECT_COLUMNS) - set(df.columns)
    if missing:
        raise ValueError(f"objects table lacks columns {sorted(missing)}")
    return [
        PrimitiveObject(
            object_id=r.object_id, shape=r.shape,
            size=(float(r.size_x), float(r.size_y), float(r.size_z)),
            mass=float(r.mass), friction=float(r.friction),
        )
        for r in df.itertuples(index=False)
    ]
