"""The footprint heading frame: read off depth images, applied to grasps, kept by the model."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch
from scipy.spatial import ConvexHull, QhullError
from test_wgan import DEPTH, MODEL, TRAIN, write_toy_shards

from graspwgan.core.errors import ConfigError
from graspwgan.core.params import CameraConfig
from graspwgan.core.rotations import quat_about_z, quat_canonical, quat_mul, quat_to_mat, rot_z
from graspwgan.gan.batches import ShardDataset
from graspwgan.gan.heading import (
    HeadingFrame,
    footprint_heading,
    footprint_headings,
    half_turn_representative,
    turn_about_z,
)
from graspwgan.gan.networks import Generator, from_network_space, to_network_space
from graspwgan.gan.sampling import load_generator, sample_grasps
from graspwgan.gan.trainer import save_model, train
from graspwgan.scene.depth import object_points, render_depth
from graspwgan.scene.spec import PrimitiveObject

BOX = PrimitiveObject("box", "box", (0.09, 0.05, 0.08), mass=0.1, friction=1.0)
LYING = PrimitiveObject("cyl", "cylinder", (0.06, 0.06, 0.15), mass=0.1, friction=1.0)


def _angle_error(a: float, b: float, period: float = np.pi) -> float:
    return abs((a - b + period / 2) % period - period / 2)


def test_box_heading_is_its_long_side_modulo_a_half_turn(camera: CameraConfig) -> None:
    yaws = np.linspace(-np.pi, np.pi, 37)
    headings = [footprint_heading(render_depth(BOX, camera, y), camera, 0.004) for y in yaws]
    errors = np.degrees([_angle_error(h, y) for h, y in zip(headings, yaws, strict=True)])
    assert all(0.0 <= h < np.pi for h in headings)
    assert np.median(errors) < 0.5 and errors.max() < 6.0, errors  # 9 cm side: the long one


def test_repeated_images_are_read_once_with_the_same_headings(camera: CameraConfig) -> None:
    """A batch that repeats images (as every shard does) gets each image's own heading."""
    images = np.stack([render_depth(BOX, camera, y) for y in (0.3, 1.1, 2.0)])
    batch = images[[0, 1, 0, 2, 1, 1, 2]]
    alone = [footprint_heading(image, camera, 0.004) for image in batch]
    together = footprint_headings(batch, camera, 0.004)
    assert together.dtype == np.float32 and len(together) == 7
    assert np.array_equal(together, np.array(alone, dtype=np.float32))
    assert len(set(together.tolist())) == 3
    assert footprint_headings(images[:0], camera, 0.004).shape == (0,)


def _qhull_heading(depth: np.ndarray, cam: CameraConfig, margin: float) -> float:
    """The heading as the project first computed it, one Qhull hull per image: the oracle
    of the all-at-once hull."""
    points, keep = object_points(depth[None], cam, margin)
    xy = points[0][keep[0], :2]
    if len(xy) < 3:
        return 0.0
    try:
        hull = xy[ConvexHull(xy).vertices]
    except QhullError:
        return 0.0
    edges = np.roll(hull, -1, axis=0) - hull
    candidates = np.arctan2(edges[:, 1], edges[:, 0]) % (np.pi / 2)
    c, s = np.cos(candidates), np.sin(candidates)
    length, width = np.ptp(hull @ np.stack([c, s]), 0), np.ptp(hull @ np.stack([-s, c]), 0)
    best = int(np.argmin(length * width))
    return float((candidates[best] + (np.pi / 2 if width[best] > length[best] else 0)) % np.pi)


