"""A user's sensor data as the model's input: a point cloud or a depth image from any camera,
turned into the params camera's 32×32 image of distances along the ray.

The world frame is the pipeline's: the table top is the plane z = 0 and the object stands near
x = y = 0 (docs/architecture.md), so a real camera's pose must be given in that frame. Points
are projected into the params camera and each pixel keeps the nearest (a z-buffer, so what
the params camera could not see stays hidden; the points of that nearest surface are averaged).
A pixel no point falls in reads what the model
saw in training where nothing was: the table plane where its ray meets it within `far`, else
`far`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from graspwgan.core.errors import UsageError
from graspwgan.core.params import CameraConfig
from graspwgan.core.rotations import quat_to_mat
from graspwgan.scene.depth import camera_axes, ray_directions

DEPTH_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
MAX_SENSOR_RANGE = 10.0  # m; farther depth values are a unit mistake, not a scene
SURFACE_BAND = 0.02  # m; points this close behind a pixel's nearest belong to its surface


def table_image(cam: CameraConfig) -> np.ndarray:
    """The params camera's view of the empty table: ray distance to z = 0, or `far`."""
    dirs = ray_directions(cam)
    pos = np.asarray(cam.pos, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(dirs[:, 2] < -1e-9, -pos[2] / dirs[:, 2], np.inf)
    return np.clip(np.minimum(t, cam.far), cam.near, cam.far).reshape(cam.height, cam.width)


def cloud_to_image(points: np.ndarray, cam: CameraConfig, require_view: bool = False
                   ) -> np.ndarray:
    """World points (N, 3) → the params camera's depth image (H, W), float32 metres; pixels
    with no point read the bare table. `require_view`: a UsageError when no point is in view
    (a user's cloud in another frame or unit would otherwise give grasps on an empty table)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    pts = pts[np.isfinite(pts).all(axis=1)]
    forward, right, up = camera_axes(cam)
    rel = pts - np.asarray(cam.pos, dtype=np.float64)
    ahead = rel @ forward
    rel, ahead = rel[ahead > 1e-6], ahead[ahead > 1e-6]
    half_h = np.tan(np.deg2rad(cam.fovy_deg) / 2)
    half_w = half_h * cam.width / cam.height
    u = (rel @ right) / ahead / half_w
    v = (rel @ up) / ahead / half_h
    col = np.floor((u + 1) / 2 * cam.width).astype(np.int64)
    row = np.floor((1 - v) / 2 * cam.height).astype(np.int64)
    inside = (col >= 0) & (col < cam.width) & (row >= 0) & (row < cam.height)
    if require_view and not inside.any():
        raise UsageError(f"none of the cloud's {len(pts)} finite points is in the camera's "
                         "view: give them in the table frame (table top z = 0, object near "
                         "x = y = 0), in metres")
    pixel, dist = row[inside] * cam.width + col[inside], np.linalg.norm(rel, axis=1)[inside]
    nearest = np.full(cam.width * cam.height, np.inf)
    np.minimum.at(nearest, pixel, dist)
    # The nearest surface of each pixel: its points within SURFACE_BAND of the nearest one,
    # averaged, which is the distance along the pixel's centre ray for a densely sampled
    # surface (the minimum alone reads short by up to half a pixel's footprint on a slanted
    # table: ~1 cm here), while points of a surface behind stay out.
    front = dist <= nearest[pixel] + SURFACE_BAND
    total = np.zeros_like(nearest)
    count = np.zeros_like(nearest)
    np.add.at(total, pixel[front], dist[front])
    np.add.at(count, pixel[front], 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        image = np.where(count > 0, total / count, table_image(cam).ravel())
    return np.clip(image, cam.near, cam.far).reshape(cam.height, cam.width).astype(np.float32)


def depth_to_cloud(depth: np.ndarray, intrinsics: tuple[float, float, float, float],
                   pose: tuple[float, ...], units: str = "m", name: str = "depth"
                   ) -> np.ndarray:
    """A z-depth image (OpenCV camera: x right, y down, z forward) with its intrinsics (fx, fy,
    cx, cy in pixels) and camera pose in the world (x, y, z, qw, qx, qy, qz) → world points.
    Zeros, NaN and infinities are holes (dropped); values must be metres after `units`."""
    image = np.asarray(depth)
    if image.ndim != 2:
        raise UsageError(f"{name}: shape {image.shape}; want one (H, W) depth image")
    if units not in DEPTH_UNITS:
        raise UsageError(f"depth units {units!r}: use one of {sorted(DEPTH_UNITS)}")
    if np.issubdtype(image.dtype, np.integer) and units == "m":
        raise UsageError(f"{name}: {image.dtype} values (an integer image is usually "
                         "millimetres): pass --depth-units mm")
    z = image.astype(np.float64) * DEPTH_UNITS[units]
    valid = np.isfinite(z) & (z > 0)
    if not valid.any():
        raise UsageError(f"{name}: no valid depth (every pixel is 0, NaN or infinite)")
    if z[valid].max() > MAX_SENSOR_RANGE:
        raise UsageError(f"{name}: depth up to {z[valid].max():.4g} m, beyond a sensor's "
                         f"{MAX_SENSOR_RANGE} m: millimetres? pass --depth-units mm")
    fx, fy, cx, cy = intrinsics
    if not (fx > 0 and fy > 0):
        raise UsageError(f"intrinsics fx={fx}, fy={fy}: focal lengths must be positive")
    rows, cols = np.nonzero(valid)
    zz = z[rows, cols]
    cam_pts = np.stack([(cols - cx) * zz / fx, (rows - cy) * zz / fy, zz], axis=1)
    return world_from_camera(cam_pts, pose)


def world_from_camera(points: np.ndarray, pose: tuple[float, ...]) -> np.ndarray:
    if len(pose) != 7:
        raise UsageError(f"camera pose has {len(pose)} values; want x,y,z,qw,qx,qy,qz")
    quat = np.asarray(pose[3:], dtype=np.float64)
    if not np.isclose(np.linalg.norm(quat), 1.0, atol=1e-3):
        raise UsageError(f"camera pose quaternion {quat.tolist()} is not unit length")
    return points @ quat_to_mat(quat / np.linalg.norm(quat)).T + np.asarray(pose[:3])


def load_npy(path: str | Path, option: str) -> np.ndarray:
    """An array from a .npy file given with `option`; a UsageError names both when it is not
    one (missing, empty, text, pickled)."""
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"{option} {path}: no such file")
    try:
        return np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise UsageError(f"{option} {path}: not a .npy array file ({exc})") from exc


def load_cloud(path: str | Path) -> np.ndarray:
    """World points (N, 3) from a .npy array or a .ply (or other trimesh-readable) file."""
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"--cloud {path}: no such file")
    if path.suffix == ".npy":
        points = load_npy(path, "--cloud")
    else:
        loaded = trimesh.load(path)
        points = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))))
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise UsageError(f"--cloud {path}: shape {points.shape}; want (N, 3) points in metres")
    points = np.asarray(points, dtype=np.float64)
    if not np.isfinite(points).all(axis=1).any():
        raise UsageError(f"--cloud {path}: no point with three finite coordinates")
    extent = float(np.nanmax(np.abs(points)))
    if extent > MAX_SENSOR_RANGE:
        raise UsageError(f"--cloud {path}: coordinates up to {extent:.4g}, beyond "
                         f"{MAX_SENSOR_RANGE} m: millimetres? divide by 1000")
    return points
