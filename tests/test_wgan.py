"""Conditional WGAN-GP: penalty, output contract, learning a toy conditional set, resuming."""

from __future__ import annotations

import dataclasses
import inspect
import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import torch
import yaml
from conftest import PARAMS, REPO
from typer.testing import CliRunner

from graspwgan.cli import app, sample
from graspwgan.core.atomic import output_set
from graspwgan.core.config import load_section
from graspwgan.core.errors import ConfigError
from graspwgan.core.grasp import make_grasp, validation_error
from graspwgan.core.params import ModelConfig, Params, SamplingConfig, TrainConfig
from graspwgan.core.rotations import quat_about_z
from graspwgan.data.shards import ShardRows, write_shards
from graspwgan.gan.batches import ShardDataError, ShardDataset
from graspwgan.gan.networks import (
    DepthRange,
    Generator,
    from_network_space,
    quantile_types,
    weighted,
)
from graspwgan.gan.sampling import load_generator, sample_grasps, types_to_one_hot
from graspwgan.gan.trainer import (
    build_state,
    check_label_choice,
    generator_step,
    gradient_penalty,
    grasp_distance,
    network_labels,
    save_model,
    train,
)

DEPTH = DepthRange(0.05, 1.0)
MODEL = ModelConfig(latent_dim=2, conv_channels=(4, 8), depth_features=16,
                    generator_hidden=(32, 32), critic_hidden=(32, 32), leaky_slope=0.2,
                    position_center=(0.0, 0.0, 0.12), position_half_extent=(0.25, 0.25, 0.25),
                    grasp_points=((0.041, -0.072, 0.117), (0.039, -0.077, 0.123),
                                  (0.034, -0.081, 0.127), (0.01, -0.084, 0.06)),
                    frame_table_margin=0.004)
# the paper's recipe, small: world frame, no distance terms, no decay or weight average
TRAIN = TrainConfig(epochs=1, batch_size=32, lr=1e-4, beta1=0.5, beta2=0.9, n_critic=5,
                    gp_lambda=10.0, seed=0, device="cpu", checkpoint_every=1,
                    max_rows_in_memory=10_000, threads=2, lr_decay="none", ema_decay=0.0,
                    bn_batches=50, symmetry="none", frame="world", best_of_many_weight=0.0,
                    nearest_label_weight=0.0, type_mix_weight=0.0, samples_per_image=8,
                    pose_labels="all", type_labels="all", survival_head=False,
                    init_from="")
CENTRES = np.array([[0.15, 0.0, 0.10], [-0.15, 0.05, 0.15]])


def toy_images() -> np.ndarray:
    """Two clearly different depth images: an empty scene, and a near block on the left."""
    empty = np.full((32, 32), DEPTH.far, np.float32)
    block = empty.copy()
    block[8:24, 4:16] = 0.3
    return np.stack([empty.ravel(), block.ravel()])


