"""The hand-engineered planner: valid, deterministic, shaped by the object."""

from __future__ import annotations

import numpy as np
import pytest

from graspwgan.baselines.planner import candidate_grasps, plan_grasps
from graspwgan.core.config import load_section
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index, validation_error
from graspwgan.core.params import PlannerConfig, PrimitivesConfig
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from tests.conftest import PARAMS

TOP_K = 2  # the planner's top 2 per object, as the paper labels (params-paper-recipe.yaml)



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


def test_every_object_that_fits_a_grip_gets_a_grasp_and_no_other(cfg):
    """The planner declines objects wider than its widest grip in both horizontal directions
    instead of proposing a top wrap that curls into a fist beside them."""
    objects = objects_from_table(sample_primitives(
        load_section(PARAMS, "prep_primitives", PrimitivesConfig)))[:300]
    fits = [min(o.size[:2]) <= max(cfg.width_max) for o in objects]
    planned = [len(plan_grasps(o, cfg, TOP_K)) > 0 for o in objects]
    assert 0.7 * len(objects) < sum(fits) < len(objects)  # both cases are exercised
    assert planned == fits


def test_bottle_gets_a_side_power_wrap_small_box_precision(cfg):
    from graspwgan.scene.spec import PrimitiveObject

    bottle = PrimitiveObject("c", "cylinder", (0.06, 0.06, 0.16), 0.27, 1.0)
    best = candidate_grasps(bottle, cfg)[0]
    assert best.label.startswith("power:side"), best.label
    small = PrimitiveObject("s", "box", (0.03, 0.04, 0.05), 0.02, 1.0)
    assert GRASP_TYPES[grasp_type_index(plan_grasps(small, cfg, TOP_K)[0])] != "power"


def test_side_wrap_rises_on_tall_objects_so_little_of_them_is_above_it(cfg):
    """Half height on a short bottle; on a tall one at most `power_side_top_max` below the top
    (a taller part above the wrap tips into the closing hand)."""
    from graspwgan.scene.spec import PrimitiveObject

    def axis_height(h: float) -> float:  # palm x points up: the axis is power_side_center[0] above
        bottle = PrimitiveObject("c", "cylinder", (0.05, 0.05, h), 0.2, 1.0)
        g = next(c.grasp for c in candidate_grasps(bottle, cfg)
                 if c.label.startswith("power:side"))
        return float(g[2] + cfg.power_side_center[0])

    assert axis_height(0.10) == pytest.approx(0.05)
    assert axis_height(0.18) == pytest.approx(0.18 - cfg.power_side_top_max)


def test_grasps_stay_above_the_table(cfg, objects):
    for obj in objects:
        for g in plan_grasps(obj, cfg, TOP_K):
            assert g[2] > 0.0


def test_labels_skip_an_object_the_planner_declines(cfg):
    from graspwgan.data.labels import planner_labels
    from graspwgan.scene.spec import PrimitiveObject

    wide = PrimitiveObject("wide", "box", (0.2, 0.2, 0.06), 0.5, 1.0)
    small = PrimitiveObject("small", "box", (0.04, 0.04, 0.05), 0.05, 1.0)
    labels = planner_labels([wide, small], cfg, progress=False)
    assert set(labels["object_id"]) == {"small"} and len(labels) > 0
