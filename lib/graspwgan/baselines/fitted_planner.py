"""The hand-engineered planner on a superquadric fitted to a depth image.

Table 1's "Baseline with fitting" takes its top grasp on a primitive test object; plan_ycb
takes its top few on each YCB object, whose shape the planner never sees, as extra grasp
labels (docs/ycb.md). Both see only the depth image, as the GAN does.
"""

from __future__ import annotations

import numpy as np

from graspwgan.baselines.planner import candidate_grasps
from graspwgan.baselines.superquadric import fit_superquadric
from graspwgan.core.grasp import GRASP_DIM, rotate_grasps_about_z
from graspwgan.core.params import CameraConfig, FitConfig, PlannerConfig


def fitted_plans(depth: np.ndarray, object_id: str, mass: float, friction: float,
                 cam: CameraConfig, fit_cfg: FitConfig, planner_cfg: PlannerConfig, k: int
                 ) -> tuple[np.ndarray, str]:
    """The planner's best `k` grasps (K, 11) on the superquadric fitted to `depth`, in the
    world, best first; and the fitted shape ("none" when the fit failed: no grasps).

    Fewer than `k` when the planner has fewer (e.g. a fitted shape wider than the hand opens).
    """
    try:
        sq = fit_superquadric(depth, cam, fit_cfg)
    except ValueError:
        return np.zeros((0, GRASP_DIM)), "none"
    estimate = sq.to_primitive(object_id, fit_cfg, mass=mass, friction=friction)
    cands = candidate_grasps(estimate, planner_cfg)[:k]
    if not cands:
        return np.zeros((0, GRASP_DIM)), estimate.shape
    grasps = rotate_grasps_about_z(np.stack([c.grasp for c in cands]), sq.yaw)
    grasps[:, :2] += sq.center_xy
    return grasps, estimate.shape
