"""Superquadric fitting from a depth image: the "Baseline with fitting" column of Table 1.

The depth image is back-projected to a point cloud in the world frame; table points are
dropped; a superquadric is fitted by robust least squares on the inside-outside function
(Solina & Bajcsy 1990, with the sqrt(a1 a2 a3) volume weight that prefers the smallest shape
that explains the points). The fit uses the scene prior every object here obeys: it rests on
the table, upright, so its pose is (cx, cy, yaw) with the centre at height a3. The fitted
shape is classified as box, cylinder or sphere and handed, with its dimensions, to the planner.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from graspwgan.core.params import CameraConfig, FitConfig
from graspwgan.scene.depth import object_points
from graspwgan.scene.spec import PrimitiveObject


@dataclass(frozen=True)
class Superquadric:
    """Half-sizes a1..a3 (m), exponents eps1 (vertical) and eps2 (cross-section), pose."""

    a: tuple[float, float, float]
    eps1: float
    eps2: float
    center_xy: tuple[float, float]
    yaw: float
    residual: float

    def classify(self, cfg: FitConfig) -> str:
        """box: square cross-section; sphere: round profile, equal axes; else cylinder."""
        a1, a2, a3 = self.a
        if self.eps2 < cfg.box_eps2_max:
            return "box"
        aspect = max(a3, (a1 + a2) / 2) / min(a3, (a1 + a2) / 2)
        if self.eps1 >= cfg.sphere_eps1_min and aspect <= cfg.sphere_aspect_max:
            return "sphere"
        return "cylinder"

    def to_primitive(self, object_id: str, cfg: FitConfig, mass: float,
                     friction: float) -> PrimitiveObject:
        """The estimated primitive in its own frame (yaw 0); see `yaw` and `center_xy`."""
        a1, a2, a3 = self.a
        shape = self.classify(cfg)
        if shape == "box":
            size = (2 * a1, 2 * a2, 2 * a3)
        elif shape == "cylinder":
            size = (a1 + a2, a1 + a2, 2 * a3)
        else:
            d = 2 * float(np.mean(self.a))
            size = (d, d, d)
        return PrimitiveObject(object_id, shape, size, mass=mass, friction=friction)


def point_cloud(depth: np.ndarray, cam: CameraConfig, table_margin: float) -> np.ndarray:
    """World-frame points (N, 3) of the object's visible surface (misses and table dropped)."""
    points, keep = object_points(np.asarray(depth)[None], cam, table_margin)
    return points[0][keep[0]]


def _residuals(x: np.ndarray, pts: np.ndarray) -> np.ndarray:
    a1, a2, a3, e1, e2, cx, cy, yaw = x
    c, s = np.cos(yaw), np.sin(yaw)
    dx, dy = pts[:, 0] - cx, pts[:, 1] - cy
    lx = np.abs(c * dx + s * dy) / a1 + 1e-12
    ly = np.abs(-s * dx + c * dy) / a2 + 1e-12
    lz = np.abs(pts[:, 2] - a3) / a3 + 1e-12
    f = (lx ** (2 / e2) + ly ** (2 / e2)) ** (e2 / e1) + lz ** (2 / e1)
    return np.sqrt(a1 * a2 * a3) * (f**e1 - 1.0)


def _initial_guesses(pts: np.ndarray, cfg: FitConfig) -> list[np.ndarray]:
    lo, hi = cfg.size_bounds
    centre = pts[:, :2].mean(axis=0)
    xy = pts[:, :2] - centre
    _, _, vt = np.linalg.svd(xy, full_matrices=False)
    yaw0 = float(np.arctan2(vt[0, 1], vt[0, 0]))
    height = float(np.clip(pts[:, 2].max() / 2, lo, hi))
    extent = np.clip(np.ptp(xy @ vt.T, axis=0) / 2, lo, hi)
    guesses = []
    for e1, e2 in ((0.3, 0.3), (0.3, 1.0), (1.0, 1.0)):
        for yaw in (yaw0, yaw0 + np.pi / 4):
            guesses.append(np.array([extent[0], extent[1], height, e1, e2, *centre, yaw]))
    return guesses


def fit_superquadric(depth: np.ndarray, cam: CameraConfig, cfg: FitConfig) -> Superquadric:
    """Fit a table-resting superquadric to a depth image; best of a few initial guesses."""
    pts = point_cloud(depth, cam, cfg.table_margin)
    if len(pts) < cfg.min_points:
        raise ValueError(f"depth image has {len(pts)} object points, need {cfg.min_points}")
    (slo, shi), (elo, ehi) = cfg.size_bounds, cfg.eps_bounds
    lower = [slo, slo, slo, elo, elo, -np.inf, -np.inf, -np.inf]
    upper = [shi, shi, shi, ehi, ehi, np.inf, np.inf, np.inf]
    best = None
    for x0 in _initial_guesses(pts, cfg):
        x0 = np.clip(x0, np.add(lower, 1e-9), np.subtract(upper, 1e-9))
        res = least_squares(_residuals, x0, args=(pts,), bounds=(lower, upper),
                            loss="soft_l1", f_scale=cfg.robust_scale, max_nfev=400)
        if best is None or res.cost < best.cost:
            best = res
    a1, a2, a3, e1, e2, cx, cy, yaw = best.x
    return Superquadric((a1, a2, a3), e1, e2, (cx, cy), float(yaw), float(best.cost))
