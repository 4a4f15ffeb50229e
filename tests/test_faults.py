"""The fault table: each row a bad input or a broken environment, the one-line error it must
give (its exit code and the words that name the thing) and what it must leave on disk.

Commands run as a user runs them (`python -m stages.<name>`, `graspwgan ...`) in a scratch
folder, so the assertions are on what a person sees: stderr, the exit code, the files.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from graspwgan.core.errors import GraspwganError, InputFileError, MeshError, ShardDataError
from graspwgan.core.params import Params
from graspwgan.gan.batches import load_shard
from graspwgan.gan.trainer import try_resume
from graspwgan.objects.meshes import load_mesh
from graspwgan.objects.ycb import directory_sources
from tests.conftest import PARAMS, REPO


def run(cwd: Path, *args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    outer = {k: v for k, v in os.environ.items() if k != "DVC_STAGE"}  # as if run by hand
    full = {**outer, "PYTHONPATH": str(REPO), **(env or {})}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=full, capture_output=True,
                          text=True, timeout=300)


def params_with(tmp_path: Path, dotted: str, value) -> Path:
    data = yaml.safe_load(PARAMS.read_text())
    node = data
    *parents, leaf = dotted.split(".")
    for part in parents:
        node = node[part]
    node[leaf] = value
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def left_on_disk(folder: Path) -> set[str]:
    """Every file under `folder` except the params and dvc.yaml the test wrote."""
    return {str(p.relative_to(folder)) for p in folder.rglob("*")
            if p.is_file() and p.name not in ("params.yaml", "dvc.yaml")}


def one_line(proc: subprocess.CompletedProcess) -> str:
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    return lines[0]


# -- params: refused before any work, naming the key; nothing written ---------------------

@pytest.mark.parametrize(("dotted", "value", "words"), [
    ("prep_primitives.density", float("inf"), "prep_primitives.density: inf is not allowed"),
    ("prep_primitives.seed", -1, "prep_primitives.seed: -1 is out of range"),
    ("camera.width", 64, "camera.width, camera.height: 64x32"),
    ("train.primitives.lr", float("inf"), "train.primitives.lr: inf is not allowed"),
])
def test_bad_param_stops_the_stage_before_any_work(tmp_path, dotted, value, words):
    params_with(tmp_path, dotted, value)
    proc = run(tmp_path, "-m", "stages.prep_primitives")
    assert proc.returncode == 2 and words in one_line(proc)
    assert not (tmp_path / "data").exists()


def test_misspelt_section_is_refused(tmp_path):
    data = yaml.safe_load(PARAMS.read_text())
    data["primitves"] = data.pop("prep_primitives")
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(data))
    proc = run(tmp_path, "-m", "stages.prep_primitives")
    assert proc.returncode == 2 and "primitves: unknown parameter" in one_line(proc)
    assert left_on_disk(tmp_path) == set()


def test_unknown_dataset_is_a_usage_error(tmp_path):
    (tmp_path / "params.yaml").write_text(PARAMS.read_text())
    proc = run(tmp_path, "-m", "stages.augment", "--dataset", "banana")
    assert proc.returncode == 2 and "unknown dataset 'banana'" in one_line(proc)
    assert left_on_disk(tmp_path) == set()


def test_missing_input_is_a_runtime_error_naming_the_file(tmp_path):
    (tmp_path / "params.yaml").write_text(PARAMS.read_text())
    proc = run(tmp_path, "-m", "stages.label_primitives")
    assert proc.returncode == 1 and "data/primitives/objects.parquet" in one_line(proc)
    assert left_on_disk(tmp_path) == set()


def test_debug_shows_the_traceback(tmp_path):
    (tmp_path / "params.yaml").write_text(PARAMS.read_text())
    proc = run(tmp_path, "-m", "stages.label_primitives", "--debug")
    assert proc.returncode == 1 and "Traceback" in proc.stderr
    assert left_on_disk(tmp_path) == set()


# -- under DVC: outputs checked before work, recovery named in the error -------------------

def test_unwritable_output_stops_a_dvc_stage_before_any_work(tmp_path):
    (tmp_path / "params.yaml").write_text(PARAMS.read_text())
    (tmp_path / "dvc.yaml").write_text((REPO / "dvc.yaml").read_text())
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "primitives").write_text("a file where the output folder must be")
    proc = run(tmp_path, "-m", "stages.prep_primitives", env={"DVC_STAGE": "prep_primitives"})
    line = one_line(proc)
    assert proc.returncode == 1 and "cannot write data/primitives/objects.parquet" in line
    assert "git checkout reports/" in line
    assert left_on_disk(tmp_path) == {"data/primitives"}  # only the file that was in the way


def test_unwritable_folder_is_seen(tmp_path):
    from graspwgan.core.outputs import unwritable

    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    try:
        expected = [] if os.geteuid() == 0 else [locked / "x" / "out.json"]  # root writes anyway
        assert unwritable([locked / "x" / "out.json", tmp_path / "free.json"]) == expected
    finally:
        locked.chmod(0o700)


def test_a_failed_dvc_stage_says_how_to_get_the_old_outputs_back(tmp_path):
    (tmp_path / "params.yaml").write_text(PARAMS.read_text())
    (tmp_path / "dvc.yaml").write_text((REPO / "dvc.yaml").read_text())
    proc = run(tmp_path, "-m", "stages.evaluate_primitives",
               env={"DVC_STAGE": "evaluate_primitives"})
    line = one_line(proc)
    assert proc.returncode == 1 and "dvc checkout evaluate_primitives" in line
    assert left_on_disk(tmp_path) == set()


# -- graspwgan sample: depth files checked for format, units and range ---------------------

@pytest.fixture(scope="module")
def generator_dir(tmp_path_factory) -> Path:
    from graspwgan.gan.networks import Generator
    from graspwgan.gan.trainer import save_model
    from tests.test_wgan import DEPTH, MODEL

    out = tmp_path_factory.mktemp("model")
    torch.manual_seed(0)
    save_model(Generator(MODEL, DEPTH), "generator", out / "generator.pt", epochs=0)
    return out


@pytest.mark.parametrize(("content", "words"), [
    (b"", "not a .npy array file"),
    (b"0.5 0.5 0.5\n", "not a .npy array file"),
    (np.full((32, 32), 500, np.uint16), "uint16 values; depth must be float metres"),
    (np.full((32, 32), 450.0), "millimetres"),
    (np.full((32, 32), -0.2), "values in [-0.2"),
    (np.full((480, 640), 0.5), "shape (480, 640)"),
    (np.where(np.eye(32) > 0, np.nan, 0.5), "NaN or infinite"),
])
def test_sample_refuses_depth_it_cannot_use(tmp_path, generator_dir, content, words):
    path = tmp_path / "depth.npy"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        np.save(path, content)
    proc = run(tmp_path, "-m", "graspwgan.cli", "sample", "--model", str(generator_dir),
               "--depth", str(path))
    assert proc.returncode == 2 and words in one_line(proc)


def test_sample_takes_a_good_depth_image(tmp_path, generator_dir):
    np.save(tmp_path / "depth.npy", np.full((32, 32), 0.6, np.float32))
    proc = run(tmp_path, "-m", "graspwgan.cli", "sample", "--model", str(generator_dir),
               "--depth", str(tmp_path / "depth.npy"), "-n", "2")
    assert proc.returncode == 0 and proc.stdout.strip().startswith("[")
    first = json.loads(proc.stdout)[0]  # one-hot by default: it chains into `simulate`
    grasp = ",".join(str(first[k]) for k in ("px", "py", "pz", "qw", "qx", "qy", "qz",
                                            "t0", "t1", "t2", "t3"))
    (tmp_path / "params.yaml").write_text(PARAMS.read_text())
    trial = run(tmp_path, "-m", "graspwgan.cli", "simulate", "--grasp", grasp)
    assert trial.returncode == 0 and "success" in json.loads(trial.stdout)


@pytest.mark.parametrize("args, words", [
    (["simulate", "--grasp", "1,2,3"], "11 values"),
    (["simulate", "--shape", "banana"], "'banana' is not one of 'box', 'cylinder', 'sphere'"),
    (["simulate", "--size", "0.05"], "'--size' requires 3 arguments"),
    (["nosuch"], "No such command 'nosuch'"),
    (["sample", "--model", "m", "--depth", "d.npy", "--latents", "sobol"],
     "'sobol' is not one of 'uniform', 'stratified'"),
])
def test_a_usage_error_is_one_line_and_exit_2(tmp_path, args, words):
    (tmp_path / "params.yaml").write_text(PARAMS.read_text())
    proc = run(tmp_path, "-m", "graspwgan.cli", *args)
    assert proc.returncode == 2 and words in one_line(proc)


NON_FINITE_OPTIONS = [
    (["simulate", "--size", "nan", "0.05", "0.05", "--planner-rank", "0"], "--size"),
    (["simulate", "--yaw", "inf", "--planner-rank", "0"], "--yaw"),
    (["grasp", "--depth", "d.npy", "--intrinsics", "300,300,nan,120",
      "--camera-pose", "0,0,1,1,0,0,0"], "--intrinsics"),
    (["grasp", "--depth", "d.npy", "--intrinsics", "300,300,160,120",
      "--camera-pose", "0,0,inf,1,0,0,0"], "--camera-pose"),
    (["grasp", "--mesh", "m.stl", "--scale", "inf"], "--scale"),
]


@pytest.mark.parametrize(("args", "option"), NON_FINITE_OPTIONS,
                         ids=[a[1] for a in NON_FINITE_OPTIONS])
def test_non_finite_command_line_numbers_are_refused_naming_the_option(tmp_path, args, option):
    proc = run(tmp_path, "-m", "graspwgan.cli", *args)
    assert proc.returncode == 2 and option in proc.stderr and "finite" in proc.stderr
    assert list(tmp_path.iterdir()) == []  # refused before anything was read or written


def test_a_cloud_without_a_usable_point_is_refused(tmp_path):
    from graspwgan.api.views import cloud_to_image, load_cloud
    from graspwgan.core.errors import UsageError

    np.save(tmp_path / "nan.npy", np.full((50, 3), np.nan))
    with pytest.raises(UsageError, match="nan.npy: no point with three finite coordinates"):
        load_cloud(tmp_path / "nan.npy")
    behind = np.tile([0.0, 0.0, -5.0], (50, 1))  # 5 m under the table: outside the view
    with pytest.raises(UsageError, match="none of the cloud's 50 finite points is in the"):
        cloud_to_image(behind, Params.load(PARAMS).camera, require_view=True)


# -- files: damaged inputs are named, never half-used --------------------------------------

def test_truncated_obj_is_refused(tmp_path):
    lines = ["v 0 0 0", "v 0.05 0 0", "v 0 0.05 0", "v 0 0 0.05", "f 1 2 3", "f 1 2 4",
             "f 1 3 4", "f 2 3 4"]
    whole = tmp_path / "whole.obj"
    whole.write_text("\n".join(lines) + "\n")
    assert len(load_mesh(whole).faces) == 4
    cut = tmp_path / "cut.obj"
    cut.write_text("\n".join(lines)[:-2])  # ends mid-line, as a copy cut short does
    with pytest.raises(MeshError, match="cut.obj ends mid-line: it is truncated"):
        load_mesh(cut)


def test_folder_with_only_nontextured_stl_is_an_object(tmp_path, capsys):
    (tmp_path / "001_thing" / "google_16k").mkdir(parents=True)
    (tmp_path / "001_thing" / "google_16k" / "nontextured.stl").write_bytes(b"x")
    (tmp_path / "002_empty" / "google_16k").mkdir(parents=True)
    sources = directory_sources(tmp_path)
    assert [s.path.name for s in sources] == ["nontextured.stl"]
    assert "002_empty" in capsys.readouterr().err


def test_prep_ycb_with_no_usable_object_fails_saying_why(tmp_path):
    from graspwgan.objects.ycb import prep_ycb

    for name in ("001_a", "002_b"):
        (tmp_path / name / "google_16k").mkdir(parents=True)
        (tmp_path / name / "google_16k" / "textured.obj").write_text("v 0 0 0\n")
    cfg = dataclasses.replace(Params.load(PARAMS).prep_ycb, source="directory",
                              root=str(tmp_path), names=())
    with pytest.raises(GraspwganError, match="none of the 2 objects tried is usable"):
        prep_ycb(cfg, tmp_path / "out", progress=False)


def test_an_empty_split_stops_a_stage_naming_the_table(tmp_path):
    table = tmp_path / "data" / "primitives" / "objects.parquet"
    table.parent.mkdir(parents=True)
    from graspwgan.objects.primitives import sample_primitives

    objects = sample_primitives(Params.load(PARAMS).prep_primitives).head(4)
    objects.assign(split="test").to_parquet(table)
    (tmp_path / "params.yaml").write_text(PARAMS.read_text())
    proc = run(tmp_path, "-m", "stages.label_primitives")
    assert proc.returncode == 1, proc.stderr
    assert "objects.parquet: no train objects (splits there: {'test': 4})" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "reports").exists()  # nothing written


def test_labels_with_no_grasp_stop_before_the_shards(tmp_path):
    from graspwgan.data.labels import NoLabelsError, primitive_labels
    from graspwgan.scene.spec import PrimitiveObject

    params = Params.load(PARAMS)
    too_wide = PrimitiveObject("crate", "box", (0.3, 0.3, 0.2), 1.0, 1.0)
    with pytest.raises(NoLabelsError, match="label_primitives: no grasp label for any of the 1 "
                       "training objects .*declines"):
        primitive_labels([too_wide], params)


def test_truncated_shard_is_named(tmp_path):
    from tests.test_wgan import write_toy_shards

    shards = write_toy_shards(tmp_path / "toy")
    first = sorted(shards.glob("*.parquet"))[0]
    first.write_bytes(first.read_bytes()[:500])
    with pytest.raises(ShardDataError, match=f"shard {first} is unreadable"):
        load_shard(first)


def test_truncated_checkpoint_is_named(tmp_path):
    path = tmp_path / "checkpoint.pt"
    torch.save({"format": "x"}, path)
    path.write_bytes(path.read_bytes()[:40])
    with pytest.raises(InputFileError, match="checkpoint.pt is unreadable"):
        try_resume(None, path, {}, 1)  # type: ignore[arg-type]


# -- outputs as a set ---------------------------------------------------------------------

def test_a_failure_while_writing_outputs_leaves_the_old_ones_untouched(tmp_path):
    from graspwgan.core.atomic import output_set, write_text

    (tmp_path / "trials.txt").write_text("old trials")
    (tmp_path / "table.md").write_text("old table")
    with pytest.raises(PermissionError), output_set():
        write_text("new trials", tmp_path / "trials.txt")
        raise PermissionError("reports/ is not writable")
    assert (tmp_path / "trials.txt").read_text() == "old trials"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.md", "trials.txt"]
    with output_set():
        write_text("new trials", tmp_path / "trials.txt")
        assert (tmp_path / "trials.txt").read_text() == "old trials"  # not yet
        write_text("new table", tmp_path / "table.md")
    assert (tmp_path / "trials.txt").read_text() == "new trials"
    assert (tmp_path / "table.md").read_text() == "new table"


def test_an_output_that_cannot_be_replaced_stops_the_set_before_any_move(tmp_path):
    from graspwgan.core.atomic import output_set, write_text

    (tmp_path / "labels.txt").write_text("old labels")
    (tmp_path / "metrics.json").mkdir()  # a folder where the file must go
    with pytest.raises(GraspwganError, match="metrics.json is a folder"), output_set():
        write_text("new labels", tmp_path / "labels.txt")
        write_text("{}", tmp_path / "metrics.json")
    assert (tmp_path / "labels.txt").read_text() == "old labels"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["labels.txt", "metrics.json"]


def test_metrics_json_writes_null_not_nan(tmp_path):
    """An empty cell's rate is NaN in pandas; bare NaN is not JSON, so it is written null."""
    from graspwgan.core.atomic import write_json

    path = tmp_path / "m.json"
    write_json({"rate": float("nan"), "cells": [1.0, float("inf")], "n": 3}, path)
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"cells": [1.0, None], "n": 3, "rate": None}
