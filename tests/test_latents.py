"""Latents off the generator's seams: Jacobian norms, the kept share, and sampling with them."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from test_wgan import DEPTH, MODEL, toy_images

from graspwgan.gan.latents import jacobian_norms, pool_size, steady_latents
from graspwgan.gan.networks import Generator
from graspwgan.gan.sampling import _latents, sample_grasps


def _generator() -> Generator:
    torch.manual_seed(0)
    return Generator(MODEL, DEPTH).eval()


def test_jacobian_norms_match_finite_differences() -> None:
    generator = _generator()
    with torch.no_grad():
        features = generator.encode(torch.from_numpy(toy_images())).repeat(3, 1)
    z = torch.rand(6, MODEL.latent_dim, generator=torch.Generator().manual_seed(1)) * 2 - 1
    h = 1e-3
    columns = []
    with torch.no_grad():
        for i in range(MODEL.latent_dim):
            step = torch.zeros_like(z)
            step[:, i] = h
            columns.append((generator.decode(z + step, features)
                            - generator.decode(z - step, features)) / (2 * h))
    expected = torch.stack(columns, dim=2).flatten(1).norm(dim=1)
    assert torch.allclose(jacobian_norms(generator, features, z), expected, rtol=1e-2)


def test_the_kept_latents_are_the_lowest_norms_in_draw_order() -> None:
    generator = _generator()
    with torch.no_grad():
        features = generator.encode(torch.from_numpy(toy_images()))
    pool = _latents(2, 8, MODEL.latent_dim, 3, None)
    kept = steady_latents(generator, features, pool, 3)
    for b in range(2):
        norms = jacobian_norms(generator, features[b:b + 1].expand(8, -1), pool[b]).numpy()
        lowest = np.sort(np.argsort(norms, kind="stable")[:3])
        assert torch.equal(kept[b], pool[b, lowest])
    assert torch.equal(steady_latents(generator, features, pool, 8), pool)


def test_pool_sizes() -> None:
    assert [pool_size(1, k) for k in (1.0, 0.5, 0.25, 0.3)] == [1, 2, 4, 4]
    assert pool_size(32, 0.5) == 64


def test_sampling_with_keep_uses_the_kept_latents_and_keep_1_changes_nothing() -> None:
    generator, images = _generator(), toy_images()
    assert np.array_equal(sample_grasps(generator, images, 4, seed=5),
                          sample_grasps(generator, images, 4, seed=5, keep=1.0))
    with torch.no_grad():
        features = generator.encode(torch.from_numpy(images))
    kept = steady_latents(generator, features, _latents(2, 16, MODEL.latent_dim, 5, None), 4)
    assert np.allclose(sample_grasps(generator, images, 4, seed=5, keep=0.25),
                       sample_grasps(generator, images, z=kept.numpy()))


@pytest.mark.parametrize("keep", [0.0, 1.5, -0.2])
def test_a_keep_outside_the_unit_interval_is_refused(keep: float) -> None:
    with pytest.raises(ValueError, match="keep must be in"):
        sample_grasps(_generator(), toy_images(), 2, keep=keep)
