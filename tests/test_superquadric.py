"""Superquadric fits on rendered primitives recover shape class and dimensions."""

import numpy as np
import pytest

from graspwgan.baselines.superquadric import fit_superquadric, point_cloud
from graspwgan.core.config import load_section
from graspwgan.core.params import FitConfig
from graspwgan.scene.depth import render_depth
from graspwgan.scene.spec import PrimitiveObject
from tests.conftest import PARAMS

# Stated tolerance: each full dimension within 12% or 6 mm (one pixel at this range is ~1 cm
# wide on the far edge), from the single oblique 32x32 view of params.yaml's camera.
REL_TOL, ABS_TOL = 0.12, 0.006
CASES = [
    ("box", (0.08, 0.05, 0.07), 0.3),
    ("box", (0.10, 0.04, 0.12), 1.0),
    ("box", (0.06, 0.06, 0.04), -0.4),
    ("cylinder", (0.06, 0.06, 0.12), 0.0),
    ("cylinder", (0.09, 0.09, 0.06), 0.0),
    ("sphere", (0.07, 0.07, 0.07), 0.0),
    ("sphere", (0.10, 0.10, 0.10), 0.0),
]


@pytest.fixture(scope="module")
def fit_cfg() -> FitConfig:
    return load_section(PARAMS, "fitting", FitConfig)


@pytest.mark.parametrize("shape, size, yaw", CASES)
def test_fit_recovers_shape_and_size(shape, size, yaw, camera, fit_cfg):
    obj = PrimitiveObject("t", shape, size, 0.1, 1.0)
    sq = fit_superquadric(render_depth(obj, camera, yaw), camera, fit_cfg)
    est = sq.to_primitive("t", fit_cfg, 0.1, 1.0)
    assert est.shape == shape
    got = np.array(est.size)
    if shape == "box":  # the fit's axes may be swapped relative to the true ones
        swapped = got[[1, 0, 2]]
        if np.abs(swapped - size).sum() < np.abs(got - size).sum():
            got = swapped
    tol = np.maximum(REL_TOL * np.array(size), ABS_TOL)
    assert np.all(np.abs(got - size) <= tol), (got, size)
    assert np.hypot(*sq.center_xy) < 0.01


def test_too_few_points_is_a_clear_error(camera, fit_cfg):
    far_only = np.full((camera.height, camera.width), camera.far, dtype=np.float32)
    assert len(point_cloud(far_only, camera, fit_cfg.table_margin)) == 0
    with pytest.raises(ValueError, match="object points"):
        fit_superquadric(far_only, camera, fit_cfg)


def test_shape_the_planner_cannot_grasp_is_an_invalid_trial(camera, fit_cfg):
    """A box wider than the hand opens has no planner grasp: a NaN grasp recorded as
    invalid_grasp, not a crash of the whole Table 1 evaluation (seen at 3,000 objects)."""
    from graspwgan.core.params import HandConfig, PlannerConfig, SimulationConfig
    from graspwgan.reports.table1 import method_grasps
    from graspwgan.sim.trial import run_trial

    obj = PrimitiveObject("wide", "box", (0.2, 0.2, 0.05), 0.5, 1.0)
    planner = load_section(PARAMS, "planner", PlannerConfig)
    depth = render_depth(obj, camera, 0.0)[None]
    rows = method_grasps([obj], np.zeros(1), depth, {"gan": np.full((1, 11), np.nan)}, camera,
                         fit_cfg, planner, progress=False)
    baseline = rows.set_index("method").loc["baseline", "grasp"]
    assert np.isnan(baseline).all()
    outcome = run_trial(obj, baseline, load_section(PARAMS, "hand", HandConfig),
                        load_section(PARAMS, "simulation", SimulationConfig))
    assert outcome.reason == "invalid_grasp"


def test_planning_and_fitting_give_the_same_rows_on_two_workers(camera, fit_cfg):
    """Table 1's planning and fitting run on the simulation workers: each object's grasps
    depend on that object alone, so two processes give the rows of one, in the same order."""
    from graspwgan.core.params import PlannerConfig
    from graspwgan.reports.table1 import method_grasps

    objs = [PrimitiveObject("b", "box", (0.05, 0.07, 0.09), 0.19, 1.0),
            PrimitiveObject("c", "cylinder", (0.06, 0.06, 0.1), 0.17, 1.0),
            PrimitiveObject("s", "sphere", (0.06, 0.06, 0.06), 0.07, 1.0)]
    yaws = np.array([0.3, 1.1, 2.0])
    depth = np.stack([render_depth(o, camera, y) for o, y in zip(objs, yaws, strict=True)])
    planner = load_section(PARAMS, "planner", PlannerConfig)
    gan = {"gan": np.full((3, 11), np.nan)}
    one, two = (method_grasps(objs, yaws, depth, gan, camera, fit_cfg, planner, False, w)
                for w in (1, 2))
    assert list(one["object_id"]) == ["b"] * 3 + ["c"] * 3 + ["s"] * 3
    np.testing.assert_array_equal(np.stack(one["grasp"]), np.stack(two["grasp"]))
    assert list(one["estimated_shape"]) == list(two["estimated_shape"])
    assert not np.isnan(np.stack(one[one["method"] == "baseline"]["grasp"])).any()