def write_toy_shards(out: Path, per_image: int = 128, rows_per_shard: int = 100,
                     seed: int = 0, modes: tuple[tuple[float, float, float], ...] = ((0, 0, 0),),
                     mode_types: tuple[int, ...] | None = None,
                     mode_pushes: tuple[int, ...] | None = None) -> Path:
    """Image k's grasps cluster around CENTRES[k] (σ = 1 cm), with their own rotation and type.

    With several `modes`, the grasps of each image take turns among CENTRES[k] + each offset;
    each turn is one rotation of object `toy<k>`, so its label set holds one grasp per mode.
    With `mode_types`, mode j's grasps are of type mode_types[j] (else image k's are 3k); with
    `mode_pushes`, their pushes outcome is mode_pushes[j] (else not run).
    """
    rng = np.random.default_rng(seed)
    images, grasps, labels, ids, rotations = [], [], [], [], []
    for k, centre in enumerate(CENTRES):
        for i in range(per_image):
            quat = quat_about_z(k * np.pi / 2 + rng.normal(0, 0.05))
            position = centre + np.asarray(modes[i % len(modes)]) + rng.normal(0, 0.01, 3)
            kind = 3 * k if mode_types is None else mode_types[i % len(modes)]
            grasps.append(make_grasp(position, quat, kind))
            images.append(toy_images()[k])
            labels.append(kind)
            ids.append(f"toy{k}")
            rotations.append(i // len(modes))
    n = len(grasps)
    rows = ShardRows(
        object_id=ids, dataset=["toy"] * n,
        rotation=np.array(rotations, np.int16), angle=np.zeros(n, np.float32),
        depth=np.array(images, np.float32), grasp=np.array(grasps, np.float32),
        grasp_type=np.array(labels, np.int8), source=["test"] * n,
        pushes=None if mode_pushes is None else np.resize(np.array(mode_pushes, np.int8), n))
    write_shards(rows, out, rows_per_shard)
    return out


@pytest.fixture(scope="module")
def toy_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_toy_shards(tmp_path_factory.mktemp("shards") / "toy")


def dataset(path: Path, cfg: TrainConfig) -> ShardDataset:
    return ShardDataset(path, cfg.batch_size, cfg.seed, cfg.max_rows_in_memory)


def test_gradient_penalty_closed_form_for_linear_critic() -> None:
    gen = torch.Generator().manual_seed(3)
    w = torch.randn(11, generator=gen, dtype=torch.float64)
    real, fake = (torch.randn(64, 11, generator=gen, dtype=torch.float64) for _ in range(2))
    alpha = torch.rand(64, 1, generator=gen, dtype=torch.float64)
    gp = gradient_penalty(lambda x: x @ w, real, fake, alpha, 10.0)
    assert gp.item() == pytest.approx(10.0 * (w.norm().item() - 1.0) ** 2, rel=1e-12)


def test_generated_grasps_obey_contract(tmp_path: Path) -> None:
    torch.manual_seed(0)
    generator = Generator(MODEL, DEPTH)
    save_model(generator, "generator", tmp_path / "generator.pt", epochs=0)
    loaded, config = load_generator(tmp_path)
    depth = np.random.default_rng(0).uniform(0.0, 1.5, (7, 32, 32))
    grasps = sample_grasps(loaded, depth, n_per_image=9, seed=1)
    assert grasps.shape == (7, 9, 11) and config["model"]["latent_dim"] == 2
    assert np.allclose(np.linalg.norm(grasps[..., 3:7], axis=-1), 1.0, atol=1e-9)
    assert np.all(grasps[..., 3] >= 0)
    assert np.all(grasps[..., 7:] >= 0) and np.allclose(grasps[..., 7:].sum(-1), 1.0, atol=1e-5)
    assert all(validation_error(g) is None for g in types_to_one_hot(grasps).reshape(-1, 11))
    assert np.array_equal(grasps, sample_grasps(loaded, depth.reshape(7, -1), 9, seed=1))
    grid = np.stack(np.meshgrid(np.linspace(-1, 1, 3), np.linspace(-1, 1, 3)), -1).reshape(-1, 2)
    assert sample_grasps(loaded, depth[:2], z=grid).shape == (2, 9, 11)
    with pytest.raises(ValueError, match="shape"):
        sample_grasps(loaded, depth[:, :16], 2)


def _mean_distances(generator: Generator) -> np.ndarray:
    """dist[k, j]: mean distance of image k's sampled positions to cluster centre j."""
    positions = sample_grasps(generator.eval(), toy_images(), n_per_image=200, seed=5)[..., :3]
    return np.linalg.norm(positions[:, :, None, :] - CENTRES[None, None], axis=-1).mean(1)


def test_training_moves_samples_to_their_own_cluster(toy_dir: Path, tmp_path: Path) -> None:
    # lr 1e-3 (not the paper's 1e-4) so that ~640 critic steps suffice; a few seconds on 2 cores.
    cfg = dataclasses.replace(TRAIN, epochs=80, lr=1e-3)
    # One grasp point for all types: a sample of the wrong type is then not also ~7 cm off.
    model = dataclasses.replace(MODEL, grasp_points=(MODEL.grasp_points[0],) * 4)
    torch.manual_seed(cfg.seed)
    before = _mean_distances(Generator(model, DEPTH))
    train(dataset(toy_dir, cfg), model, cfg, DEPTH, tmp_path)
    after = _mean_distances(load_generator(tmp_path)[0])
    # Bounds with a margin over what training gives across seeds and machines' floats: over
    # seeds 0-5 at 1 and 2 torch threads, own/other was at most 0.49 and the mean own distance
    # at most 0.53 x the untrained one (an earlier bound tuned to one run, own < 0.5 x before
    # per image, failed on another machine; per image it ranged 0.07-1.8 over those seeds).
    own, other = np.diag(after), np.diag(after[::-1])
    assert np.all(own < 0.65 * other), after
    assert own.mean() < 0.7 * np.diag(before).mean(), (before, after)
    assert not np.any(np.diag(before) < 0.65 * np.diag(before[::-1]))  # untrained: ratio ~1


def test_grasp_distance_terms() -> None:
    a = torch.tensor(make_grasp((0.1, 0.0, 0.1), quat_about_z(0.0), 0), dtype=torch.float64)
    moved, turned, flipped, retyped = (a.clone() for _ in range(4))
    moved[:3] += torch.tensor([0.3, 0.4, 0.0], dtype=torch.float64)
    turned[3:7] = torch.tensor(quat_about_z(np.pi / 3))
    flipped[3:7] = -a[3:7]
    retyped[7:] = torch.tensor([0.0, 0.0, 0.5, 0.5], dtype=torch.float64)
    assert grasp_distance(a, a).item() == pytest.approx(0.0, abs=1e-3)
    assert grasp_distance(a, flipped).item() == pytest.approx(0.0, abs=1e-3)  # one rotation
    assert grasp_distance(a, moved).item() == pytest.approx(0.5, abs=1e-3)
    assert grasp_distance(a, turned).item() == pytest.approx(np.sin(np.pi / 6), abs=1e-3)
    assert grasp_distance(a, retyped).item() == pytest.approx(1.0, abs=1e-3)


def test_best_of_many_term_pulls_the_nearest_sample_to_the_label(toy_dir: Path) -> None:
    cfg = dataclasses.replace(TRAIN, lr=1e-3, best_of_many_weight=5.0, samples_per_image=4)
    state = build_state(MODEL, cfg, DEPTH, torch.device("cpu"))
    batch = next(iter(dataset(toy_dir, cfg).epoch(0)))
    depth = torch.from_numpy(batch.depth)
    labels = network_labels(batch, MODEL, cfg, torch.device("cpu"))
    first = last = generator_step(state, depth, labels, cfg)["best_of_many"]
    for _ in range(60):
        last = generator_step(state, depth, labels, cfg)["best_of_many"]
    assert last < 0.3 * first, (first, last)
    assert generator_step(state, depth, labels, TRAIN).keys() == {"generator_loss"}  # paper


@pytest.mark.parametrize("in_memory", [True, False])
def test_batches_carry_each_images_label_set(tmp_path: Path, in_memory: bool) -> None:
    offsets = ((0.0, -0.1, 0.0), (0.0, 0.1, 0.0))
    shards = write_toy_shards(tmp_path / "modes", per_image=40, rows_per_shard=30, modes=offsets)
    data = ShardDataset(shards, 8, 0, 10_000 if in_memory else 1)
    batches = list(data.epoch(0))
    assert data.label_set_size == 2 and len(batches) == len(data)
    labels = np.concatenate([b.labels for b in batches])
    assert np.array_equal(labels[:, 0], np.concatenate([b.grasp for b in batches]))
    gap = np.abs(labels[:, 1, 1] - labels[:, 0, 1])  # y of the other mode's grasp
    # 30-row shards split some pairs: those rows repeat their own grasp
    assert np.mean(np.abs(gap - 0.2) < 0.06) > 0.9 and np.all((gap < 0.06) | (gap > 0.14))


def test_best_of_many_training_keeps_two_modes_apart(tmp_path: Path) -> None:
    """Grasps of each image in two modes 20 cm apart: samples land on the modes, not between
    them as a regression to the label would put them."""
    offsets = ((0.0, -0.1, 0.0), (0.0, 0.1, 0.0))
    shards = write_toy_shards(tmp_path / "modes", modes=offsets)
    cfg = dataclasses.replace(TRAIN, epochs=80, lr=1e-3, best_of_many_weight=5.0,
                              nearest_label_weight=5.0, samples_per_image=8)
    model = dataclasses.replace(MODEL, grasp_points=(MODEL.grasp_points[0],) * 4)
    train(dataset(shards, cfg), model, cfg, DEPTH, tmp_path / "out")
    positions = sample_grasps(load_generator(tmp_path / "out")[0].eval(), toy_images(),
                              n_per_image=200, seed=5)[..., :3]
    modes = CENTRES[:, None, None] + np.array(offsets)[None, None]  # (image, 1, mode, 3)
    to_mode = np.linalg.norm(positions[:, :, None] - modes, axis=-1)  # (image, sample, mode)
    nearest = to_mode.argmin(-1)
    assert np.median(to_mode.min(-1)) < 0.05, np.median(to_mode.min(-1))  # midpoint: 0.1
    assert np.all((nearest == 0).mean(1) > 0.2) and np.all((nearest == 1).mean(1) > 0.2)


def distances_to_two_modes_one_pushed_loose(tmp_path: Path, **train_changes) -> np.ndarray:
    """(image, sample, mode) distances of 200 samples per toy image to two modes of one type
    20 cm apart, after training with both distance terms and `train_changes`, where mode 1's
    labels failed the pushes."""
    offsets = ((0.0, -0.1, 0.0), (0.0, 0.1, 0.0))
    shards = write_toy_shards(tmp_path / "modes", modes=offsets, mode_types=(0, 0),
                              mode_pushes=(1, 0))
    cfg = dataclasses.replace(TRAIN, epochs=80, lr=1e-3, best_of_many_weight=5.0,
                              nearest_label_weight=5.0, samples_per_image=8, **train_changes)
    model = dataclasses.replace(MODEL, grasp_points=(MODEL.grasp_points[0],) * 4)
    train(dataset(shards, cfg), model, cfg, DEPTH, tmp_path / "out")
    positions = sample_grasps(load_generator(tmp_path / "out")[0].eval(), toy_images(),
                              n_per_image=200, seed=5)[..., :3]
    modes = CENTRES[:, None, None] + np.array(offsets)[None, None]
    return np.linalg.norm(positions[:, :, None] - modes, axis=-1)


def test_pose_labels_pushes_learns_only_the_mode_whose_labels_survived(tmp_path: Path) -> None:
    """As above, but mode 1's labels failed the pushes: with `pose_labels: pushes` the critic
    and the distance terms see mode 0 alone, so the samples land there."""
    to_mode = distances_to_two_modes_one_pushed_loose(tmp_path, pose_labels="pushes")
    assert np.all((to_mode.argmin(-1) == 0).mean(1) > 0.9), (to_mode.argmin(-1) == 0).mean(1)
    assert np.median(to_mode[..., 0]) < 0.05, np.median(to_mode[..., 0])


def test_type_mix_nll_is_the_cross_entropy_of_the_label_types() -> None:
    from graspwgan.gan.trainer import type_mix_nll

    samples = torch.tensor([[[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 1.0, 0, 0], [0, 1.0, 0, 0]]])
    own = torch.tensor([[1.0, 0, 0, 0]])
    assert type_mix_nll(samples, own).item() == pytest.approx(-np.log(0.25), abs=1e-5)
    dropped = torch.tensor([[[0, 1.0, 0, 0]] * 4]).requires_grad_()
    type_mix_nll(dropped, own).backward()
    assert dropped.grad[..., 0].abs().min() > 1.0  # a dropped type still gets a pull


def test_type_mix_term_has_weight_only_when_asked(toy_dir: Path) -> None:
    cfg = dataclasses.replace(TRAIN, type_mix_weight=1.0, samples_per_image=4)
    state = build_state(MODEL, cfg, DEPTH, torch.device("cpu"))
    batch = next(iter(dataset(toy_dir, cfg).epoch(0)))
    depth = torch.from_numpy(batch.depth)
    labels = network_labels(batch, MODEL, cfg, torch.device("cpu"))
    losses = generator_step(state, depth, labels, cfg)
    assert losses.keys() == {"generator_loss", "type_mix"} and losses["type_mix"] > 0
    assert generator_step(state, depth, labels, TRAIN).keys() == {"generator_loss"}  # paper


def test_quantile_types_split_z1_by_the_type_probabilities() -> None:
    probs = torch.tensor([[0.1, 0.2, 0.3, 0.4]])
    z = torch.tensor([[-1.0, 0.5], [-0.7, 0.5], [0.0, -0.3], [0.999, 0.0]])
    types, pose_z = quantile_types(probs.expand(4, -1), z)
    assert types.argmax(1).tolist() == [0, 1, 2, 3]
    assert torch.allclose(pose_z[:, 1], z[:, 1])  # the other latents pass through
    # u = 0.15 lies a quarter into type 1's interval [0.1, 0.3): z_1 -> -0.5
    assert pose_z[1, 0].item() == pytest.approx(-0.5, abs=1e-6)
    grid = torch.stack([torch.linspace(-1, 1, 10_001), torch.zeros(10_001)], dim=1)
    types, pose_z = quantile_types(probs.expand(len(grid), -1), grid)
    assert torch.allclose(types.mean(0), probs[0], atol=1e-3)
    for t in range(4):  # given the type, z_1 is again uniform over [-1, 1]
        within = pose_z[types[:, t] == 1, 0]
        assert within.min() < -0.99 and within.max() > 0.99
        assert abs(within.mean().item()) < 0.01


def test_a_type_head_learns_each_images_types_and_places_each_type_at_its_own_mode(
        tmp_path: Path) -> None:
    """Each image's labels: two modes 20 cm apart, each of its own type (two-finger, power).
    The head gives both types their share, and each type's samples land on its own mode."""
    offsets = ((0.0, -0.1, 0.0), (0.0, 0.1, 0.0))
    shards = write_toy_shards(tmp_path / "typed", modes=offsets, mode_types=(0, 3))
    cfg = dataclasses.replace(TRAIN, epochs=60, lr=1e-3, best_of_many_weight=5.0,
                              nearest_label_weight=5.0, type_mix_weight=1.0)
    model = dataclasses.replace(MODEL, grasp_points=(MODEL.grasp_points[0],) * 4,
                                type_from="head")
    train(dataset(shards, cfg), model, cfg, DEPTH, tmp_path / "out")
    generator = load_generator(tmp_path / "out")[0]
    grasps = sample_grasps(generator, toy_images(), n_per_image=200, seed=5)
    kinds = grasps[..., 7:].argmax(-1)
    assert np.all(grasps[..., 7:].max(-1) == 1.0)  # one-hot: the head's draw, not a softmax
    modes = CENTRES[:, None, None] + np.array(offsets)[None, None]  # (image, 1, mode, 3)
    to_mode = np.linalg.norm(grasps[..., None, :3] - modes, axis=-1)  # (image, sample, mode)
    for image in range(2):
        for mode, kind in enumerate((0, 3)):
            mine = kinds[image] == kind
            assert 0.25 < mine.mean() < 0.75, (image, kind, mine.mean())
            assert np.median(to_mode[image, mine, mode]) < 0.05, (image, kind)


def test_type_labels_pushes_teaches_the_surviving_type_and_the_poses_of_all(
        tmp_path: Path) -> None:
    """As above, but only mode 0's labels survived the pushes. With `type_labels: pushes` the
    head draws mode 0's type, and a grasp of the other type, asked for, still lands on mode 1:
    the pose is learnt from every label."""
    offsets = ((0.0, -0.1, 0.0), (0.0, 0.1, 0.0))
    shards = write_toy_shards(tmp_path / "typed", modes=offsets, mode_types=(0, 3),
                              mode_pushes=(1, 0))
    cfg = dataclasses.replace(TRAIN, epochs=120, lr=1e-3, best_of_many_weight=5.0,
                              nearest_label_weight=5.0, type_mix_weight=1.0,
                              type_labels="pushes")  # 60 epochs: one image's modes not yet met
    model = dataclasses.replace(MODEL, grasp_points=(MODEL.grasp_points[0],) * 4,
                                type_from="head")
    train(dataset(shards, cfg), model, cfg, DEPTH, tmp_path / "out")
    generator = load_generator(tmp_path / "out")[0]
    drawn = sample_grasps(generator, toy_images(), n_per_image=200, seed=5)
    assert np.all((drawn[..., 7:].argmax(-1) == 0).mean(-1) > 0.9)  # mode 0's type
    depth = torch.from_numpy(np.repeat(toy_images(), 200, axis=0))
    z = torch.rand(len(depth), 2, generator=torch.Generator().manual_seed(5)) * 2 - 1
    with torch.inference_mode():
        net = generator.decode_typed(z, generator.encode(depth), torch.eye(4)[[3] * len(z)])
        power = from_network_space(net, generator.cfg).numpy().reshape(2, 200, 11)
    to_mode_1 = np.linalg.norm(power[..., :3] - (CENTRES + offsets[1])[:, None], axis=-1)
    assert np.all(np.median(to_mode_1, axis=1) < 0.05), np.median(to_mode_1, axis=1)  # apart: 0.2


@pytest.mark.parametrize("choice, message", [
    ({"type_mix_weight": 1.0, "type_labels": "pushes"}, "type_labels is 'pushes'"),
    ({"nearest_label_weight": 5.0, "pushes_margin": 0.5}, "pushes_margin is 0.5")])
def test_label_choices_refuse_labels_never_pushed(toy_dir: Path, choice: dict,
                                                  message: str) -> None:
    cfg = dataclasses.replace(TRAIN, **choice)
    with pytest.raises(ShardDataError, match=f"{message} but 256 of the 256"):
        check_label_choice(dataset(toy_dir, cfg), cfg)


def test_pushes_margin_sends_samples_to_the_label_that_survived(tmp_path: Path) -> None:
    """Two modes of one type, mode 1's labels failed the pushes. Without a margin the nearest-
    label term pulls each sample to whichever mode is nearer (about 0.4 of them land on mode 0
    in this toy); with one, a failed label counts as farther, so most samples go to mode 0,
    and they still land on a mode, not between the two."""
    to_mode = distances_to_two_modes_one_pushed_loose(tmp_path, pushes_margin=0.5)
    assert np.all((to_mode.argmin(-1) == 0).mean(1) > 0.6), (to_mode.argmin(-1) == 0).mean(1)
    assert np.median(to_mode.min(-1)) < 0.06, np.median(to_mode.min(-1))  # midpoint: 0.1


def test_a_row_of_no_weight_is_left_out_even_where_its_term_is_infinite() -> None:
    """An image none of whose labels survived the pushes has no label to be near: its nearest-
    label distance is infinite, and must neither poison the mean nor its gradient."""
    from graspwgan.gan.trainer import weighted_mean

    values = torch.tensor([[1.0, 3.0], [torch.inf, torch.inf]], requires_grad=True)
    mean = weighted_mean(values, torch.tensor([1.0, 0.0]))
    mean.backward()
    assert mean.item() == 2.0 and torch.isfinite(values.grad).all()
    assert weighted_mean(values.detach()[:1], None).item() == 2.0


def test_rows_of_no_weight_do_not_teach_the_type() -> None:
    from graspwgan.gan.trainer import type_mix_nll

    samples = torch.tensor([[[0.5, 0.5, 0, 0]], [[0.9, 0.1, 0, 0]]])
    own = torch.tensor([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
    nll = type_mix_nll(samples, own, torch.tensor([1.0, 0.0]))
    assert nll.item() == pytest.approx(-np.log(0.5), abs=1e-6)
    assert type_mix_nll(samples, own, torch.zeros(2)).item() == 0.0


def test_type_temperature_and_weights_shape_the_drawn_types(tmp_path: Path) -> None:
    """The types drawn follow p ** (1 / T) * w, renormalised; T = 1 with equal weights is the
    head's own p, and a type the head gives no mass gets none whatever its weight."""
    torch.manual_seed(0)
    generator = Generator(dataclasses.replace(MODEL, type_from="head"), DEPTH)
    with torch.no_grad():
        generator.type_head.bias.copy_(torch.tensor([0.0, 1.0, 2.0, 0.5]))
    save_model(generator, "generator", tmp_path / "generator.pt", epochs=0)
    image = toy_images()[1:]
    with torch.inference_mode():
        p = generator.eval().type_probs(generator.encode(torch.from_numpy(image)))[0].numpy()
    for t, w in ((1.0, (1.0, 1.0, 1.0, 1.0)), (0.5, (1.0, 1.0, 1.0, 1.0)),
                 (1.0, (0.1, 0.3, 0.2, 0.5)), (0.5, (0.1, 0.3, 0.2, 0.5))):
        loaded = load_generator(tmp_path, sampling=SamplingConfig(t, w))[0]
        kinds = sample_grasps(loaded, image, n_per_image=20_000, seed=3)[0, :, 7:].argmax(-1)
        want = p ** (1 / t) * np.array(w) / (p ** (1 / t) * np.array(w)).sum()
        assert np.allclose(np.bincount(kinds, minlength=4) / 20_000, want, atol=0.01), (t, w)
    assert np.array_equal(sample_grasps(load_generator(tmp_path)[0], image, 50, seed=1),
                          sample_grasps(load_generator(tmp_path, sampling=SamplingConfig(
                              1.0, (2.0, 2.0, 2.0, 2.0)))[0], image, 50, seed=1))
    none = weighted(torch.tensor([[0.0, 0.5, 0.5, 0.0]]), (1.0, 1.0, 1.0, 100.0))
    assert none[0, 3].item() == 0.0 and none.sum().item() == pytest.approx(1.0)


def test_a_type_head_needs_the_type_term_that_trains_it() -> None:
    model = dataclasses.replace(MODEL, type_from="head")
    with pytest.raises(ConfigError, match="type_mix_weight"):
        build_state(model, TRAIN, DEPTH, torch.device("cpu"))


def test_resume_continues_bit_for_bit(toy_dir: Path, tmp_path: Path) -> None:
    two = dataclasses.replace(TRAIN, epochs=2)
    train(dataset(toy_dir, two), MODEL, two, DEPTH, tmp_path / "straight")
    first = train(dataset(toy_dir, TRAIN), MODEL, TRAIN, DEPTH, tmp_path / "resumed",
                  live_dir=tmp_path / "live")
    second = train(dataset(toy_dir, two), MODEL, two, DEPTH, tmp_path / "resumed",
                   live_dir=tmp_path / "live")
    assert first.resumed_from is None and second.resumed_from == 1 and second.epochs_run == 1
    for name in ("generator.pt", "critic.pt"):
        a = torch.load(tmp_path / "straight" / name, weights_only=True)["state_dict"]
        b = torch.load(tmp_path / "resumed" / name, weights_only=True)["state_dict"]
        assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a), name
    metrics = json.loads((tmp_path / "live" / "metrics.json").read_text())
    assert metrics["step"] == 1 and "wasserstein" in metrics["train"]
    tsv = tmp_path / "live" / "plots" / "metrics" / "train" / "critic_loss.tsv"
    assert len(tsv.read_text().splitlines()) == 3  # header + 2 epochs


def test_a_failed_stage_keeps_the_old_training_curves(toy_dir: Path, tmp_path: Path) -> None:
    """DVCLive writes beside the curves while training runs; they land with the stage's other
    outputs, so a stage that fails later leaves the old curves beside the old models."""
    live = tmp_path / "live"
    train(dataset(toy_dir, TRAIN), MODEL, TRAIN, DEPTH, tmp_path / "first", live_dir=live)
    before = {p: p.read_bytes() for p in live.rglob("*") if p.is_file()}
    watched: list[bool] = []

    def watch(epoch: int, _: dict) -> None:
        watched.append((tmp_path / ".live.running" / "metrics.json").is_file())

    two = dataclasses.replace(TRAIN, epochs=2)
    with pytest.raises(RuntimeError, match="a later output"), output_set():
        train(dataset(toy_dir, two), MODEL, two, DEPTH, tmp_path / "second", live_dir=live,
              on_epoch=watch)
        raise RuntimeError("a later output failed")
    assert watched == [True, True]
    assert {p: p.read_bytes() for p in live.rglob("*") if p.is_file()} == before
    with output_set():
        train(dataset(toy_dir, two), MODEL, two, DEPTH, tmp_path / "second", live_dir=live)
    assert json.loads((live / "metrics.json").read_text())["step"] == 1
    assert not (tmp_path / ".live.running").exists()


def test_interrupted_run_with_decay_and_average_resumes_bit_for_bit(toy_dir: Path,
                                                                    tmp_path: Path) -> None:
    cfg = dataclasses.replace(TRAIN, epochs=2, lr_decay="linear", ema_decay=0.9, bn_batches=3)
    train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path / "straight")

    def die_after_first(epoch: int, _: dict) -> None:
        if epoch == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path / "resumed",
              on_epoch=die_after_first)
    assert not (tmp_path / "resumed" / "generator.pt").exists()
    again = train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path / "resumed")
    assert again.resumed_from == 1 and again.epochs_run == 1
    a = torch.load(tmp_path / "straight" / "generator.pt", weights_only=True)["state_dict"]
    b = torch.load(tmp_path / "resumed" / "generator.pt", weights_only=True)["state_dict"]
    assert all(torch.equal(a[k], b[k]) for k in a)
    longer = dataclasses.replace(cfg, epochs=3)  # another decay slope: no resumption
    note = train(dataset(toy_dir, longer), MODEL, longer, DEPTH, tmp_path / "resumed").note
    assert "different config" in note


