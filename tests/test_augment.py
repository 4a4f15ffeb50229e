"""Rotation augmentation and the Parquet shard contract."""

import dataclasses

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from graspwgan.core.grasp import make_grasp, rotate_grasps_about_z
from graspwgan.core.params import AugmentConfig
from graspwgan.core.rotations import quat_about_z, quat_conj, quat_mul, quat_to_mat
from graspwgan.data.augment import augment_objects, object_phase, rotation_angles
from graspwgan.data.labels import labels_table
from graspwgan.data.shards import (
    PUSHES_UNKNOWN,
    SHARD_SCHEMA,
    read_shard_arrays,
    validate_shards,
    write_shards,
)
from graspwgan.scene.depth import render_depth
from graspwgan.scene.spec import PrimitiveObject

BOX = PrimitiveObject("box-0", "box", (0.08, 0.05, 0.07), 0.1, 1.0)
BALL = PrimitiveObject("ball-0", "sphere", (0.06, 0.06, 0.06), 0.1, 1.0)


def _grasps(rng, n):
    return np.stack([
        make_grasp(rng.normal(scale=0.1, size=3), rng.normal(size=4), int(rng.integers(4)))
        for _ in range(n)
    ])


def _relative_pose(pos, quat, obj_pos, obj_quat):
    inv = quat_conj(obj_quat)
    rel_pos = quat_to_mat(inv) @ (pos - obj_pos)
    rel_q = quat_mul(inv, quat)
    return rel_pos, rel_q * np.sign(rel_q[0])


def test_rotated_grasp_relative_to_rotated_object_is_unchanged():
    rng = np.random.default_rng(0)
    grasps = _grasps(rng, 20)
    obj_pos = np.array([0.0, 0.0, BOX.rest_height])
    for theta in rotation_angles(16):
        rotated = rotate_grasps_about_z(grasps, theta)
        for g, r in zip(grasps, rotated, strict=True):
            p0, q0 = _relative_pose(g[:3], g[3:7], obj_pos, np.array([1.0, 0, 0, 0]))
            p1, q1 = _relative_pose(r[:3], r[3:7], obj_pos, quat_about_z(theta))
            np.testing.assert_allclose(p1, p0, atol=1e-9)
            np.testing.assert_allclose(q1, q0, atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(rotated[:, 3:7], axis=1), 1.0, atol=1e-12)
        assert np.all(rotated[:, 3] >= 0)
        np.testing.assert_array_equal(rotated[:, 7:], grasps[:, 7:])


def test_angles_are_uniform_over_half_open_circle():
    a = rotation_angles(16)
    assert a[0] == -np.pi and a[-1] < np.pi
    np.testing.assert_allclose(np.diff(a), 2 * np.pi / 16)
    b = np.sort(rotation_angles(16, 0.1))
    assert b[0] >= -np.pi and b[-1] < np.pi
    np.testing.assert_allclose(np.diff(b), 2 * np.pi / 16)
    np.testing.assert_allclose(b[0], -np.pi + 0.1)


def test_random_phase_covers_yaws_between_the_grid():
    cfg = AugmentConfig(rotations=16, rows_per_shard=10, phase="random", seed=0)
    phases = [object_phase(f"train-box-{i:05d}", 16, cfg) for i in range(200)]
    assert all(0 <= p < 2 * np.pi / 16 for p in phases)
    assert np.std(phases) > 0.1  # spread over the 22.5° gap, not one value
    assert object_phase("train-box-00007", 16, cfg) == phases[7]  # seeded by the id alone
    assert object_phase("x", 16, dataclasses.replace(cfg, phase="zero")) == 0.0


def _labels(rng):
    objs = [BOX, BALL]
    grasps = [_grasps(rng, 2), _grasps(rng, 3)]
    return objs, labels_table([o.object_id for o in objs], grasps,
                              [np.arange(len(g))[::-1] for g in grasps], "test")


def test_augment_rows_depth_and_shards(tmp_path, camera):
    rng = np.random.default_rng(1)
    objs, labels = _labels(rng)
    cfg = AugmentConfig(rotations=4, rows_per_shard=7, phase="random", seed=0)
    rows = augment_objects(objs, labels, camera, cfg, "toy", progress=False)
    assert len(rows) == (2 + 3) * 4
    # depth is re-rendered for the rotated object
    yaw = rotation_angles(4, object_phase("box-0", 4, cfg))[1]
    box_rows = [i for i, (o, r) in enumerate(zip(rows.object_id, rows.rotation, strict=True))
                if o == "box-0" and r == 1]
    assert rows.angle[box_rows[0]] == pytest.approx(yaw, abs=1e-6)
    np.testing.assert_allclose(rows.depth[box_rows[0]],
                               render_depth(BOX, camera, yaw).ravel(), atol=1e-6)
    paths = write_shards(rows, tmp_path / "shards", cfg.rows_per_shard)
    assert [p.name for p in paths] == ["train-00000.parquet", "train-00001.parquet",
                                       "train-00002.parquet"]
    assert [pq.read_metadata(p).num_rows for p in paths] == [7, 7, 6]
    assert pq.read_schema(paths[0]).equals(SHARD_SCHEMA, check_metadata=False)
    assert validate_shards(tmp_path / "shards") == 20
    back = read_shard_arrays(paths[0])
    np.testing.assert_allclose(back["grasp"], rows.grasp[:7])
    assert back["depth"].shape == (7, 1024)


def test_each_row_keeps_its_labels_pushes_outcome(tmp_path, camera):
    """Survived, failed and not run travel from the labels table to the shards unchanged."""
    objs, labels = _labels(np.random.default_rng(3))
    labels["pushes"] = pd.Series([True, False, None, True, False], dtype=object)
    cfg = AugmentConfig(rotations=2, rows_per_shard=100, phase="random", seed=0)
    rows = augment_objects(objs, labels, camera, cfg, "toy", progress=False)
    by_object = {"box-0": [1, 0], "ball-0": [PUSHES_UNKNOWN, 1, 0]}
    want = [code for o in ("box-0", "ball-0") for _ in range(2) for code in by_object[o]]
    assert rows.pushes.tolist() == want
    write_shards(rows, tmp_path / "shards", 100)
    assert read_shard_arrays(tmp_path / "shards" / "train-00000.parquet")["pushes"].tolist() == want


def test_non_finite_grasp_is_refused(tmp_path, camera):
    rng = np.random.default_rng(2)
    objs, labels = _labels(rng)
    cfg = AugmentConfig(2, 100, "random", 0)
    rows = augment_objects(objs, labels, camera, cfg, "toy", progress=False)
    rows.grasp[3, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        write_shards(rows, tmp_path / "shards", 100)
    assert not (tmp_path / "shards").exists()  # nothing half-written


def test_missing_shards_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="no shards"):
        validate_shards(tmp_path)
