"""The survival head: each type's P(survives the pushes | depth), fitted after training on the
generator's frozen features, and the type draw it weighs (graspwgan.gan.survival)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch
from test_wgan import DEPTH, MODEL, TRAIN, dataset, toy_images, write_toy_shards

from graspwgan.core.errors import ConfigError, ShardDataError
from graspwgan.core.params import SamplingConfig
from graspwgan.gan.networks import survival_weighted
from graspwgan.gan.sampling import load_generator, sample_grasps
from graspwgan.gan.survival import check_survival_data, fit_head
from graspwgan.gan.trainer import init_fingerprint, train

HEAD_MODEL = dataclasses.replace(MODEL, type_from="head")
HEAD_TRAIN = dataclasses.replace(TRAIN, epochs=2, lr=1e-3, type_mix_weight=1.0,
                                 survival_head=True)


def test_the_fit_learns_each_types_outcome_from_its_own_rows() -> None:
    """Type 1 survives where feature 0 is positive, type 3 always, type 0 never; rows of
    type 2 are absent. Each logit learns its own type's rule."""
    rng = np.random.default_rng(0)
    features = torch.from_numpy(rng.normal(size=(3000, 3)).astype(np.float32))
    types = torch.from_numpy(rng.choice([0, 1, 3], 3000))
    survived = torch.where(types == 1, (features[:, 0] > 0).float(), (types == 3).float())
    p = torch.sigmoid(fit_head(features, types, survived)(features))
    assert torch.isfinite(p).all()
    assert p[:, 3].min() > 0.9 and p[:, 0].max() < 0.1
    positive = features[:, 0] > 0.5
    assert p[positive, 1].min() > 0.7 and p[features[:, 0] < -0.5, 1].max() < 0.3
    assert torch.allclose(p[:, 2], torch.full_like(p[:, 2], 0.5))  # no rows: no opinion


def test_survival_weighting_moves_the_draw_and_keeps_a_type_without_mass_at_zero() -> None:
    probs = torch.tensor([[0.0, 0.5, 0.25, 0.25]])
    survival = torch.tensor([[1.0, 0.2, 0.8, 0.8]])
    assert torch.equal(survival_weighted(probs, survival, 0.0), probs)
    once = survival_weighted(probs, survival, 1.0)
    assert once[0, 0] == 0 and once.sum().item() == pytest.approx(1.0)
    assert torch.allclose(once, torch.tensor([[0.0, 0.1, 0.2, 0.2]]) / 0.5)
    assert survival_weighted(probs, survival, 2.0)[0, 1] < once[0, 1]


def test_training_fits_the_head_and_sampling_weighs_the_types_by_it(tmp_path: Path) -> None:
    """Two types labelled on every image, only type 0's labels survive. The fitted head tells
    them apart; the generator's other weights are those of a run without the head; the types
    drawn follow p(type) · survival ** w, renormalised."""
    shards = write_toy_shards(tmp_path / "typed", modes=((0, -0.1, 0), (0, 0.1, 0)),
                              mode_types=(0, 3), mode_pushes=(1, 0))
    train(dataset(shards, HEAD_TRAIN), HEAD_MODEL, HEAD_TRAIN, DEPTH, tmp_path / "with")
    plain = dataclasses.replace(HEAD_TRAIN, survival_head=False)
    train(dataset(shards, plain), HEAD_MODEL, plain, DEPTH, tmp_path / "without")
    with_head = torch.load(tmp_path / "with" / "generator.pt", weights_only=True)["state_dict"]
    without = torch.load(tmp_path / "without" / "generator.pt", weights_only=True)["state_dict"]
    assert set(with_head) - set(without) == {"survival_head.weight", "survival_head.bias"}
    assert all(torch.equal(with_head[k], v) for k, v in without.items())
    images = toy_images()
    for weight in (0.0, 1.0, 2.0):
        generator = load_generator(tmp_path / "with",
                                   sampling=SamplingConfig(survival_weight=weight))[0]
        with torch.inference_mode():
            features = generator.encode(torch.from_numpy(images))
            p, s = generator.type_probs(features).numpy(), generator.survival(features).numpy()
        assert np.all(s[:, 0] > 0.9) and np.all(s[:, 3] < 0.1)
        want = p * s ** weight / (p * s ** weight).sum(axis=1, keepdims=True)
        kinds = sample_grasps(generator, images, n_per_image=20_000, seed=3)[..., 7:].argmax(-1)
        drawn = np.stack([np.bincount(k, minlength=4) / 20_000 for k in kinds])
        assert np.allclose(drawn, want, atol=0.01), (weight, drawn, want)
    unweighted = load_generator(tmp_path / "without",
                                sampling=SamplingConfig(survival_weight=1.0))[0]
    assert unweighted.survival_head is None  # a generator without the head draws as before
    assert np.array_equal(sample_grasps(unweighted, images, 50, seed=1),
                          sample_grasps(load_generator(tmp_path / "without")[0], images, 50,
                                        seed=1))


def test_a_fine_tuning_starts_from_the_weights_without_the_head(tmp_path: Path) -> None:
    """train@ycb starts from the primitives generator: its head, fitted on features that move,
    is not carried over, and it changes nothing of the start's fingerprint."""
    shards = write_toy_shards(tmp_path / "typed", modes=((0, -0.1, 0), (0, 0.1, 0)),
                              mode_types=(0, 3), mode_pushes=(1, 0))
    train(dataset(shards, HEAD_TRAIN), HEAD_MODEL, HEAD_TRAIN, DEPTH, tmp_path / "with")
    plain = dataclasses.replace(HEAD_TRAIN, survival_head=False)
    train(dataset(shards, plain), HEAD_MODEL, plain, DEPTH, tmp_path / "without")
    (tmp_path / "without" / "checkpoint.pt").unlink()
    (tmp_path / "without" / "critic.pt").write_bytes((tmp_path / "with" / "critic.pt").read_bytes())
    assert init_fingerprint(tmp_path / "with") == init_fingerprint(tmp_path / "without")
    tuned = dataclasses.replace(plain, init_from="start")
    train(dataset(shards, tuned), HEAD_MODEL, tuned, DEPTH, tmp_path / "tuned",
          init_dir=tmp_path / "with")
    assert load_generator(tmp_path / "tuned")[0].survival_head is None


def test_the_head_needs_a_type_head_and_labels_that_were_pushed(tmp_path: Path) -> None:
    never_pushed = write_toy_shards(tmp_path / "plain")
    with pytest.raises(ShardDataError, match="survival_head is true but 256 of the 256"):
        check_survival_data(dataset(never_pushed, HEAD_TRAIN), HEAD_TRAIN, HEAD_MODEL)
    with pytest.raises(ConfigError, match="model.type_from is 'latent'"):
        check_survival_data(dataset(never_pushed, HEAD_TRAIN), HEAD_TRAIN, MODEL)
    check_survival_data(dataset(never_pushed, HEAD_TRAIN),
                        dataclasses.replace(HEAD_TRAIN, survival_head=False), MODEL)
