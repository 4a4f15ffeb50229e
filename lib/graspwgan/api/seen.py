"""The object as a sensor saw it, for simulating grasps made from a depth image or a cloud.

A camera sees one side of the object. The solid taken here is the convex hull of the visible
points above the table and of their footprint on the table (each point dropped to z = 0): the
object is assumed to stand on the table and to be convex where it was not seen. That holds for
boxes, cans, bottles and fruit; it fills a mug's inside and handle and closes an overhang, so a
trial on it is a check of the grasp against what was seen, not against the real object.
"""

from __future__ import annotations

import numpy as np
import trimesh

from graspwgan.core.errors import UsageError

TABLE_MARGIN = 0.005  # m; points lower than this are the table (sensor noise is ~1-2 mm at 0.5 m)
REACH = 0.25  # m from the table origin; farther points are other things on the table


def seen_points(points: np.ndarray, what: str) -> np.ndarray:
    """The finite points of the object: above the table, near the table origin."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    keep = (pts[:, 2] > TABLE_MARGIN) & (np.linalg.norm(pts[:, :2], axis=1) < REACH)
    if keep.sum() < 10:
        raise UsageError(f"{what}: {int(keep.sum())} points more than {TABLE_MARGIN * 1000:.0f} "
                         f"mm above the table within {REACH} m of its origin; too few to make "
                         "an object of (is the camera pose right?)")
    return pts[keep]


def seen_solid(points: np.ndarray, what: str) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The hull of the object's points and their footprint, moved so that its footprint's
    bounding-box centre is at x = y = 0 (where the model's camera looks, and where prepared
    objects stand); and that shift (x, y, 0) in metres: table frame = object frame + shift."""
    pts = seen_points(points, what)
    floor = pts.copy()
    floor[:, 2] = 0.0
    try:
        hull = trimesh.Trimesh(np.vstack([pts, floor])).convex_hull
    except Exception as exc:  # qhull fails on flat or collinear sets
        raise UsageError(f"{what}: the object's points span no volume ({exc})") from exc
    lo, hi = hull.bounds
    shift = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
    hull.apply_translation(-shift)
    return hull, shift
