"""The user's entry point: `Grasper` (graspwgan.api) and `graspwgan grasp` on one's own mesh.

An untrained generator and critic stand in for the trained models (there are none in a fresh
clone); what is checked is the path a user relies on, not grasp quality: the mesh prepared in
the right units, grasps ranked by the critic, the trial run, the README example working.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
import torch
import trimesh
from typer.testing import CliRunner

from graspwgan.api import Grasper, cloud_to_image, depth_to_cloud, table_image
from graspwgan.api.seen import seen_solid
from graspwgan.cli import app
from graspwgan.core.errors import UsageError
from graspwgan.core.params import Params
from graspwgan.core.rotations import mat_to_quat
from graspwgan.gan.networks import Critic, DepthRange, Generator
from graspwgan.gan.trainer import save_model
from graspwgan.scene.depth import camera_axes, ray_directions, render_depth
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.trial import REASONS
from tests.conftest import PARAMS, REPO


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    params = Params.load(PARAMS)
    depth = DepthRange(params.camera.near, params.camera.far)
    out = tmp_path_factory.mktemp("models") / "ycb"
    out.mkdir()
    torch.manual_seed(0)
    save_model(Generator(params.model, depth, params.camera), "generator",
               out / "generator.pt", epochs=0)
    save_model(Critic(params.model, depth), "critic", out / "critic.pt", epochs=0)
    return out


@pytest.fixture(scope="module")
def can_mm(tmp_path_factory):
    path = tmp_path_factory.mktemp("mesh") / "can.stl"
    trimesh.creation.cylinder(radius=25, height=80, sections=48).export(path)  # millimetres
    return path


@pytest.fixture(scope="module")
def grasper(model_dir, tmp_path_factory):
    return Grasper.load(model_dir, PARAMS, tmp_path_factory.mktemp("work"))


def test_prepare_checks_units_and_rests_the_object(grasper, can_mm):
    with pytest.raises(UsageError, match=r"can.stl: 80 m across .*--units mm"):
        grasper.prepare(can_mm)
    obj = grasper.prepare(can_mm, units="mm")
    assert np.allclose(sorted(obj.size), [0.05, 0.05, 0.08], atol=2e-3)
    assert obj.mass == pytest.approx(600 * np.pi * 0.025**2 * 0.08, rel=0.05)
    assert grasper.prepare(can_mm, scale=0.001, mass=0.3).mass == 0.3


def test_grasps_are_the_critics_best_one_hot(grasper, can_mm):
    obj = grasper.prepare(can_mm, units="mm")
    best = grasper.grasps(obj, n=4, candidates=16, seed=3)
    scores = [g.score for g in best]
    assert len(best) == 4 and scores == sorted(scores, reverse=True)
    for g in best:
        assert sorted(g.vector[7:]) == [0, 0, 0, 1]
    image = grasper.depth_image(obj)
    assert np.allclose(grasper.scores(image, np.stack([g.vector for g in best])), scores)
    with pytest.raises(UsageError, match="candidates"):
        grasper.grasps(obj, n=20, candidates=16)


def test_simulate_gives_plain_trial_outcomes(grasper, can_mm):
    obj = grasper.prepare(can_mm, units="mm")
    best = grasper.grasps(obj, n=2)
    outcomes = grasper.simulate(obj, best)
    assert len(outcomes) == 2
    json.dumps([o.as_dict() for o in outcomes])  # plain Python values, no numpy scalars


def test_cli_grasp_prints_ranked_grasps_and_trials(model_dir, can_mm):
    res = CliRunner().invoke(app, ["grasp", "--mesh", str(can_mm), "--units", "mm",
                                   "--model", str(model_dir), "--params", str(PARAMS),
                                   "-n", "2", "--simulate"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert out["object"]["size_m"][2] == pytest.approx(0.08, abs=2e-3)
    assert [g["score"] for g in out["grasps"]] == sorted((g["score"] for g in out["grasps"]),
                                                         reverse=True)
    assert all("reason" in g["trial"] for g in out["grasps"])


def test_readme_example_runs(model_dir, can_mm, capsys):
    readme = (REPO / "README.md").read_text()
    block = re.search(r"<!-- grasper-example[^>]*-->\s*```python\n(.*?)```", readme, re.S)
    assert block, "README lost its Grasper example"
    code = block.group(1)
    assert len(code.strip().splitlines()) <= 10
    code = code.replace('"models/ycb"', repr(str(model_dir))).replace('"mug.stl"',
                                                                     repr(str(can_mm)))
    exec(compile(code, "README.md", "exec"), {})
    assert len(capsys.readouterr().out.strip().splitlines()) == 5


# -- sensor input: a point cloud or a real camera's depth image ------------------------------

def _box_scene_points(size=(0.06, 0.05, 0.08), n=400_000) -> tuple[PrimitiveObject, np.ndarray]:
    box = PrimitiveObject("b", "box", size, 0.1, 1.0)
    mesh = trimesh.creation.box(extents=size)
    mesh.apply_translation([0, 0, size[2] / 2])
    rng = np.random.default_rng(0)
    surface = trimesh.sample.sample_surface(mesh, n, seed=0)[0]
    table = np.column_stack([rng.uniform(-0.4, 0.4, (n, 2)), np.zeros(n)])
    return box, np.vstack([surface, table])


def test_a_cloud_gives_the_image_the_camera_would_render():
    params = Params.load(PARAMS)
    box, points = _box_scene_points()
    want = render_depth(box, params.camera)
    got = cloud_to_image(points, params.camera)
    err = np.abs(got - want)
    assert np.median(err) < 0.003 and np.mean(err < 0.01) > 0.9, (np.median(err), err.max())
    empty = cloud_to_image(np.empty((0, 3)), params.camera)
    assert np.allclose(empty, table_image(params.camera))  # holes read the bare table


def test_a_real_cameras_depth_image_round_trips():
    """The params camera as a 'real' OpenCV camera: its ray-distance image converted to
    z-depth with its intrinsics and pose, then back, gives the image again."""
    params = Params.load(PARAMS)
    cam = params.camera
    box = PrimitiveObject("b", "box", (0.06, 0.05, 0.08), 0.1, 1.0)
    ray = render_depth(box, cam).astype(np.float64)
    forward, right, up = camera_axes(cam)
    z = ray * (ray_directions(cam) @ forward).reshape(ray.shape)
    f = (cam.height / 2) / np.tan(np.radians(cam.fovy_deg) / 2)
    pose = (*cam.pos, *mat_to_quat(np.column_stack([right, -up, forward])))
    intrinsics = (f, f, cam.width / 2 - 0.5, cam.height / 2 - 0.5)
    back = cloud_to_image(depth_to_cloud(z, intrinsics, pose), cam)
    assert np.mean(np.abs(back - ray) < 0.002) > 0.95
    mm = (z * 1000).astype(np.uint16)
    with pytest.raises(UsageError, match="--depth-units mm"):
        depth_to_cloud(mm, intrinsics, pose)
    with pytest.raises(UsageError, match="millimetres"):
        depth_to_cloud(z * 1000, intrinsics, pose)
    assert np.allclose(depth_to_cloud(mm, intrinsics, pose, "mm"),
                       depth_to_cloud(np.floor(z * 1000) / 1000, intrinsics, pose), atol=1e-6)


def test_cli_grasp_from_a_cloud_and_bad_combinations(model_dir, tmp_path):
    _, points = _box_scene_points(n=50_000)
    np.save(tmp_path / "cloud.npy", points)
    run = CliRunner().invoke
    args = ["grasp", "--model", str(model_dir), "--params", str(PARAMS), "-n", "3"]
    res = run(app, [*args, "--cloud", str(tmp_path / "cloud.npy")])
    assert res.exit_code == 0, res.output
    assert len(json.loads(res.output)["grasps"]) == 3
    np.save(tmp_path / "mm.npy", points * 1000)
    assert "millimetres" in str(run(app, [*args, "--cloud", str(tmp_path / "mm.npy")]).exception)
    both = run(app, [*args, "--cloud", str(tmp_path / "cloud.npy"), "--mesh", "x.stl"])
    assert both.exit_code == 2 and "exactly one" in both.output
    np.save(tmp_path / "depth.npy", np.ones((48, 64), np.float32))
    nok = run(app, [*args, "--depth", str(tmp_path / "depth.npy")])
    assert "--intrinsics" in str(nok.exception)


# A RealSense D435-like camera: 640x480 z-depth in millimetres (uint16, 0 = no data), fx = fy =
# 615 px, 0.55 m from a box on the table, looking down at 40 degrees; 1 mm noise and holes.
REALSENSE = {"width": 640, "height": 480, "f": 615.0}


def realsense_depth(obj: PrimitiveObject) -> tuple[np.ndarray, tuple, tuple]:
    """The depth image, intrinsics (fx, fy, cx, cy) and pose (x, y, z, qw, qx, qy, qz)."""
    w, h, f = REALSENSE["width"], REALSENSE["height"], REALSENSE["f"]
    base = Params.load(PARAMS).camera
    cam = dataclasses.replace(base, pos=(0.05, -0.42, 0.40), lookat=(0.0, 0.0, 0.03), width=w,
                              height=h, fovy_deg=float(np.degrees(2 * np.arctan(h / 2 / f))))
    ray = render_depth(obj, cam).astype(np.float64)
    forward, right, up = camera_axes(cam)
    z = ray * (ray_directions(cam) @ forward).reshape(ray.shape)
    rng = np.random.default_rng(1)
    z += rng.normal(0.0, 0.001, z.shape)
    mm = np.round(z * 1000).astype(np.uint16)
    mm[rng.random(mm.shape) < 0.03] = 0  # dropouts
    mm[ray >= cam.far - 1e-6] = 0  # nothing in range
    pose = (*cam.pos, *mat_to_quat(np.column_stack([right, -up, forward])))
    return mm, (f, f, w / 2 - 0.5, h / 2 - 0.5), pose


def test_cli_grasp_from_a_realsense_like_depth_image_simulates_and_pictures(model_dir, tmp_path):
    box = PrimitiveObject("b", "box", (0.06, 0.05, 0.09), 0.1, 1.0)
    mm, intrinsics, pose = realsense_depth(box)
    np.save(tmp_path / "depth.npy", mm)
    res = CliRunner().invoke(app, [
        "grasp", "--depth", str(tmp_path / "depth.npy"), "--depth-units", "mm",
        "--intrinsics", ",".join(map(str, intrinsics)), "--camera-pose",
        ",".join(map(str, pose)), "--model", str(model_dir), "--params", str(PARAMS), "-n", "2",
        "--simulate"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    seen = out["object"]["seen_object"]
    # the hull of what the camera saw: the box's footprint and height, within a few mm
    assert sorted(seen["size_m"][:2]) == pytest.approx([0.05, 0.06], abs=0.006)
    assert seen["size_m"][2] == pytest.approx(0.09, abs=0.004)
    assert np.abs(seen["footprint_centre_m"]).max() < 0.006
    assert all(g["trial"]["reason"] in (None, *REASONS) for g in out["grasps"])


def test_the_seen_object_is_the_hull_of_the_points_and_their_footprint():
    box, points = _box_scene_points(n=20_000)
    moved = points + np.array([0.03, -0.02, 0.0])
    solid, shift = seen_solid(moved, "cloud")
    assert shift == pytest.approx([0.03, -0.02, 0.0], abs=1e-3)
    assert solid.extents == pytest.approx([0.06, 0.05, 0.08], abs=2e-3)
    assert solid.volume == pytest.approx(0.06 * 0.05 * 0.08, rel=0.05)
    with pytest.raises(UsageError, match="too few to make an object"):
        seen_solid(points[points[:, 2] < 0.001], "cloud")  # the bare table


def test_one_command_gives_grasps_outcomes_and_pictures_from_the_depth_image(model_dir,
                                                                             tmp_path):
    from tests.test_render import gl_backend

    backend, why = gl_backend()
    if backend is None:
        pytest.skip(f"no OpenGL backend for MuJoCo offscreen rendering ({why})")
    mm, intrinsics, pose = realsense_depth(PrimitiveObject("b", "box", (0.06, 0.05, 0.09),
                                                           0.1, 1.0))
    np.save(tmp_path / "depth.npy", mm)
    proc = subprocess.run(
        [sys.executable, "-m", "graspwgan.cli", "grasp", "--depth", "depth.npy",
         "--depth-units", "mm", "--intrinsics", ",".join(map(str, intrinsics)),
         "--camera-pose", ",".join(map(str, pose)), "--model", str(model_dir), "--params",
         str(PARAMS), "-n", "1", "--simulate", "--render", "pics"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
        env={**os.environ, "MUJOCO_GL": backend})
    assert proc.returncode == 0, proc.stderr
    grasp = json.loads(proc.stdout)["grasps"][0]
    assert "reason" in grasp["trial"]
    picture = tmp_path / grasp["pictures"][0]
    assert picture.read_bytes()[:4] == b"\x89PNG" and picture.stat().st_size > 20_000
