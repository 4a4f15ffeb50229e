"""Trial pictures (graspwgan.reports.render) and `graspwgan replay`.

Rendering needs an OpenGL backend, and MuJoCo fixes its backend when it is first imported:
inside a test session that already imported MuJoCo without MUJOCO_GL, no backend can be
chosen any more. So every picture is drawn in a fresh Python process with MUJOCO_GL set to a
backend probed once (`gl_backend`: egl, then osmesa); without one those tests skip, naming
why. The view geometry and the replay's argument and file errors need no GL and always run.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from graspwgan.baselines.planner import candidate_grasps
from graspwgan.cli import app
from graspwgan.core.errors import InputFileError, UsageError
from graspwgan.core.params import Params
from graspwgan.core.rotations import quat_to_mat
from graspwgan.objects.primitives import OBJECT_COLUMNS
from graspwgan.reports.render import (
    BACKGROUND,
    OBJECT_RGBA,
    TABLE_RGBA,
    render_model,
    view_directions,
)
from graspwgan.scene.spec import OBJECT_GEOM, TABLE_GEOM, PrimitiveObject
from graspwgan.sim.engine import simulate_table
from graspwgan.sim.trial import compiled_model
from tests.conftest import PARAMS, REPO

BOX = PrimitiveObject("box-render", "box", (0.05, 0.06, 0.07), 0.15, 1.0)
PROBE = ("import mujoco; r = mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 32, "
         "32); r.render(); print('ok')")


@functools.cache
def gl_backend() -> tuple[str | None, str]:
    """The first MUJOCO_GL backend that renders in a fresh process, or None and why not."""
    why = []
    for backend in ("egl", "osmesa"):
        proc = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                              timeout=120, env={**os.environ, "MUJOCO_GL": backend})
        if proc.returncode == 0 and "ok" in proc.stdout:
            return backend, ""
        why.append(f"{backend}: {(proc.stderr.strip().splitlines() or ['failed'])[-1][:160]}")
    return None, "; ".join(why)


@pytest.fixture(scope="module")
def gl() -> str:
    """The working backend; skips the test (with the probe's errors) where there is none."""
    backend, why = gl_backend()
    if backend is None:
        pytest.skip(f"no OpenGL backend for MuJoCo offscreen rendering ({why})")
    return backend


def run(args: list[str], env: dict[str, str | None]) -> subprocess.CompletedProcess:
    """`python args` in a fresh process with `env` on top of ours (None removes a variable)."""
    full = {k: v for k, v in os.environ.items() if k != "DVC_STAGE"}
    full.update({"PYTHONPATH": str(REPO), **env})
    return subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True,
                          timeout=300, env={k: v for k, v in full.items() if v is not None})


def cli(*args: str, env: dict[str, str | None]) -> subprocess.CompletedProcess:
    return run(["-m", "graspwgan.cli", *args], env)


@pytest.fixture(scope="module")
def params() -> Params:
    return Params.load(PARAMS)


@pytest.fixture(scope="module")
def good_grasp(params) -> np.ndarray:
    """The planner's best grasp of BOX: a top precision grasp that closes on the box."""
    return candidate_grasps(BOX, params.planner)[0].grasp


def object_pixels(image: np.ndarray) -> int:
    """Saturated orange (the object's render colour): red high, blue low."""
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return int(np.count_nonzero((r > 120) & (r - b > 90) & (g < r - 30)))


def hand_pixels(image: np.ndarray) -> int:
    """Light grey to white (the hand's materials), not the painted background."""
    img = image.astype(int)
    grey = (img.min(axis=-1) > 150) & (np.ptp(img, axis=-1) < 30)
    return int(np.count_nonzero(grey & np.any(img != BACKGROUND, axis=-1)))


# -- the views: from the grasp, above the table -----------------------------------------------

def test_views_of_top_and_side_grasps(params):
    """Both cameras sit 30-70° above the horizontal (never under the table or straight above
    the hand's back); the side camera's heading is perpendicular to the approach; the front
    camera is beyond the object, on the side the approach points to."""
    seen = set()
    for cand in candidate_grasps(BOX, params.planner):
        seen.add(cand.label.split(":")[1].split("-")[0])
        approach = -quat_to_mat(cand.grasp[3:7])[:, 1]
        views = view_directions(cand.grasp)
        for name, d in views.items():
            assert np.isclose(np.linalg.norm(d), 1.0)
            assert np.radians(29.9) <= np.arcsin(d[2]) <= np.radians(70.1), (cand.label, name)
        flat = np.array([approach[0], approach[1], 0.0])
        side = views["side"] * [1, 1, 0]
        assert abs(np.dot(side / np.linalg.norm(side), flat)) < 0.1, cand.label
        if np.linalg.norm(flat) > 0.3:  # a side approach: the front camera is beyond the box
            assert np.dot(views["front"], flat) > 0, cand.label
    assert seen == {"top", "side"}


