"""When are two grasps the same grasp? The one rule the labels and the evaluation share.

A grasp of a type closes its fingers at that type's grasp point (`model.grasp_points`, palm
frame). Two grasps of the same type are *near* when their grasp points lie within a radius and
their approach axes (palm −Y) within an angle: the rule by which a generated grasp covers a
reference grasp (6-DOF GraspNet's success–coverage, Contact-GraspNet's 2 cm) and by which
labelling tells a new mode of an object from another heading of one it already has.
"""

from __future__ import annotations

import numpy as np

from graspwgan.core.grasp import QUAT, grasp_type_index
from graspwgan.core.rotations import quat_to_mat


def grasp_points(grasps: np.ndarray, points_in_palm: np.ndarray) -> np.ndarray:
    """World position of each grasp's type point (N, 3)."""
    rot = quat_to_mat(grasps[:, QUAT])
    local = points_in_palm[grasp_type_index(grasps)]
    return grasps[:, :3] + np.einsum("nij,nj->ni", rot, local)


def covers(samples: np.ndarray, reference: np.ndarray, points_in_palm: np.ndarray,
           radius: float, angle_deg: float) -> np.ndarray:
    """(n, R) boolean: grasp i of `samples` is near grasp j of `reference` (same type, grasp
    points within `radius`, approach axes within `angle_deg`)."""
    if len(samples) == 0 or len(reference) == 0:
        return np.zeros((len(samples), len(reference)), dtype=bool)
    same = grasp_type_index(samples)[:, None] == grasp_type_index(reference)[None, :]
    ps, pr = grasp_points(samples, points_in_palm), grasp_points(reference, points_in_palm)
    near = np.linalg.norm(ps[:, None] - pr[None, :], axis=-1) <= radius
    axis_s = -quat_to_mat(samples[:, QUAT])[:, :, 1]
    axis_r = -quat_to_mat(reference[:, QUAT])[:, :, 1]
    aligned = axis_s @ axis_r.T >= np.cos(np.radians(angle_deg))
    return same & near & aligned


def rotation_angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, m) angle in degrees of the rotation between palm orientations a_i and b_j: unlike
    the approach axis, it tells a pinch across a box's width from one across its length."""
    dots = np.abs(a[:, QUAT] @ b[:, QUAT].T)
    return np.degrees(2 * np.arccos(np.clip(dots, 0.0, 1.0)))