def test_a_changed_config_keeps_the_old_checkpoint_and_changing_back_resumes_it(
        toy_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "models" / "toy"
    first = train(dataset(toy_dir, TRAIN), MODEL, TRAIN, DEPTH, out)
    weights = torch.load(out / "generator.pt", weights_only=True)["state_dict"]
    other = dataclasses.replace(TRAIN, lr=2e-4)
    changed = train(dataset(toy_dir, other), MODEL, other, DEPTH, out)
    assert "moved to" in changed.note and len(list((tmp_path / "models" / "stash").iterdir())) == 1
    back = train(dataset(toy_dir, TRAIN), MODEL, TRAIN, DEPTH, out)
    assert "came back" in back.note and back.epochs_run == 0 and first.epochs_run == 1
    again = torch.load(out / "generator.pt", weights_only=True)["state_dict"]
    assert all(torch.equal(weights[k], again[k]) for k in weights)


def test_a_checkpoint_of_other_data_of_the_same_size_is_not_resumed(tmp_path: Path) -> None:
    """Shards rewritten with other rows (another seed), same names and counts: a fresh run,
    not the old data's networks again."""
    out = tmp_path / "models" / "toy"
    train(dataset(write_toy_shards(tmp_path / "a", seed=0), TRAIN), MODEL, TRAIN, DEPTH, out)
    other = train(dataset(write_toy_shards(tmp_path / "a", seed=1), TRAIN), MODEL, TRAIN, DEPTH,
                  out)
    assert other.epochs_run == 1 and "moved to" in other.note


def test_divergence_stops_training_and_keeps_the_good_files(
        toy_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from graspwgan.core.errors import TrainingDivergedError

    cfg = dataclasses.replace(TRAIN, epochs=2)
    train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path)
    good = {n: (tmp_path / n).read_bytes() for n in ("generator.pt", "critic.pt", "checkpoint.pt")}
    original = ShardDataset.epoch

    def nan_batches(self, epoch):  # a NaN image poisons every loss from the first step on
        for batch in original(self, epoch):
            batch.depth[:] = np.nan
            yield batch

    monkeypatch.setattr(ShardDataset, "epoch", nan_batches)
    longer = dataclasses.replace(cfg, epochs=3)
    with pytest.raises(TrainingDivergedError, match="epoch 3: .* not finite"):
        train(dataset(toy_dir, longer), MODEL, longer, DEPTH, tmp_path)
    assert {n: (tmp_path / n).read_bytes() for n in good} == good


def test_unreadable_or_diverged_model_files_are_named(tmp_path: Path) -> None:
    from graspwgan.core.errors import InputFileError

    torch.manual_seed(0)
    generator = Generator(MODEL, DEPTH)
    save_model(generator, "generator", tmp_path / "generator.pt", epochs=0)
    data = (tmp_path / "generator.pt").read_bytes()
    (tmp_path / "generator.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(InputFileError, match="generator.pt is unreadable"):
        load_generator(tmp_path)
    with torch.no_grad():
        next(generator.parameters()).fill_(float("nan"))
    save_model(generator, "generator", tmp_path / "generator.pt", epochs=0)
    with pytest.raises(InputFileError, match="not finite"):
        load_generator(tmp_path)
    from graspwgan.core.errors import GraspwganError

    depth = np.full((1, 32, 32), 0.5, dtype=np.float32)
    with pytest.raises(GraspwganError, match="non-finite grasps"):
        sample_grasps(generator.eval(), depth)  # a generator handed over without the loader


def test_init_from_starts_from_the_saved_networks_and_refuses_another_network(
        toy_dir: Path, tmp_path: Path) -> None:
    from graspwgan.gan.trainer import init_fingerprint, load_init

    train(dataset(toy_dir, TRAIN), MODEL, TRAIN, DEPTH, tmp_path / "first")
    saved = torch.load(tmp_path / "first" / "generator.pt", weights_only=True)["state_dict"]
    critic = torch.load(tmp_path / "first" / "critic.pt", weights_only=True)["state_dict"]
    cfg = dataclasses.replace(TRAIN, seed=1, ema_decay=0.9)
    state = build_state(MODEL, cfg, DEPTH, torch.device("cpu"))
    assert not all(torch.equal(v, state.generator.state_dict()[k]) for k, v in saved.items())
    load_init(state, tmp_path / "first", DEPTH, None)
    for module, want in ((state.generator, saved), (state.ema, saved), (state.critic, critic)):
        assert all(torch.equal(v, module.state_dict()[k]) for k, v in want.items())
    fresh = train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path / "second")
    started = train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path / "second",
                    init_dir=tmp_path / "first")
    assert fresh.resumed_from is None and "different config" in started.note
    fingerprint = init_fingerprint(tmp_path / "first")
    path = tmp_path / "first" / "critic.pt"
    payload = torch.load(path, weights_only=True)
    torch.save(payload, path)  # the same weights written again
    assert init_fingerprint(tmp_path / "first") == fingerprint
    name = next(iter(payload["state_dict"]))
    payload["state_dict"][name] += 1.0
    torch.save(payload, path)
    assert init_fingerprint(tmp_path / "first") != fingerprint
    wider = dataclasses.replace(MODEL, generator_hidden=(64, 64))
    with pytest.raises(ConfigError, match="generator_hidden"):
        train(dataset(toy_dir, cfg), wider, cfg, DEPTH, tmp_path / "third",
              init_dir=tmp_path / "first")
    with pytest.raises(FileNotFoundError, match="nowhere"):
        train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path / "third",
              init_dir=tmp_path / "nowhere")
    from graspwgan.core.errors import InputFileError

    payload["state_dict"][name] *= float("nan")
    torch.save(payload, path)
    with pytest.raises(InputFileError, match=r"critic.pt: .* is not finite: not a usable start"):
        load_init(build_state(MODEL, cfg, DEPTH, torch.device("cpu")), tmp_path / "first",
                  DEPTH, None)


