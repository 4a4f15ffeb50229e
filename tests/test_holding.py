"""The hold head: each type's P(the generator's grasp of it holds | depth), fitted by
train_success on the generator's simulated samples, and the type draw it weighs
(graspwgan.gan.holding)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from test_survival import HEAD_MODEL, HEAD_TRAIN
from test_wgan import DEPTH, dataset, toy_images, write_toy_shards

from graspwgan.core.errors import InputFileError
from graspwgan.core.params import HoldHeadConfig, Params, SamplingConfig
from graspwgan.gan.holding import (
    LINEAR,
    HoldMLP,
    attach_hold_head,
    hold_head_from_samples,
    save_hold_head,
)
from graspwgan.gan.sampling import load_generator, sample_grasps
from graspwgan.gan.success import SampleTrials
from graspwgan.gan.trainer import train

PLAIN = dataclasses.replace(HEAD_TRAIN, survival_head=False)
MLP = HoldHeadConfig(hidden=16, epochs=300, lr=3e-3, weight_decay=1e-3, seed=0)


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small type-head generator whose labels hold types 0 and 3 on both toy images."""
    root = tmp_path_factory.mktemp("holding")
    shards = write_toy_shards(root / "typed", modes=((0, -0.1, 0), (0, 0.1, 0)),
                              mode_types=(0, 3))
    train(dataset(shards, PLAIN), HEAD_MODEL, PLAIN, DEPTH, root / "model")
    return root / "model"


def toy_samples(per_image: int = 60) -> SampleTrials:
    """Samples of both toy images (the empty scene and the block, as 40 objects each, at
    one yaw apiece) of types 0 and 3 in turn: on the block only type 0's hold, on the empty
    scene only type 3's."""
    images = toy_images()
    rows = []
    for obj in range(80):
        image = obj % 2
        for k in range(per_image // 20):
            kind = (0, 3)[k % 2]
            grasp = np.zeros(11)
            grasp[3], grasp[7 + kind] = 1.0, 1.0
            rows.append({"object_id": f"o{obj}", "scene": image, "grasp": grasp,
                         "success": bool(kind == 0) == bool(image == 1)})
    return SampleTrials(pd.DataFrame(rows), images)


@pytest.mark.parametrize("cfg", [LINEAR, MLP], ids=["linear", "hidden layer"])
def test_the_head_learns_which_type_holds_on_which_image_and_the_draw_follows_it(
        model_dir: Path, tmp_path: Path, cfg: HoldHeadConfig) -> None:
    generator = load_generator(model_dir)[0]
    head, metrics = hold_head_from_samples(generator, toy_samples(), validation_share=0.25,
                                           seed=0, cfg=cfg)
    assert isinstance(head, HoldMLP) == (cfg.hidden > 0)
    assert metrics["held_out_samples"] == 60 and metrics["held_out_auc"] > 0.99
    assert metrics["held_out_log_loss"] < 0.2
    assert metrics["held_out_auc_within_image"] > 0.99
    save_hold_head(head, tmp_path / "hold.pt", metrics)
    images = toy_images()
    for weight in (1.0, 2.0):
        weighted = attach_hold_head(load_generator(model_dir)[0], tmp_path / "hold.pt", weight)
        with torch.inference_mode():
            features = weighted.encode(torch.from_numpy(images))
            p, hold = weighted.type_probs(features).numpy(), weighted.hold(features).numpy()
        assert hold[1, 0] > 0.9 > 0.1 > hold[1, 3] and hold[0, 3] > 0.9 > 0.1 > hold[0, 0]
        want = p * hold ** weight / (p * hold ** weight).sum(axis=1, keepdims=True)
        kinds = sample_grasps(weighted, images, n_per_image=20_000, seed=3)[..., 7:].argmax(-1)
        drawn = np.stack([np.bincount(k, minlength=4) / 20_000 for k in kinds])
        assert np.allclose(drawn, want, atol=0.01), (weight, drawn, want)
        # the type that holds on each image is drawn more often than the type head alone says
        assert drawn[1, 0] > p[1, 0] + 0.1 and drawn[0, 3] > p[0, 3] + 0.1, (p, drawn)


def test_weight_zero_reads_nothing_and_draws_as_before(model_dir: Path, tmp_path: Path) -> None:
    plain = load_generator(model_dir)[0]
    same = attach_hold_head(load_generator(model_dir)[0], tmp_path / "absent.pt", 0.0)
    assert same.hold_head is None
    images = toy_images()
    assert np.array_equal(sample_grasps(plain, images, 50, seed=1),
                          sample_grasps(same, images, 50, seed=1))


def test_a_missing_or_foreign_file_is_refused_with_what_to_do(model_dir: Path,
                                                              tmp_path: Path) -> None:
    generator = load_generator(model_dir)[0]
    with pytest.raises(FileNotFoundError, match="no hold head at .*run the train_success"):
        attach_hold_head(generator, tmp_path / "absent.pt", 1.0)
    torch.save({"format": "something else"}, tmp_path / "other.pt")
    with pytest.raises(InputFileError, match="other.pt is not a graspwgan hold head"):
        attach_hold_head(generator, tmp_path / "other.pt", 1.0)
    wide = torch.nn.Linear(HEAD_MODEL.depth_features + 1, 4)
    save_hold_head(wide, tmp_path / "wide.pt", {})
    with pytest.raises(InputFileError, match="wide.pt: a hold head for another generator"):
        attach_hold_head(generator, tmp_path / "wide.pt", 1.0)


def test_params_bound_the_weight_and_default_to_none() -> None:
    assert SamplingConfig().hold_weight == 0.0
    assert Params.load(Path("params.yaml")).sampling.hold_weight == 1.0


def test_the_hidden_layer_fit_is_seeded_and_leaves_the_global_rng_alone(model_dir: Path,
                                                                      tmp_path: Path) -> None:
    generator = load_generator(model_dir)[0]
    torch.manual_seed(123)
    before = torch.get_rng_state()
    first, _ = hold_head_from_samples(generator, toy_samples(), 0.25, 0, MLP)
    assert torch.equal(torch.get_rng_state(), before)
    again, _ = hold_head_from_samples(generator, toy_samples(), 0.25, 0, MLP)
    other, _ = hold_head_from_samples(generator, toy_samples(), 0.25, 0,
                                      dataclasses.replace(MLP, seed=1))
    weights = [h.state_dict() for h in (first, again, other)]
    assert all(torch.equal(weights[0][k], weights[1][k]) for k in weights[0])
    assert not all(torch.equal(weights[0][k], weights[2][k]) for k in weights[0])
    save_hold_head(first, tmp_path / "mlp.pt", {})  # the saved form reloads the same head
    loaded = attach_hold_head(load_generator(model_dir)[0], tmp_path / "mlp.pt", 1.0).hold_head
    assert all(torch.equal(v, loaded.state_dict()[k]) for k, v in weights[0].items())


def test_the_default_head_has_a_hidden_layer() -> None:
    assert Params.load(Path("params.yaml")).train_success.hold_head.hidden == 64
