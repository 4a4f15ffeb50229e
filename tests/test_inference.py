"""The generator's inference form: batch norms folded into their layers, convolutions
channels-last; the same function as the trained modules, to float rounding."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from test_wgan import DEPTH, MODEL
from torch import nn

from graspwgan.gan.inference import inference_form
from graspwgan.gan.networks import Generator
from graspwgan.gan.sampling import load_generator, sample_grasps
from graspwgan.gan.trainer import save_model


def _trained_like() -> Generator:
    """A generator whose batch norms hold statistics and affine weights far from their
    defaults, as after training (a fresh one folds to nearly the identity)."""
    torch.manual_seed(0)
    generator = Generator(MODEL, DEPTH)
    for module in generator.modules():
        if isinstance(module, nn.BatchNorm1d | nn.BatchNorm2d):
            n = module.num_features
            module.running_mean.uniform_(-0.5, 0.5)
            module.running_var.uniform_(0.2, 3.0)
            module.weight.data.uniform_(0.5, 1.5)
            module.bias.data.uniform_(-0.3, 0.3)
            assert module.running_mean.shape == (n,)
    return generator.eval()


def test_the_inference_form_samples_the_trained_generators_grasps() -> None:
    generator = _trained_like()
    fast = inference_form(generator)
    assert not any(isinstance(m, nn.BatchNorm1d | nn.BatchNorm2d) for m in fast.modules())
    assert any(isinstance(m, nn.BatchNorm2d) for m in generator.modules())  # left as it was
    depth = np.random.default_rng(0).uniform(0.3, 1.5, (16, 32, 32))
    slow, quick = sample_grasps(generator, depth, 8, seed=2), sample_grasps(fast, depth, 8, seed=2)
    assert np.abs(quick - slow).max() < 1e-5
    assert np.array_equal(quick[..., 7:].argmax(-1), slow[..., 7:].argmax(-1))
    moved = sample_grasps(Generator(MODEL, DEPTH).eval(), depth, 8, seed=2)
    assert np.abs(moved - slow).max() > 1e-3  # the comparison can tell generators apart


def test_loading_gives_the_inference_form_unless_asked_for_the_trained_modules(
        tmp_path: Path) -> None:
    generator = _trained_like()
    save_model(generator, "generator", tmp_path / "generator.pt", epochs=0)
    fast, _ = load_generator(tmp_path)
    trained, _ = load_generator(tmp_path, inference=False)
    assert not any(isinstance(m, nn.BatchNorm2d) for m in fast.modules())
    state = trained.state_dict()
    assert all(torch.equal(v, state[k]) for k, v in generator.state_dict().items())