def test_rerun_on_a_complete_checkpoint_writes_the_same_bytes(toy_dir: Path,
                                                              tmp_path: Path) -> None:
    """So DVC sees an unchanged model and does not rerun the stages that read it."""
    cfg = dataclasses.replace(TRAIN, ema_decay=0.9, bn_batches=2)
    train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path)
    first = {n: (tmp_path / n).read_bytes() for n in ("generator.pt", "critic.pt")}
    again = train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path)
    assert again.epochs_run == 0
    assert all((tmp_path / n).read_bytes() == b for n, b in first.items())


def test_exported_generator_is_the_weight_average(toy_dir: Path, tmp_path: Path) -> None:
    from graspwgan.gan.trainer import build_state, set_learning_rate

    cfg = dataclasses.replace(TRAIN, epochs=2, lr_decay="linear", ema_decay=0.5)
    state = build_state(MODEL, cfg, DEPTH, torch.device("cpu"))
    state.step = 3
    set_learning_rate(state, cfg, total_steps=4)
    assert state.opt_g.param_groups[0]["lr"] == pytest.approx(0.25 * cfg.lr)
    train(dataset(toy_dir, cfg), MODEL, cfg, DEPTH, tmp_path)
    ckpt = torch.load(tmp_path / "checkpoint.pt", weights_only=True)
    exported = torch.load(tmp_path / "generator.pt", weights_only=True)["state_dict"]
    weights = [k for k in exported if k.endswith("weight")]
    assert all(torch.equal(exported[k], ckpt["ema"][k]) for k in weights)
    assert not all(torch.equal(exported[k], ckpt["generator"][k]) for k in weights)
    means = [k for k in exported if k.endswith("running_mean")]
    assert means and not all(torch.equal(exported[k], ckpt["ema"][k]) for k in means)


