"""Robust labels: the jittered poses a held candidate is simulated at again."""

import dataclasses

import numpy as np
import pytest

from graspwgan.core.params import Params
from graspwgan.core.proximity import grasp_points, rotation_angles
from graspwgan.data.labels import primitive_labels
from graspwgan.data.robustness import jitter
from graspwgan.scene.spec import PrimitiveObject
from tests.conftest import PARAMS
from tests.test_label_modes import ALL, POINTS, THREE, top_pinch


def test_a_turn_alone_keeps_the_grasp_point_where_it_was():
    grasps = np.stack([top_pinch(THREE, 0), top_pinch(ALL, 40)])
    turned = jitter(grasps, POINTS, 5, 0.0, 5.0, [(0, 0), (0, 1)])
    assert turned.shape == (10, 11)
    before = np.repeat(grasp_points(grasps, POINTS), 5, axis=0)
    assert np.allclose(grasp_points(turned, POINTS), before, atol=1e-9)
    angles = np.diag(rotation_angles(turned, np.repeat(grasps, 5, axis=0)))
    assert (angles > 0.1).all() and np.median(angles) < 20.0
    assert np.allclose(np.linalg.norm(turned[:, 3:7], axis=1), 1.0)


def test_the_shift_has_the_sigma_asked_for_and_no_jitter_is_no_change():
    grasp = top_pinch(THREE, 0)[None]
    shifted = jitter(grasp, POINTS, 2000, 0.004, 0.0, [(0, 7)])
    offsets = grasp_points(shifted, POINTS) - grasp_points(grasp, POINTS)
    assert np.allclose(offsets.std(axis=0), 0.004, rtol=0.1)
    assert np.allclose(jitter(grasp, POINTS, 3, 0.0, 0.0, [(0, 7)]), np.repeat(grasp, 3, 0))


def test_a_candidates_jitters_do_not_depend_on_the_others_beside_it():
    grasps = np.stack([top_pinch(THREE, 0), top_pinch(ALL, 40)])
    together = jitter(grasps, POINTS, 3, 0.003, 3.0, [(0, 4), (0, 9)])
    alone = jitter(grasps[1:], POINTS, 3, 0.003, 3.0, [(0, 9)])
    assert np.array_equal(together[3:], alone)


def _labelled(robust: dict) -> tuple:
    params = Params.load(PARAMS)
    params = dataclasses.replace(
        params, simulation=dataclasses.replace(params.simulation, workers=1),
        label_primitives=dataclasses.replace(params.label_primitives, **robust))
    train = [PrimitiveObject("small-box", "box", (0.04, 0.05, 0.06), 0.07, 1.0)]
    return primitive_labels(train, params)


@pytest.mark.slow
def test_unjittered_poses_keep_every_held_grasp_and_wide_jitter_drops_some():
    plain, plain_stats = _labelled({"robust_trials": 0})
    same, same_stats = _labelled({"robust_trials": 2, "robust_position": 0.0,
                                  "robust_angle_deg": 0.0})
    assert "robustness" not in plain_stats
    assert same_stats["robustness"]["robust"] == same_stats["robustness"]["held"] > 0
    assert same["grasp"].map(tuple).tolist() == plain["grasp"].map(tuple).tolist()
    wide, wide_stats = _labelled({"robust_trials": 2, "robust_position": 0.03,
                                  "robust_angle_deg": 3.0})
    robustness = wide_stats["robustness"]
    assert robustness["trials"] == 2 * robustness["held"]
    assert robustness["robust"] < robustness["held"]
    assert len(wide) <= len(plain)
