"""Depth images by ray casting the MuJoCo scene (`mujoco.mj_multiRay`).

A pinhole camera at `camera.pos` looks at `camera.lookat` (world z up, image rows top to
bottom, columns left to right). Each pixel value is the distance in metres *along the ray* to
the first surface; rays that hit nothing, or hit beyond `far`, read `far`; hits closer than
`near` read `near`. The table plane and the object are the very geoms the simulator collides.
"""

from __future__ import annotations

import functools

import mujoco
import numpy as np

from graspwgan.core.params import CameraConfig
from graspwgan.core.rotations import quat_about_z
from graspwgan.scene.spec import OBJECT_BODY, PrimitiveObject, build_scene_spec


def camera_axes(cam: CameraConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit forward, right and up vectors of the camera in the world frame."""
    forward = np.subtract(cam.lookat, cam.pos).astype(np.float64)
    forward /= np.linalg.norm(forward)
    ref = np.array([0.0, 0.0, 1.0]) if abs(forward[2]) < 0.999 else np.array([0.0, 1.0, 0.0])
    right = np.cross(forward, ref)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return forward, right, up


def ray_directions(cam: CameraConfig) -> np.ndarray:
    """Unit ray directions (H*W, 3) through the pixel centres, row-major from the top left."""
    return _ray_directions(cam).copy()


@functools.lru_cache(maxsize=8)
def _ray_directions(cam: CameraConfig) -> np.ndarray:
    """`ray_directions`, once per camera: it costs more than a heading of one image."""
    forward, right, up = camera_axes(cam)
    half_h = np.tan(np.deg2rad(cam.fovy_deg) / 2)
    half_w = half_h * cam.width / cam.height
    u = (np.arange(cam.width) + 0.5) / cam.width * 2 - 1
    v = 1 - (np.arange(cam.height) + 0.5) / cam.height * 2
    uu, vv = np.meshgrid(u * half_w, v * half_h)
    dirs = forward + uu[..., None] * right + vv[..., None] * up
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    return dirs.reshape(-1, 3)


def object_points(depth_images: np.ndarray, cam: CameraConfig,
                  table_margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Back-projected world points (B, H*W, 3) of images (B, H, W) or (B, H*W), and the mask
    (B, H*W) of those on the object: hits short of `far` and above `table_margin`."""
    depth = np.asarray(depth_images, dtype=np.float64).reshape(len(depth_images),
                                                               cam.width * cam.height)
    points = np.asarray(cam.pos) + ray_directions(cam)[None] * depth[..., None]
    return points, object_mask(depth, cam, table_margin)


def object_mask(depth: np.ndarray, cam: CameraConfig, table_margin: float) -> np.ndarray:
    """The pixels (B, H*W) of depth images (B, H*W) in metres that hit the object: short of
    `far`, and back-projected above `table_margin` (z computed as in `object_points`)."""
    depth = np.asarray(depth, dtype=np.float64)
    height = cam.pos[2] + ray_directions(cam)[:, 2] * depth
    return (depth < cam.far - 1e-6) & (height > table_margin)


class DepthRenderer:
    """Renders depth images of one compiled scene; reuses its buffers across calls."""

    def __init__(self, cam: CameraConfig) -> None:
        self.cam = cam
        self._dirs = np.ascontiguousarray(ray_directions(cam).ravel())
        self._pnt = np.asarray(cam.pos, dtype=np.float64)
        n = cam.width * cam.height
        self._geomid = np.zeros(n, dtype=np.int32)
        self._dist = np.zeros(n, dtype=np.float64)

    def render(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """Depth image (H, W) float32 of the scene in `data` (kinematics must be current)."""
        n = self.cam.width * self.cam.height
        mujoco.mj_multiRay(model, data, self._pnt, self._dirs, None, 1, -1,
                           self._geomid, self._dist, None, n, self.cam.far)
        depth = np.where(self._geomid < 0, self.cam.far, self._dist)
        depth = np.clip(depth, self.cam.near, self.cam.far)
        return depth.reshape(self.cam.height, self.cam.width).astype(np.float32)

    def render_rotations(self, obj: PrimitiveObject, yaws: np.ndarray) -> np.ndarray:
        """Depth images (len(yaws), H, W) of `obj` at rest, rotated by each yaw about world z.

        The scene is compiled once; each rotation sets the object body's orientation and
        recomputes kinematics, which is the same geometry as a scene built at that yaw.
        """
        model = build_scene_spec(obj, yaw=0.0, free=False).compile()
        data = mujoco.MjData(model)
        body = model.body(OBJECT_BODY).id
        images = np.empty((len(yaws), self.cam.height, self.cam.width), dtype=np.float32)
        for i, yaw in enumerate(yaws):
            model.body_quat[body] = quat_about_z(float(yaw))
            mujoco.mj_kinematics(model, data)
            images[i] = self.render(model, data)
        return images


def render_depth(obj: PrimitiveObject, cam: CameraConfig, yaw: float = 0.0) -> np.ndarray:
    """One depth image of `obj` at rest rotated by `yaw` (convenience for tools and tests)."""
    return DepthRenderer(cam).render_rotations(obj, np.array([yaw]))[0]


def object_yaws(n: int, seed: int) -> np.ndarray:
    """Seeded yaw of each of `n` objects, uniform over [-π, π)."""
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, size=n)


def render_at_yaws(objects: list[PrimitiveObject], yaws: np.ndarray, cam: CameraConfig
                   ) -> np.ndarray:
    """Depth image (N, H, W) of each object at its yaw."""
    renderer = DepthRenderer(cam)
    return np.stack([renderer.render_rotations(o, np.array([y]))[0]
                     for o, y in zip(objects, yaws, strict=True)])
