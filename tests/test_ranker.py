"""The discriminative ranker: learns a separable toy problem, metrics, save/load, config."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from graspwgan.baselines.ranker import (
    RankerNet,
    class_weight,
    classification_metrics,
    load_ranker,
    predict,
    roc_auc,
    save_ranker,
    train_ranker,
)
from graspwgan.core.config import from_dict, load_section
from graspwgan.core.errors import ConfigError
from graspwgan.core.grasp import make_grasp
from graspwgan.core.params import RankerConfig
from tests.conftest import PARAMS


@pytest.fixture(scope="module")
def cfg() -> RankerConfig:
    return dataclasses.replace(load_section(PARAMS, "train_ranker", RankerConfig), epochs=15)


def toy(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grasps above a flat depth image; success iff the palm is on the +x side."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform([-0.1, -0.1, 0.05], [0.1, 0.1, 0.2], (n, 3))
    grasps = np.stack([make_grasp(p, [1.0, 0, 0, 0], "all_finger_precision") for p in pos])
    depth = rng.uniform(0.4, 0.6, (n, 32, 32)).astype(np.float32)
    return depth, grasps, pos[:, 0] > 0.01


def test_ranker_learns_a_separable_problem_and_an_untrained_net_does_not(cfg):
    net, history = train_ranker(*toy(600, 0), cfg)
    assert history[-1] < history[0]
    depth, grasps, labels = toy(300, 1)
    trained = classification_metrics(predict(net, depth, grasps), labels, cfg.threshold)
    assert trained["precision"] > 0.9 and trained["recall"] > 0.9 and trained["auc"] > 0.95
    untrained = classification_metrics(predict(RankerNet(cfg).eval(), depth, grasps), labels,
                                       cfg.threshold)
    assert not (untrained["precision"] > 0.9 and untrained["recall"] > 0.9)
    assert untrained["auc"] < 0.9


def test_class_weight_and_degenerate_training(cfg):
    assert class_weight(np.array([True, False, False, False])) == 3.0
    assert class_weight(np.ones(4, bool)) == 1.0
    depth, grasps, labels = toy(20, 0)
    net, _ = train_ranker(depth, grasps, np.ones_like(labels), dataclasses.replace(cfg, epochs=3))
    assert predict(net, depth, grasps).mean() > 0.5  # one outcome seen: it predicts that one
    with pytest.raises(ValueError, match="no candidates"):
        train_ranker(depth[:0], grasps[:0], labels[:0], cfg)


def test_metrics_on_hand_made_scores():
    prob = np.array([0.9, 0.8, 0.3, 0.6, 0.1])
    labels = np.array([True, False, True, False, False])
    m = classification_metrics(prob, labels, 0.5)
    assert m["precision"] == pytest.approx(1 / 3) and m["recall"] == pytest.approx(0.5)
    assert roc_auc(prob, labels) == pytest.approx(4 / 6)  # 4 of 6 (pos, neg) pairs in order
    assert roc_auc(np.ones(4), np.array([1, 0, 1, 0], bool)) == 0.5


def test_save_load_round_trip_and_wrong_file(cfg, tmp_path):
    net = RankerNet(cfg).eval()
    save_ranker(net, tmp_path / "ranker.pt", {"metrics": {"auc": np.float64(0.7)}})
    depth, grasps, _ = toy(8, 2)
    assert np.allclose(predict(load_ranker(tmp_path / "ranker.pt"), depth, grasps),
                       predict(net, depth, grasps))
    assert predict(net, depth[0], grasps).shape == (8,)  # one image shared by all grasps
    save_ranker(net, tmp_path / "again.pt", {"metrics": {"auc": np.float64(0.7)}})
    assert (tmp_path / "again.pt").read_bytes() == (tmp_path / "ranker.pt").read_bytes()
    (tmp_path / "bad.pt").write_bytes(b"not a model")
    with pytest.raises(Exception, match="bad.pt|Weights|pickle|zip"):
        load_ranker(tmp_path / "bad.pt")
    with pytest.raises(FileNotFoundError, match="train_ranker"):
        load_ranker(tmp_path / "missing.pt")


def test_config_errors_name_the_key(cfg):
    good = dataclasses.asdict(cfg)
    with pytest.raises(ConfigError, match="ranker.lrate"):
        from_dict(RankerConfig, {**good, "lrate": 1.0}, "ranker")
    with pytest.raises(ConfigError, match="ranker.threshold"):
        from_dict(RankerConfig, {**good, "threshold": 1.5}, "ranker")
    with pytest.raises(ConfigError, match="ranker.epochs"):
        from_dict(RankerConfig, {**good, "epochs": "ten"}, "ranker")
