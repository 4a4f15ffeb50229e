"""Stage plan_ycb's library: planner grasps on superquadrics fitted to YCB training objects.

The GPD-style labels teach a generator one grasp type (all-finger precision) on a few dozen
objects, and it does not carry them to unseen objects (docs/ycb.md). The primitives planner,
run on the superquadric fitted to each training object's yaw-0 depth image (as Table 1's
"Baseline with fitting"), proposes the grasp types and placements that the primitives generator
has learnt. Its best `candidates_per_object` are simulated on the true object; label@ycb keeps
the ones that lifted. The planner never sees the mesh, only the image.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from graspwgan.baselines.fitted_planner import fitted_plans
from graspwgan.core.params import CameraConfig, FitConfig, Params, PlannerConfig, PlanYcbConfig
from graspwgan.core.progress import track
from graspwgan.scene.spec import MeshObject
from graspwgan.ycb.candidates import YcbImages, with_outcomes

PLAN_COLUMNS = ["object_id", "candidate", "grasp", "fitted_shape", "success", "reason"]




def object_plans(obj: MeshObject, images: YcbImages, cam: CameraConfig, fit_cfg: FitConfig,
                 planner_cfg: PlannerConfig, cfg: PlanYcbConfig) -> pd.DataFrame:
    """The (unsimulated) planned rows of one object, from its yaw-0 image, best first."""
    grasps, shape = fitted_plans(images.of(obj.object_id)[0], obj.object_id, obj.mass,
                                 obj.friction, cam, fit_cfg, planner_cfg,
                                 cfg.candidates_per_object)
    return pd.DataFrame({"object_id": obj.object_id, "candidate": np.arange(len(grasps),
                                                                           dtype=np.int32),
                         "grasp": list(grasps), "fitted_shape": shape})


def plan_ycb(objects: list[MeshObject], images: YcbImages, params: Params,
             progress: bool = True) -> pd.DataFrame:
    """Simulated planned grasps of every object (table `PLAN_COLUMNS`), at yaw 0 (params
    sections: plan_ycb, camera, fitting, planner, simulation, hand)."""
    frames = [object_plans(o, images, params.camera, params.fitting, params.planner,
                           params.plan_ycb)
              for o in track(objects, "plan_ycb fits", total=len(objects), enabled=progress)]
    table = pd.concat(frames, ignore_index=True)
    if table.empty:
        return pd.DataFrame(columns=PLAN_COLUMNS)
    return with_outcomes(table, objects, params.simulation, params.hand, progress)[PLAN_COLUMNS]
