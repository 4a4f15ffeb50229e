"""Ray-cast depth against closed-form depth for a box's top face and a sphere."""

import dataclasses

import numpy as np
import pytest

from graspwgan.core.params import CameraConfig
from graspwgan.scene.depth import ray_directions, render_depth
from graspwgan.scene.spec import PrimitiveObject


def _obj(shape, size):
    return PrimitiveObject("t", shape, size, mass=0.1, friction=1.0)


def test_box_top_face_matches_closed_form(camera):
    sx, sy, sz = 0.10, 0.08, 0.06
    depth = render_depth(_obj("box", (sx, sy, sz)), camera).ravel()
    dirs, origin = ray_directions(camera), np.asarray(camera.pos)
    t = (sz - origin[2]) / dirs[:, 2]
    hit = origin + t[:, None] * dirs
    inside = (np.abs(hit[:, 0]) < sx / 2 - 0.004) & (np.abs(hit[:, 1]) < sy / 2 - 0.004)
    assert inside.sum() >= 10
    np.testing.assert_allclose(depth[inside], t[inside], atol=1e-5)


def test_sphere_matches_ray_sphere_intersection(camera):
    r = 0.05
    depth = render_depth(_obj("sphere", (2 * r, 2 * r, 2 * r)), camera).ravel()
    dirs, origin = ray_directions(camera), np.asarray(camera.pos)
    oc = origin - np.array([0.0, 0.0, r])
    b = dirs @ oc
    disc = b**2 - (oc @ oc - r**2)
    hits = disc > 1e-4
    assert hits.sum() >= 20
    t = -b[hits] - np.sqrt(disc[hits])
    np.testing.assert_allclose(depth[hits], t, atol=1e-5)


def test_misses_read_far_and_table_is_seen(camera):
    cam = dataclasses.replace(camera, pos=(0.0, -0.4, 0.3), lookat=(0.0, 0.0, 0.35))
    depth = render_depth(_obj("sphere", (0.04,) * 3), cam)
    assert depth.shape == (cam.height, cam.width) and depth.dtype == np.float32
    assert np.isclose(depth[0].max(), cam.far)  # looking up, above the horizon
    table = render_depth(_obj("sphere", (0.04,) * 3), camera)
    assert table[-1].max() < camera.far  # bottom row sees the table plane


def test_box_rotation_changes_image_but_sphere_does_not(camera):
    box = _obj("box", (0.12, 0.04, 0.05))
    assert not np.allclose(render_depth(box, camera, 0.0), render_depth(box, camera, 0.7))
    ball = _obj("sphere", (0.06,) * 3)
    np.testing.assert_allclose(render_depth(ball, camera, 0.0), render_depth(ball, camera, 0.7),
                               atol=1e-6)


def test_bad_camera_is_rejected():
    from graspwgan.core.errors import ConfigError
    with pytest.raises(ConfigError, match="camera.near"):
        CameraConfig(pos=(0, 0, 1), lookat=(0, 0, 0), fovy_deg=30, width=32, height=32,
                     near=2.0, far=1.0)