def test_streaming_visits_every_row_once(toy_dir: Path) -> None:
    cfg = dataclasses.replace(TRAIN, max_rows_in_memory=10)
    streamed, in_memory = dataset(toy_dir, cfg), dataset(toy_dir, TRAIN)
    assert streamed.streaming and not in_memory.streaming and len(streamed) == 8
    for data in (streamed, in_memory):
        seen = np.concatenate([b.grasp for b in data.epoch(0)])
        assert seen.shape == (256, 11) and len(np.unique(seen, axis=0)) == 256
        assert not np.array_equal(seen, np.concatenate([b.grasp for b in data.epoch(1)]))


def test_bad_shards_are_named(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="missing"):
        ShardDataset(tmp_path / "missing", 32, 0, 100)
    bad = write_toy_shards(tmp_path / "bad", per_image=20)
    table_path = sorted(bad.glob("*.parquet"))[0]
    table = pq.read_table(table_path)
    depth = table.column("depth").combine_chunks().flatten().to_numpy().copy()
    depth[5] = np.nan
    new = table.set_column(table.schema.get_field_index("depth"), "depth",
                           pa.FixedSizeListArray.from_arrays(depth, 1024))
    pq.write_table(new, table_path)
    with pytest.raises(ShardDataError, match="NaN.*depth"):
        ShardDataset(bad, 8, 0, 100)


