import dataclasses

import numpy as np

from graspwgan.core.config import load_section
from graspwgan.core.params import PrimitivesConfig
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from tests.conftest import PARAMS


def _cfg(**kw) -> PrimitivesConfig:
    return dataclasses.replace(load_section(PARAMS, "prep_primitives", PrimitivesConfig), **kw)


def test_counts_splits_and_disjointness():
    cfg = _cfg(n_train=30, n_test_per_shape=7)
    df = sample_primitives(cfg)
    assert (df.split == "train").sum() == 30
    test = df[df.split == "test"]
    assert test.groupby("shape").size().to_dict() == {"box": 7, "cylinder": 7, "sphere": 7}
    keys = df[["shape", "size_x", "size_y", "size_z"]].apply(tuple, axis=1)
    assert keys.is_unique  # train and test disjoint, no repeats
    assert df.object_id.is_unique


def test_seeded_and_within_ranges():
    cfg = _cfg(n_train=60, n_test_per_shape=5)
    a, b = sample_primitives(cfg), sample_primitives(cfg)
    assert a.equals(b)
    assert not a.equals(sample_primitives(_cfg(n_train=60, n_test_per_shape=5, seed=1)))
    boxes = a[a["shape"] == "box"]
    lo, hi = cfg.box_edge
    assert boxes[["size_x", "size_y", "size_z"]].stack().between(lo - 1e-4, hi + 1e-4).all()
    spheres = a[a["shape"] == "sphere"]
    assert np.allclose(spheres.size_x, spheres.size_z)


def test_mass_from_density():
    cfg = _cfg(n_train=3, n_test_per_shape=1)
    df = sample_primitives(cfg)
    box = df[df["shape"] == "box"].iloc[0]
    assert np.isclose(box.mass, cfg.density * box.size_x * box.size_y * box.size_z)
    sphere = df[df["shape"] == "sphere"].iloc[0]
    assert np.isclose(sphere.mass, cfg.density * np.pi / 6 * sphere.size_x**3)
    objs = objects_from_table(df)
    assert objs[0].rest_height == df.iloc[0].size_z / 2


def test_test_split_does_not_depend_on_n_train():
    small = sample_primitives(_cfg(n_train=10, n_test_per_shape=5))
    large = sample_primitives(_cfg(n_train=400, n_test_per_shape=5))
    cols = ["object_id", "shape", "size_x", "size_y", "size_z"]
    assert small[small.split == "test"][cols].reset_index(drop=True).equals(
        large[large.split == "test"][cols].reset_index(drop=True))


def test_paper_scale_sizes_sample_quickly():
    df = sample_primitives(_cfg(n_train=6608, n_test_per_shape=1000))
    assert len(df) == 6608 + 3000 and df.object_id.is_unique