def test_all_at_once_headings_are_the_per_image_qhull_ones_bit_for_bit(
        camera: CameraConfig) -> None:
    """Random images (hundreds of points, a fan-shaped cloud), boxes, lying and standing
    cylinders (a round footprint: near-ties between rectangles) and spheres; and images with
    0, 1, 2 and collinear object pixels."""
    rng = np.random.default_rng(5)
    shapes = [BOX, LYING, PrimitiveObject("can", "cylinder", (0.07, 0.07, 0.1), 0.1, 1.0),
              PrimitiveObject("ball", "sphere", (0.06, 0.06, 0.06), 0.1, 1.0)]
    rendered = [render_depth(o, camera, y) for o in shapes for y in rng.uniform(-3, 3, 12)]
    sparse = np.full((4, 32 * 32), camera.far)
    sparse[1, 500], sparse[2, [500, 530]], sparse[3, 496:503] = 0.5, 0.5, 0.5
    images = np.concatenate([rng.uniform(camera.near, camera.far, (64, 32 * 32)),
                             np.stack(rendered).reshape(len(rendered), -1), sparse])
    expected = np.array([_qhull_heading(d, camera, 0.004) for d in images], dtype=np.float32)
    assert np.array_equal(footprint_headings(images, camera, 0.004), expected)