def test_cli_sample_prints_grasps(tmp_path: Path) -> None:
    torch.manual_seed(0)
    save_model(Generator(MODEL, DEPTH), "generator", tmp_path / "generator.pt", epochs=0)
    np.save(tmp_path / "image.npy", toy_images()[1].reshape(32, 32))
    runner = CliRunner()
    args = ["sample", "--model", str(tmp_path), "--depth", str(tmp_path / "image.npy"), "-n", "5"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    records = json.loads(result.stdout)
    assert len(records) == 5 and {"px", "qw", "t3", "type"} <= set(records[0])
    csv_out = runner.invoke(app, [*args, "--format", "csv"])
    assert csv_out.exit_code == 0 and len(csv_out.stdout.strip().splitlines()) == 6
    for bad, words in (("1,1,1", "4 comma-separated"), ("1,1,0,1", "every weight must be > 0")):
        refused = runner.invoke(app, [*args, "--type-weights", bad])
        assert refused.exit_code == 2 and words in refused.output, refused.output
    refused = runner.invoke(app, [*args, "--survival-weight", "-1"])
    assert refused.exit_code == 2 and "--survival-weight" in refused.output, refused.output



def test_cli_sample_draws_types_as_the_stages_do() -> None:
    """`graspwgan sample` is the user's way to the generator: its type-draw options default to
    params.yaml's `sampling`, so a user gets the grasps the stages measured."""
    defaults = {name: p.default for name, p in inspect.signature(sample).parameters.items()}
    cfg = Params.load(PARAMS).sampling
    assert defaults["type_temperature"] == cfg.type_temperature
    assert tuple(float(w) for w in defaults["type_weights"].split(",")) == cfg.type_weights
    assert defaults["survival_weight"] == cfg.survival_weight
def test_params_sections_load() -> None:
    assert load_section(PARAMS, "model", ModelConfig).latent_dim >= 1
    for dataset in ("primitives", "ycb"):
        assert load_section(PARAMS, f"train.{dataset}", TrainConfig).n_critic >= 1


def test_train_stage_writes_models_and_metrics(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(REPO))  # stages/ is a top-level package of the repo
    from stages.train import app as stage

    params = yaml.safe_load(PARAMS.read_text())
    params["model"] = dataclasses.asdict(MODEL)
    params["train"]["primitives"] = dataclasses.asdict(dataclasses.replace(TRAIN, epochs=2))
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(params))
    write_toy_shards(tmp_path / "data" / "shards" / "primitives", per_image=32)
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(stage, ["--dataset", "primitives"])
    assert result.exit_code == 0, result.output
    for name in ("generator.pt", "critic.pt", "checkpoint.pt"):
        assert (tmp_path / "models" / "primitives" / name).is_file()
    assert (tmp_path / "reports" / "train" / "primitives" / "metrics.json").is_file()
    assert load_generator(tmp_path / "models" / "primitives")[0].cfg == MODEL


