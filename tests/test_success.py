"""The success ranker of the GAN's samples: its training data are the generator's samples,
simulated; it learns what lifts and ranks held-out objects' samples by it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
import torch
import yaml
from test_wgan import DEPTH, MODEL

from graspwgan.core.config import load_section
from graspwgan.core.errors import ConfigError
from graspwgan.core.grasp import make_grasp
from graspwgan.core.params import HandConfig, Params, SimulationConfig
from graspwgan.gan.networks import Generator
from graspwgan.gan.success import (
    SampleTrials,
    fit_success_ranker,
    held_out_objects,
    rank_samples,
    ranker_objects,
    simulate_samples,
    success_config,
    success_targets,
)
from graspwgan.scene.spec import PrimitiveObject
from tests.conftest import PARAMS


@pytest.fixture(scope="module")
def cfg():
    p = Params.load(PARAMS)
    full = success_config(p.train_success, p.camera)
    return dataclasses.replace(full, yaws_per_object=2, samples_per_image=3,
                               ranker=dataclasses.replace(full.ranker, epochs=40))


def test_the_ranker_scales_depth_by_the_cameras_range_and_keeps_the_rest():
    p = Params.load(PARAMS)
    camera = dataclasses.replace(p.camera, near=0.1, far=0.9)
    cfg = success_config(p.train_success, camera)
    assert (cfg.ranker.near, cfg.ranker.far) == (0.1, 0.9)
    assert dataclasses.replace(cfg.ranker, near=p.train_success.ranker.near,
                               far=p.train_success.ranker.far) == p.train_success.ranker
    assert dataclasses.replace(cfg, ranker=p.train_success.ranker) == p.train_success


def test_samples_of_every_object_and_yaw_are_simulated_and_repeat_with_the_seed(cfg, camera):
    torch.manual_seed(0)
    generator = Generator(MODEL, DEPTH).eval()
    objects = [PrimitiveObject("b", "box", (0.05, 0.06, 0.07), 0.08, 1.0),
               PrimitiveObject("s", "sphere", (0.06, 0.06, 0.06), 0.05, 1.0)]
    sim = dataclasses.replace(load_section(PARAMS, "simulation", SimulationConfig), workers=1)
    hand = load_section(PARAMS, "hand", HandConfig)
    first = simulate_samples(objects, generator, cfg, camera, sim, hand, progress=False)
    again = simulate_samples(objects, generator, cfg, camera, sim, hand, progress=False)
    trials = first.trials
    assert len(trials) == 2 * 2 * 3 and first.images.shape == (4, 32, 32)
    assert trials.groupby("object_id")["scene"].nunique().to_dict() == {"b": 2, "s": 2}
    assert (trials.groupby("scene")["sample"].apply(list) == pd.Series([[0, 1, 2]] * 4)).all()
    assert trials["yaw"].nunique() == 4
    pd.testing.assert_frame_equal(trials.drop(columns=["grasp", "sim_time"]),
                                  again.trials.drop(columns=["grasp", "sim_time"]))


def test_a_seeded_subset_of_the_objects_in_their_order_or_all_of_them(cfg):
    objects = [PrimitiveObject(f"o{i}", "box", (0.05, 0.05, 0.05), 0.1, 1.0) for i in range(20)]
    assert ranker_objects(objects, cfg) == objects  # max_objects 0: all
    for n in (len(objects), 50):
        assert ranker_objects(objects, dataclasses.replace(cfg, max_objects=n)) == objects
    five = ranker_objects(objects, dataclasses.replace(cfg, max_objects=5))
    order = [objects.index(o) for o in five]
    assert len(five) == 5 and order == sorted(order) and order != list(range(5))
    assert five == ranker_objects(objects, dataclasses.replace(cfg, max_objects=5))
    assert five != ranker_objects(objects, dataclasses.replace(cfg, max_objects=5, seed=1))


def _synthetic(n_objects: int, per_image: int, rng: np.random.Generator,
               survives=lambda z, kind: z < 0.03) -> SampleTrials:
    """Grasps that lift when they are low (z < 6 cm; by default the pushes when z < 3 cm):
    rules the ranker can learn."""
    rows, images = [], rng.uniform(0.3, 0.6, (n_objects, 32, 32)).astype(np.float32)
    for scene in range(n_objects):
        for sample in range(per_image):
            z = rng.uniform(0.02, 0.12)
            g = make_grasp(np.array([0.0, 0.0, z]), np.array([1.0, 0, 0, 0]), sample % 4)
            rows.append({"object_id": f"o{scene}", "scene": scene, "sample": sample, "grasp": g,
                         "success": z < 0.06,
                         "disturb_success": z < 0.06 and survives(z, sample % 4)})
    return SampleTrials(pd.DataFrame(rows), images)


def test_the_ranker_learns_what_lifts_and_its_pick_beats_a_random_sample(cfg):
    data = _synthetic(60, 8, np.random.default_rng(1))
    net, metrics = fit_success_ranker(data, cfg)
    held = metrics["held_out"]
    assert metrics["held_out_objects"] == 12 and held["images"] == 12
    assert held["auc"] > 0.9
    assert held["pick_success"] > held["base_rate"] + 0.3
    samples = np.stack([np.stack(g) for _, g in data.trials.groupby("scene")["grasp"]])
    scores = rank_samples(net, data.images, samples)
    low = samples[..., 2] < 0.06
    assert scores.shape == (60, 8) and scores[low].mean() > scores[~low].mean() + 0.3


def test_the_targets_are_each_protocol_or_their_mean() -> None:
    trials = pd.DataFrame({"success": [True, True, False], "disturb_success": [True, False, False]})
    assert success_targets(trials, "firm").tolist() == [1, 1, 0]
    assert success_targets(trials, "pushes").tolist() == [1, 0, 0]
    assert success_targets(trials, "both").tolist() == [1, 0.5, 0]


def test_ranked_by_both_protocols_the_pick_survives_the_pushes_and_still_holds(cfg):
    """Every low grasp holds, and only two of the four types survive the pushes: a ranker of
    holding alone picks a low grasp of any type, one of both protocols a low one of those two."""
    picks = {}
    for target in ("firm", "both"):
        data = _synthetic(150, 8, np.random.default_rng(2), survives=lambda z, kind: kind < 2)
        _, metrics = fit_success_ranker(data, dataclasses.replace(cfg, target=target))
        picks[target] = metrics["held_out"]
        assert metrics["target"] == target
    assert picks["both"]["pick_success"] >= 0.9
    assert picks["both"]["pick_success_pushes"] >= picks["firm"]["pick_success_pushes"] + 0.2
    assert picks["both"]["base_rate_pushes"] == picks["firm"]["base_rate_pushes"]


def test_a_pushes_target_without_the_pushes_is_refused(tmp_path) -> None:
    data = yaml.safe_load(PARAMS.read_text())
    data["simulation"]["disturbance"] = False
    data["train_success"]["target"] = "both"
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"train_success.target \(both\) needs the pushes"):
        Params.load(path)


def test_held_out_objects_are_a_seeded_share() -> None:
    ids = [f"o{i}" for i in range(50)]
    held = held_out_objects(ids * 2, 0.2, seed=3)
    assert len(held) == 10 and held == held_out_objects(ids, 0.2, seed=3)
    assert held != held_out_objects(ids, 0.2, seed=4)
    assert held_out_objects(ids, 0.0, seed=3) == set()
