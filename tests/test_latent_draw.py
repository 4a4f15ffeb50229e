"""Stratified latents (`sampling.latents`): a Latin hypercube per image whose samples are each
still uniform, and what it does to the type counts and to sampling."""

from __future__ import annotations

import dataclasses

import numpy as np
import torch
from test_wgan import DEPTH, MODEL, toy_images

from graspwgan.core.params import SamplingConfig
from graspwgan.gan.networks import Generator, quantile_types
from graspwgan.gan.sampling import GENERATOR_FILE, _latents, load_generator, sample_grasps
from graspwgan.gan.trainer import save_model


def test_each_axis_has_one_sample_in_each_stratum_per_image() -> None:
    z = _latents(50, 16, 3, 4, None, "stratified")
    strata = torch.floor((z + 1) / 2 * 16)
    assert torch.equal(torch.sort(strata, dim=1).values,
                       torch.arange(16.0).view(1, 16, 1).expand(50, 16, 3))
    independent = torch.floor((_latents(50, 16, 3, 4, None) + 1) / 2 * 16)
    assert not torch.equal(torch.sort(independent, dim=1).values,
                           torch.arange(16.0).view(1, 16, 1).expand(50, 16, 3))


def test_one_sample_is_drawn_as_before_and_each_sample_stays_uniform() -> None:
    assert torch.equal(_latents(7, 1, 2, 3, None, "stratified"), _latents(7, 1, 2, 3, None))
    z = _latents(20000, 8, 2, 5, None, "stratified")[:, 3, 0]
    counts = np.histogram(((z + 1) / 2).numpy(), bins=10, range=(0, 1))[0]
    expected = len(z) / 10
    assert ((counts - expected) ** 2 / expected).sum() < 30  # chi2(9): p ~ 4e-4


def test_a_type_gets_less_than_two_from_n_p_samples() -> None:
    n, probs = 32, torch.tensor([0.07, 0.33, 0.45, 0.15])
    z = _latents(400, n, 2, 6, None, "stratified").reshape(-1, 2)
    types, _ = quantile_types(probs.expand(len(z), 4), z)
    counts = types.reshape(400, n, 4).sum(dim=1)
    assert torch.all((counts - n * probs).abs() < 2)
    independent = quantile_types(probs.expand(len(z), 4), _latents(400, n, 2, 6, None)
                                 .reshape(-1, 2))[0].reshape(400, n, 4).sum(dim=1)
    assert (independent[:, 0] == 0).any()  # a 7 % type is missing from some images' 32


def test_the_generator_draws_as_the_sampling_params_say(tmp_path) -> None:
    torch.manual_seed(0)
    generator, images = Generator(MODEL, DEPTH).eval(), toy_images()
    one = sample_grasps(generator, images, 1, seed=2)
    many = sample_grasps(generator, images, 8, seed=2)
    generator.latent_draw = "stratified"
    assert np.array_equal(sample_grasps(generator, images, 1, seed=2), one)
    assert not np.allclose(sample_grasps(generator, images, 8, seed=2), many)
    save_model(generator, "generator", tmp_path / GENERATOR_FILE, 1)
    sampling = dataclasses.replace(SamplingConfig(), latents="stratified")
    assert load_generator(tmp_path, sampling=sampling)[0].latent_draw == "stratified"
    assert load_generator(tmp_path)[0].latent_draw == "uniform"