def test_wrong_column_type_is_named(tmp_path: Path) -> None:
    out = tmp_path / "wrong"
    out.mkdir()
    table = pa.table({"depth": pa.FixedSizeListArray.from_arrays(np.zeros(512, np.float32), 512),
                      "grasp": pa.FixedSizeListArray.from_arrays(np.zeros(11, np.float32), 11)})
    pq.write_table(table, out / "train-00000.parquet")
    with pytest.raises(ShardDataError, match="'depth' is fixed_size_list"):
        ShardDataset(out, 1, 0, 100)


def test_network_space_round_trip_and_grasp_point():
    from graspwgan.core.rotations import quat_canonical, rotate_vec
    from graspwgan.gan.networks import from_network_space, to_network_space

    rng = np.random.default_rng(3)
    g = np.zeros((16, 11))
    g[:, :3] = rng.normal(scale=0.1, size=(16, 3))
    g[:, 3:7] = quat_canonical(rng.normal(size=(16, 4)))
    g[np.arange(16), 7 + rng.integers(0, 4, 16)] = 1.0
    net = to_network_space(torch.tensor(g), MODEL).numpy()
    points = np.array(MODEL.grasp_points)[g[:, 7:].argmax(axis=1)]
    point = g[:, :3] + np.stack([rotate_vec(q, p) for q, p in zip(g[:, 3:7], points, strict=True)])
    expected = (point - MODEL.position_center) / MODEL.position_half_extent
    np.testing.assert_allclose(net[:, :3], expected, atol=1e-12)
    back = from_network_space(torch.tensor(net), MODEL).numpy()
    np.testing.assert_allclose(back, g, atol=1e-12)
    soft = net.copy()  # generated types are a softmax: the argmax type's point, both ways
    soft[:, 7:] = 0.7 * soft[:, 7:] + 0.075
    again = to_network_space(from_network_space(torch.tensor(soft), MODEL), MODEL).numpy()
    np.testing.assert_allclose(again, soft, atol=1e-12)