def test_rendered_test_primitives_headings_are_the_per_image_qhull_ones(
        camera: CameraConfig, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every fifth default test primitive at seeded yaws: round footprints among them tie
    (two rectangles as small to 1e-12; 17 of these 120), and where two or more are exactly as
    small the pick follows Qhull's vertex order (13 of them)."""
    from conftest import PARAMS

    from graspwgan.core.config import load_section
    from graspwgan.core.params import PrimitivesConfig
    from graspwgan.gan import heading
    from graspwgan.objects.primitives import objects_from_table, sample_primitives
    from graspwgan.scene.depth import object_yaws, render_at_yaws

    table = sample_primitives(load_section(PARAMS, "prep_primitives", PrimitivesConfig))
    objects = objects_from_table(table[table["split"] == "test"])[::5]
    images = render_at_yaws(objects, object_yaws(len(objects), 0), camera)
    ordered: list[int] = []
    cycles = heading._qhull_cycles
    monkeypatch.setattr(heading, "_qhull_cycles",
                        lambda depth, *a: ordered.append(len(depth)) or cycles(depth, *a))
    expected = np.array([_qhull_heading(d, camera, 0.004) for d in images], dtype=np.float32)
    assert np.array_equal(footprint_headings(images, camera, 0.004), expected)
    assert sum(ordered) > 0


def test_boxes_whose_ties_all_have_one_smallest_rectangle_get_their_headings(
        camera: CameraConfig) -> None:
    """The first 120 default test primitives are boxes: some tie (`_tied_angles`), but none
    has two rectangles exactly as small, so no image goes to Qhull's order. Their headings
    are the per-image Qhull ones (this batch once failed on the empty Qhull call)."""
    from conftest import PARAMS

    from graspwgan.core.config import load_section
    from graspwgan.core.params import PrimitivesConfig
    from graspwgan.objects.primitives import objects_from_table, sample_primitives
    from graspwgan.scene.depth import object_yaws, render_at_yaws

    table = sample_primitives(load_section(PARAMS, "prep_primitives", PrimitivesConfig))
    objects = objects_from_table(table[table["split"] == "test"])[:120]
    assert {o.shape for o in objects} == {"box"}
    images = render_at_yaws(objects, object_yaws(len(objects), 0), camera)
    expected = np.array([_qhull_heading(d, camera, 0.004) for d in images], dtype=np.float32)
    assert np.array_equal(footprint_headings(images, camera, 0.004), expected)
    points, kept = object_points(images[:0], camera, 0.004)
    assert points.shape == (0, camera.width * camera.height, 3) and kept.shape == points.shape[:2]


def test_box_heading_turns_with_the_box_whichever_side_is_longer(camera: CameraConfig) -> None:
    wide = dataclasses.replace(BOX, size=(0.05, 0.09, 0.08))
    heading = footprint_heading(render_depth(wide, camera, 0.7), camera, 0.004)
    assert _angle_error(heading, 0.7 + np.pi / 2) < np.radians(2.0)


def test_empty_image_has_heading_zero(camera: CameraConfig) -> None:
    assert footprint_heading(np.full((32, 32), camera.far), camera, 0.004) == 0.0


def test_turn_about_z_matches_the_rotation_helpers() -> None:
    rng = np.random.default_rng(0)
    grasps = rng.normal(size=(6, 11))
    grasps[:, 3:7] /= np.linalg.norm(grasps[:, 3:7], axis=1, keepdims=True)
    angles = rng.uniform(-np.pi, np.pi, 6)
    turned = turn_about_z(torch.tensor(grasps), torch.tensor(angles)).numpy()
    for g, a, t in zip(grasps, angles, turned, strict=True):
        assert np.allclose(t[:3], rot_z(a) @ g[:3])
        assert np.allclose(t[3:7], quat_canonical(quat_mul(quat_about_z(a), g[3:7])))
        assert np.array_equal(t[7:], g[7:])


def test_network_space_with_heading_round_trips() -> None:
    rng = np.random.default_rng(1)
    grasps = np.concatenate([rng.uniform(-0.1, 0.1, (8, 3)),
                             quat_canonical(rng.normal(size=(8, 4))),
                             np.eye(4)[rng.integers(0, 4, 8)]], axis=1)
    heading = torch.tensor(rng.uniform(0, np.pi, 8))
    net = to_network_space(torch.tensor(grasps), MODEL, heading)
    assert not torch.allclose(net, to_network_space(torch.tensor(grasps), MODEL))
    assert np.allclose(from_network_space(net, MODEL, heading).numpy(), grasps)


def test_footprint_generator_samples_turn_with_the_image_heading(camera: CameraConfig,
                                                                 tmp_path: Path) -> None:
    torch.manual_seed(0)
    world = Generator(MODEL, DEPTH)
    footprint = Generator(dataclasses.replace(MODEL, frame="footprint"), DEPTH, camera)
    footprint.load_state_dict(world.state_dict())
    save_model(footprint, "generator", tmp_path / "generator.pt", epochs=0)
    loaded, config = load_generator(tmp_path)
    assert loaded.frame == footprint.frame and config["camera"]["fovy_deg"] == camera.fovy_deg
    images = np.stack([render_depth(BOX, camera, 0.9), render_depth(LYING, camera, -0.4)])
    headings = loaded.frame.headings(images)
    assert abs(headings[0] - 0.9) < np.radians(2.0)
    turned = sample_grasps(loaded, images, n_per_image=5, seed=3)
    plain = sample_grasps(world, images, n_per_image=5, seed=3)
    for k in range(2):
        expect = turn_about_z(torch.tensor(plain[k]), torch.full((5,), float(headings[k])))
        assert np.allclose(turned[k], expect.numpy(), atol=1e-6)


def test_a_world_frame_model_file_without_camera_still_loads(tmp_path: Path) -> None:
    save_model(Generator(MODEL, DEPTH), "generator", tmp_path / "generator.pt", epochs=0)
    payload = torch.load(tmp_path / "generator.pt", weights_only=True)
    del payload["config"]["camera"], payload["config"]["model"]["frame"]
    torch.save(payload, tmp_path / "generator.pt")
    assert load_generator(tmp_path)[0].frame.kind == "world"


def test_footprint_frame_needs_a_camera() -> None:
    with pytest.raises(ValueError, match="camera"):
        Generator(dataclasses.replace(MODEL, frame="footprint"), DEPTH)


def test_streaming_reads_ahead_and_keeps_headings_without_changing_a_batch(
        camera: CameraConfig, tmp_path: Path) -> None:
    """Streaming reads the next epoch's first shard during the last one and measures each
    shard's headings once; every epoch's batches are still those of a fresh dataset, and
    equal to the in-memory dataset's rows."""
    shards = write_toy_shards(tmp_path / "toy", per_image=40, rows_per_shard=30)
    frame = HeadingFrame("footprint", 0.004, camera)
    streaming = ShardDataset(shards, 8, 0, 1, frame)
    assert streaming.streaming and len(streaming.paths) > 2
    for epoch in (0, 1, 2, 4):  # 3 skipped: the read-ahead of epoch 3 goes unused
        again = list(streaming.epoch(epoch))
        fresh = list(ShardDataset(shards, 8, 0, 1, frame).epoch(epoch))
        assert len(again) == len(fresh) == len(streaming)
        for a, b in zip(again, fresh, strict=True):
            for field in ("depth", "grasp", "labels", "heading"):
                assert np.array_equal(getattr(a, field), getattr(b, field)), (epoch, field)
            assert np.array_equal(a.heading, frame.headings(a.depth))


def test_training_reads_headings_with_the_datasets_frame(camera: CameraConfig,
                                                       tmp_path: Path) -> None:
    shards = write_toy_shards(tmp_path / "toy", per_image=40)
    cfg = dataclasses.replace(TRAIN, frame="footprint")
    frame = HeadingFrame("footprint", 0.004, camera)
    data = ShardDataset(shards, TRAIN.batch_size, 0, 10_000, frame)
    batch = next(iter(data.epoch(0)))
    assert batch.heading is not None
    assert np.array_equal(batch.heading, frame.headings(batch.depth))
    with pytest.raises(ValueError, match="headings"):
        train(ShardDataset(shards, TRAIN.batch_size, 0, 10_000), MODEL, cfg, DEPTH,
              tmp_path / "out", camera=camera)
    with pytest.raises(ConfigError, match="train.<dataset>.frame"):
        train(data, dataclasses.replace(MODEL, frame="footprint"), TRAIN, DEPTH,
              tmp_path / "out", camera=camera)
    train(data, MODEL, cfg, DEPTH, tmp_path / "out", camera=camera)
    assert load_generator(tmp_path / "out")[0].frame == frame


def test_a_grasp_and_its_half_turned_twin_share_one_representative() -> None:
    rng = np.random.default_rng(2)
    grasps = np.concatenate([rng.uniform(-0.1, 0.1, (50, 3)),
                             quat_canonical(rng.normal(size=(50, 4))),
                             np.eye(4)[rng.integers(0, 4, 50)]], axis=1)
    g = torch.tensor(grasps)
    twin = turn_about_z(g, torch.full((50,), np.pi))
    rep, rep_twin = half_turn_representative(g), half_turn_representative(twin)
    assert torch.allclose(rep, rep_twin)
    assert np.all(quat_to_mat(rep[:, 3:7].numpy())[:, 1, 2] >= 0)  # palm z into y >= 0
    is_self = torch.isclose(rep, g).all(1)
    assert is_self.any() and (~is_self).any()
    assert torch.allclose(rep[~is_self], twin[~is_self])


def test_rectangles_by_hull_size_are_those_of_all_hulls_padded_together() -> None:
    """Padding hulls in size classes (a sphere's outline: ~160 vertices, a box's: 6) picks the
    same rectangle, and flags the same near-ties, as padding every hull to the largest."""
    from graspwgan.gan.heading import _min_area_angles, _min_area_angles_by_size
    from graspwgan.gan.hulls import convex_hulls, pad_by_group

    rng = np.random.default_rng(11)
    sizes = rng.choice([3, 5, 8, 20, 60, 200], size=300)
    clouds = [rng.normal(size=(n, 2)) * rng.uniform(0.01, 0.1, 2) for n in sizes]
    circle = np.c_[np.cos(np.linspace(0, 2 * np.pi, 160, endpoint=False)),
                   np.sin(np.linspace(0, 2 * np.pi, 160, endpoint=False))] * 0.05
    square = np.array([[0.0, 0.0], [0.04, 0.0], [0.04, 0.04], [0.0, 0.04]])
    clouds += [circle, square, np.zeros((0, 2))]
    group = np.repeat(np.arange(len(clouds)), [len(c) for c in clouds])
    vertices, hull_of = convex_hulls(*np.vstack(clouds).T, group, len(clouds))
    angles, tied = _min_area_angles_by_size(vertices, hull_of, len(clouds))
    together = _min_area_angles(*pad_by_group(vertices, hull_of, len(clouds)))
    assert len(np.unique(np.bincount(hull_of, minlength=len(clouds)))) > 10  # many classes
    assert np.array_equal(angles, together.best)
    assert sorted(tied) == np.flatnonzero(together.tie).tolist()
    assert len(clouds) - 3 in tied and len(clouds) - 2 in tied  # the circle's and the square's
    for image, (area, angle) in tied.items():  # each tied hull's rectangles, edge by edge
        n = len(area)
        assert np.array_equal(area, together.area[image, :n])
        assert np.array_equal(angle, together.angle[image, :n])
