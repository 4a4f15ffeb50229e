"""The grasp vector: the one contract every stage shares.

A grasp is ``[px, py, pz, qw, qx, qy, qz, t0, t1, t2, t3]``: the position (metres, world frame)
and orientation (unit quaternion, MuJoCo order, qw >= 0) of the Shadow hand's palm frame, and a
one-hot grasp type in the order of `GRASP_TYPES`. The palm frame is defined in `graspwgan.sim.hand`.
"""

from __future__ import annotations

import numpy as np

from graspwgan.core.errors import InvalidGraspError
from graspwgan.core.rotations import quat_about_z, quat_canonical, quat_mul, rot_z

GRASP_TYPES: tuple[str, ...] = (
    "two_finger_precision",
    "three_finger_precision",
    "all_finger_precision",
    "power",
)
GRASP_DIM = 11
POS = slice(0, 3)
QUAT = slice(3, 7)
TYPE = slice(7, 11)




def make_grasp(pos: np.ndarray, quat: np.ndarray, grasp_type: int | str) -> np.ndarray:
    """Assemble a canonical grasp vector from its parts."""
    index = GRASP_TYPES.index(grasp_type) if isinstance(grasp_type, str) else int(grasp_type)
    if not 0 <= index < len(GRASP_TYPES):
        raise InvalidGraspError(f"unknown grasp type {grasp_type!r}")
    g = np.zeros(GRASP_DIM)
    g[POS] = pos
    g[QUAT] = quat_canonical(quat)
    g[7 + index] = 1.0
    return g


def grasp_type_index(grasps: np.ndarray) -> np.ndarray:
    """Index of the grasp type (argmax of the type part), for one grasp or a batch."""
    return np.argmax(np.asarray(grasps)[..., TYPE], axis=-1)


def validation_error(g: np.ndarray, quat_tol: float = 1e-3) -> str | None:
    """Why `g` is not a valid grasp vector, or None if it is."""
    g = np.asarray(g, dtype=np.float64)
    if g.shape != (GRASP_DIM,):
        return f"grasp must have {GRASP_DIM} values, got shape {g.shape}"
    if not np.all(np.isfinite(g)):
        return "grasp contains NaN or infinite values"
    norm = np.linalg.norm(g[QUAT])
    if abs(norm - 1.0) > quat_tol:
        return f"quaternion is not unit length (|q| = {norm:.4f})"
    t = g[TYPE]
    if np.any(t < -1e-6) or abs(t.sum() - 1.0) > 1e-3:
        return f"grasp type part {t.round(3).tolist()} is not a one-hot or a distribution"
    return None


def rotate_grasps_about_z(grasps: np.ndarray, theta: float) -> np.ndarray:
    """Map grasps on an object to the same grasps on the object rotated by theta about world z.

    (p, q) -> (Rz(theta) p, qz(theta) ⊗ q); the type is unchanged; qw >= 0 is restored.
    """
    grasps = np.atleast_2d(np.asarray(grasps, dtype=np.float64))
    out = grasps.copy()
    out[:, POS] = grasps[:, POS] @ rot_z(theta).T
    out[:, QUAT] = quat_canonical(quat_mul(quat_about_z(theta), grasps[:, QUAT]))
    return out