def test_params_grasp_points_sit_on_the_axis_of_planner_labels():
    """The params' per-type points are where the planner's grasps close: on a primitive's
    vertical axis (it stands at x = y = 0), whatever the grasp's yaw."""
    from graspwgan.baselines.planner import candidate_grasps
    from graspwgan.core.config import load_section
    from graspwgan.core.grasp import rotate_grasps_about_z
    from graspwgan.core.params import PlannerConfig, PrimitivesConfig
    from graspwgan.core.rotations import rotate_vec
    from graspwgan.objects.primitives import objects_from_table, sample_primitives

    root = Path(__file__).resolve().parents[1] / "params.yaml"
    model = load_section(root, "model", ModelConfig)
    planner = load_section(root, "planner", PlannerConfig)
    table = sample_primitives(load_section(root, "prep_primitives", PrimitivesConfig))
    objects = objects_from_table(table.iloc[:60])
    radii = []
    for obj in objects:
        for cand in candidate_grasps(obj, planner)[:2]:
            g = rotate_grasps_about_z(cand.grasp, 0.7)[0]
            point = g[:3] + rotate_vec(g[3:7], model.grasp_points[int(np.argmax(g[7:]))])
            radii.append(np.hypot(point[0], point[1]))
    assert np.percentile(radii, 90) < 0.01, np.percentile(radii, [50, 90, 100])


def test_the_critic_ranks_the_gans_own_samples_best_first() -> None:
    from graspwgan.gan.networks import Critic
    from graspwgan.gan.sampling import critic_ranked, critic_scores

    torch.manual_seed(0)
    generator, critic = Generator(MODEL, DEPTH).eval(), Critic(MODEL, DEPTH).eval()
    image = np.full((32, 32), 0.6, dtype=np.float32)
    pool = types_to_one_hot(sample_grasps(generator, image[None], n_per_image=16, seed=4))[0]
    top = critic_ranked(generator, critic, image, 5, 16, seed=4)
    scores = critic_scores(critic, generator, image, pool)
    np.testing.assert_array_equal(top, pool[np.argsort(-scores, kind="stable")[:5]])
    assert np.all(np.diff(critic_scores(critic, generator, image, top)) <= 0)