def test_render_model_is_the_trial_physics_with_the_visual_meshes(params):
    """Colours, lights and the hand's visual shells are the picture's own: the cached model
    `run_trial` uses is untouched, and the bodies the physics moves weigh the same."""
    cached = compiled_model(BOX, 0.0, params.hand)
    before = cached.geom_rgba.copy(), cached.vis.headlight.ambient.copy()
    model = render_model(BOX, 0.0, params.hand)
    obj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, OBJECT_GEOM)
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    assert np.allclose(model.geom_rgba[obj], OBJECT_RGBA)
    assert np.allclose(model.geom_rgba[table], TABLE_RGBA)
    assert np.array_equal(cached.geom_rgba, before[0])
    assert np.array_equal(cached.vis.headlight.ambient, before[1])
    assert model.nmesh > cached.nmesh  # the hand's visual meshes, which trials leave out
    assert np.array_equal(model.body_mass, cached.body_mass)
    assert np.array_equal(model.body_inertia, cached.body_inertia)


# -- replay: argument and file errors, no GL needed --------------------------------------------

def fake_trials(path: Path, n: int, **drop: bool) -> Path:
    grasp = [0.0, -0.1, 0.1, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    table = pd.DataFrame({"object_id": [BOX.object_id] * n, "shape": ["box"] * n,
                          "yaw": [0.0] * n, "grasp": [grasp] * n, "method": ["baseline"] * n})
    table.drop(columns=[c for c, yes in drop.items() if yes]).to_parquet(path)
    return path


def replay_in_process(monkeypatch, *args: str):
    monkeypatch.setenv("MUJOCO_GL", os.environ.get("MUJOCO_GL", "egl"))  # replay sets it
    return CliRunner().invoke(app, ["replay", *args, "--params", str(PARAMS)])


def test_replay_row_out_of_range_names_the_file_and_its_rows(tmp_path, monkeypatch):
    trials = fake_trials(tmp_path / "trials.parquet", 3)
    res = replay_in_process(monkeypatch, str(trials), "--row", "3", "--out",
                            str(tmp_path / "x.png"))
    assert isinstance(res.exception, UsageError)
    assert str(trials) in str(res.exception) and "3 rows (0 to 2)" in str(res.exception)
    res = replay_in_process(monkeypatch, str(trials), "--row", "-1", "--out",
                            str(tmp_path / "x.png"))
    assert isinstance(res.exception, UsageError)
    assert not (tmp_path / "x.png").exists()


def test_replay_of_a_table_without_trial_columns_names_what_is_missing(tmp_path, monkeypatch):
    trials = fake_trials(tmp_path / "labels.parquet", 2, grasp=True, yaw=True)
    res = replay_in_process(monkeypatch, str(trials), "--row", "0", "--out",
                            str(tmp_path / "x.png"))
    assert isinstance(res.exception, InputFileError)
    assert str(trials) in str(res.exception) and "['yaw', 'grasp']" in str(res.exception)


def test_replay_of_a_file_that_is_not_parquet(tmp_path, monkeypatch):
    junk = tmp_path / "trials.parquet"
    junk.write_text("object_id,yaw\n")
    res = replay_in_process(monkeypatch, str(junk), "--row", "0", "--out",
                            str(tmp_path / "x.png"))
    assert isinstance(res.exception, InputFileError) and str(junk) in str(res.exception)


def test_replay_of_an_object_in_no_objects_table(tmp_path, monkeypatch):
    trials = fake_trials(tmp_path / "trials.parquet", 1)
    (tmp_path / "data" / "primitives").mkdir(parents=True)
    pd.DataFrame([{"object_id": "other", "shape": "box", "size_x": 0.05, "size_y": 0.05,
                   "size_z": 0.05, "mass": 0.1, "friction": 1.0, "split": "test"}],
                 columns=OBJECT_COLUMNS).to_parquet(tmp_path / "data/primitives/objects.parquet")
    res = replay_in_process(monkeypatch, str(trials), "--row", "0", "--out",
                            str(tmp_path / "x.png"), "--data-dir", str(tmp_path / "data"))
    assert isinstance(res.exception, InputFileError)
    assert "'box-render'" in str(res.exception)


def test_replay_errors_are_one_line_with_the_exit_code(tmp_path):
    trials = fake_trials(tmp_path / "trials.parquet", 2)
    proc = cli("replay", str(trials), "--row", "7", "--out", str(tmp_path / "x.png"),
               "--params", str(PARAMS), env={})
    assert proc.returncode == 2
    assert proc.stderr.strip() == (f"error: --row 7 is out of range: {trials} has 2 rows "
                                   "(0 to 1)")
    proc = cli("replay", str(trials), "--row", "0", "--out", str(tmp_path / "x.png"),
               "--size", "640by480", env={})
    assert proc.returncode == 2 and "WIDTHxHEIGHT" in proc.stderr


# -- pictures (GL) ---------------------------------------------------------------------------

FRAMES = """
import json, sys
import numpy as np
from graspwgan.core.params import Params
from graspwgan.core.rotations import quat_to_mat
from graspwgan.reports.render import render_frames
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.trial import run_trial
p = Params.load(sys.argv[1])
obj = PrimitiveObject("box-render", "box", (0.05, 0.06, 0.07), 0.15, 1.0)
grasp = np.array(json.loads(sys.argv[2]))
frames, outcome = render_frames(obj, grasp, p.hand, p.simulation, width=160, height=120)
np.savez(sys.argv[3], images=np.stack([f.image for f in frames]),
         names=np.array([f"{f.view}:{f.moment}" for f in frames]))
print(json.dumps({"render": outcome.as_dict(),
                  "trial": run_trial(obj, grasp, p.hand, p.simulation).as_dict()}))
"""


def test_picture_of_a_good_grasp_shows_object_and_hand_in_every_frame(tmp_path, gl,
                                                                      good_grasp):
    out = tmp_path / "frames.npz"
    code = FRAMES.replace("sys.argv[1]", repr(str(PARAMS))).replace(
        "sys.argv[2]", repr(json.dumps(good_grasp.tolist()))).replace(
        "sys.argv[3]", repr(str(out)))
    proc = run(["-c", code], {"MUJOCO_GL": gl})
    assert proc.returncode == 0, proc.stderr[-2000:]
    outcomes = json.loads(proc.stdout.strip().splitlines()[-1])
    assert outcomes["render"] == outcomes["trial"]  # the picture model's physics is the trial's
    frames = np.load(out)
    names, images = list(frames["names"]), frames["images"]
    assert {n.split(":")[0] for n in names} == {"side", "front"}
    assert len(names) >= 6 and any("lifted" in n for n in names)
    for name, image in zip(names, images, strict=True):
        assert image.shape == (120, 160, 3)
        assert object_pixels(image) > 0.005 * image[..., 0].size, name  # object tracked
        assert hand_pixels(image) > 0.02 * image[..., 0].size, name
        assert len(np.unique(image.reshape(-1, 3), axis=0)) > 100, name  # lit, not flat


def box_objects_table(tmp_path) -> Path:
    """A data dir whose primitives objects table holds BOX, as prep_primitives writes it."""
    data = tmp_path / "data"
    (data / "primitives").mkdir(parents=True)
    sx, sy, sz = BOX.size
    pd.DataFrame([{"object_id": BOX.object_id, "shape": BOX.shape, "size_x": sx, "size_y": sy,
                   "size_z": sz, "mass": BOX.mass, "friction": BOX.friction, "split": "test"}],
                 columns=OBJECT_COLUMNS).to_parquet(data / "primitives" / "objects.parquet")
    return data


def test_replay_renders_row_0_of_a_trials_table(tmp_path, gl, params, good_grasp):
    data = box_objects_table(tmp_path)
    table = pd.DataFrame({"object_id": [BOX.object_id], "shape": [BOX.shape], "yaw": [0.0],
                          "method": ["baseline"], "grasp": [good_grasp.tolist()]})
    sim_cfg = dataclasses.replace(params.simulation, workers=1)
    trials = simulate_table(table, [BOX], sim_cfg, params.hand)
    trials.assign(grasp=trials["grasp"].map(list)).to_parquet(tmp_path / "trials.parquet")
    png = tmp_path / "replay.png"
    proc = cli("replay", str(tmp_path / "trials.parquet"), "--row", "0", "--out", str(png),
               "--params", str(PARAMS), "--data-dir", str(data), "--size", "200x150",
               env={"MUJOCO_GL": gl})
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == str(png)
    import matplotlib.image

    picture = (matplotlib.image.imread(png)[..., :3] * 255).astype(np.uint8)
    assert picture.shape[1] > 4 * 200  # the key moments side by side
    assert object_pixels(picture) > 0 and hand_pixels(picture) > 0


@pytest.mark.skipif(sys.platform != "linux", reason="GLFW needs no display off Linux")
def test_replay_without_gl_is_one_line_render_error(tmp_path, params, good_grasp):
    """GLFW without a display stands in for a machine without EGL and OSMesa."""
    data = box_objects_table(tmp_path)
    trials = fake_trials(tmp_path / "trials.parquet", 1)
    pd.read_parquet(trials).assign(grasp=[good_grasp.tolist()]).to_parquet(trials)
    env = {"MUJOCO_GL": "glfw", "DISPLAY": None, "WAYLAND_DISPLAY": None,
           "PYTHONWARNINGS": "ignore"}  # GLFW's own warnings are not the command's output
    proc = cli("replay", str(trials), "--row", "0", "--out", str(tmp_path / "x.png"),
               "--params", str(PARAMS), "--data-dir", str(data), env=env)
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: MuJoCo offscreen rendering needs")
    assert not (tmp_path / "x.png").exists()
