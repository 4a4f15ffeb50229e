"""Robust labels: a candidate that held is simulated again at poses jittered about its grasp point.

A generator does not hit its labels exactly: the default GAN's samples land a median 4–8 mm
and several degrees from the nearest good grasp of their type (docs/gan.md, "Robust labels").
A label that holds only at its exact pose teaches a grasp whose neighbours, where the samples
land, fail. Dex-Net's robust grasp quality (Mahler et al. 2016, 2017) scores a grasp by its
success under Gaussian pose uncertainty; here each held candidate is simulated at
`robust_trials` poses, its grasp point moved by N(0, robust_position²) per axis and its palm
turned about that point by a rotation vector N(0, robust_angle_deg²) per axis, and it stays a
candidate when at least `robust_min_share` of them hold as well (`passed`, the label protocol).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from graspwgan.core.grasp import POS, QUAT, grasp_type_index
from graspwgan.core.params import PrimitiveLabelConfig
from graspwgan.core.proximity import grasp_points
from graspwgan.core.rotations import mat_to_quat, quat_to_mat
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials


def jitter(grasps: np.ndarray, points_in_palm: np.ndarray, n: int, position_sigma: float,
           angle_sigma_deg: float, seeds: Sequence[Sequence[int]]) -> np.ndarray:
    """(len(grasps) * n, 11): grasp i's n jittered copies in rows i*n … i*n + n - 1.

    Turned about the grasp point rather than the palm origin, so that a small turn does not
    move the fingers by centimetres. `seeds[i]` seeds grasp i's copies alone: they do not
    depend on which other grasps are jittered beside it."""
    grasps = np.asarray(grasps, dtype=np.float64)
    out = np.repeat(grasps, n, axis=0)
    local = points_in_palm[grasp_type_index(grasps)]
    points = grasp_points(grasps, points_in_palm)
    for i, grasp in enumerate(grasps):
        rng = np.random.default_rng(list(seeds[i]))
        shift = rng.normal(0.0, position_sigma, (n, 3))
        turns = Rotation.from_rotvec(rng.normal(0.0, np.radians(angle_sigma_deg), (n, 3)))
        rots = turns.as_matrix() @ quat_to_mat(grasp[QUAT])  # (n, 3, 3)
        rows = slice(i * n, (i + 1) * n)
        out[rows, POS] = points[i] + shift - rots @ local[i]
        out[rows, QUAT] = np.stack([mat_to_quat(r) for r in rots])
    return out


def jittered_trials(objects: list[PrimitiveObject], held: pd.DataFrame,
                    cfg: PrimitiveLabelConfig, points_in_palm: np.ndarray, sim_cfg, hand_cfg,
                    progress: bool = True) -> pd.DataFrame:
    """Each row of `held` (indexed by candidate) simulated at its `robust_trials` jittered
    poses: trial i*n + j is row i's copy j. Seeded by (`seed`, candidate index)."""
    n = cfg.robust_trials
    by_id = {o.object_id: o for o in objects}
    seeds = [(cfg.seed, int(i)) for i in held.index]
    grasps = jitter(np.stack(held["grasp"]), points_in_palm, n, cfg.robust_position,
                    cfg.robust_angle_deg, seeds)
    scene = [by_id[oid] for oid in held["object_id"] for _ in range(n)]
    return evaluate_trials(scene, grasps, None, sim_cfg, hand_cfg, progress=progress)
