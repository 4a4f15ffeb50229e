"""The hand-engineered planner: valid, deterministic, shaped by the object."""

from __future__ import annotations

import numpy as np
import pytest

from graspwgan.baselines.planner import candidate_grasps, plan_grasps
from graspwgan.core.config import load_section
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index, validation_error
from graspwgan.core.params import LabelConfig, PlannerConfig, PrimitivesConfig
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from tests.conftest import PARAMS

TOP_K = load_section(PARAMS, "label_primitives", LabelConfig).top_k



@pytest.fixture(scope="module")
def cfg():
    return load_section(PARAMS, "planner", PlannerConfig)


@pytest.fixture(scope="module")
def objects():
    return objects_from_table(sample_primitives(
        load_section(PARAMS, "prep_primitives", PrimitivesConfig)))[:30]


def test_grasps_are_valid_and_top_k(cfg, objects):
    for obj in objects:
        grasps = plan_grasps(obj, cfg, TOP_K)
        assert grasps.shape[1] == 11 and len(grasps) <= TOP_K
        for g in grasps:
            assert validation_error(g) is None
            assert g[3] >= 0 and np.isclose(np.linalg.norm(g[3:7]), 1.0)
            assert sorted(g[7:].tolist()) == [0.0, 0.0, 0.0, 1.0]


def test_deterministic(cfg, objects):
    for obj in objects[:6]:
        np.testing.assert_array_equal(plan_grasps(obj, cfg, TOP_K), plan_grasps(obj, cfg, TOP_K))


def test_ranked_by_score(cfg, objects):
    for obj in objects[:6]:
        scores = [c.score for c in candidate_grasps(obj, cfg)]
        assert scores == sorted(scores, reverse=True)


def test_nearly_every_object_gets_a_grasp(cfg, objects):
    assert sum(len(plan_grasps(o, cfg, TOP_K)) > 0 for o in objects) >= 0.9 * len(objects)


def test_large_ball_gets_power_small_box_precision(cfg):
    from graspwgan.scene.spec import PrimitiveObject

    ball = PrimitiveObject("b", "sphere", (0.1,) * 3, 0.2, 1.0)
    assert GRASP_TYPES[grasp_type_index(plan_grasps(ball, cfg, TOP_K)[0])] == "power"
    small = PrimitiveObject("s", "box", (0.03, 0.04, 0.05), 0.02, 1.0)
    assert GRASP_TYPES[grasp_type_index(plan_grasps(small, cfg, TOP_K)[0])] != "power"


def test_grasps_stay_above_the_table(cfg, objects):
    for obj in objects:
        for g in plan_grasps(obj, cfg, TOP_K):
            assert g[2] > 0.0
