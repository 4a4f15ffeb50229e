"""End to end: the real DVC pipeline on a tiny profile, in a temporary git copy of the repo.

Checks what the user relies on: `dvc repro` runs the whole DAG; a second run does nothing; a
change of one param reruns only the stages that use it and what follows; and on a branch that
changes a param, `dvc params diff` and `dvc metrics diff` against main show the change.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from graspwgan.core.config import read_yaml
from graspwgan.core.params import Params
from graspwgan.core.profiles import write_profile
from graspwgan.data.shards import validate_shards
from tests.conftest import PARAMS, REPO

TINY = read_yaml(REPO / "params-tiny.yaml")  # the profile of `make tiny`

pytestmark = pytest.mark.slow


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env.update(GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@t", GIT_COMMITTER_NAME="t",
               GIT_COMMITTER_EMAIL="t@t", DVC_NO_ANALYTICS="1")
    return env


def _run(cwd: Path, *cmd: str) -> str:
    proc = subprocess.run(cmd, cwd=cwd, env=_env(), capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(cmd)} failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout + proc.stderr


def _dvc(cwd: Path, *args: str) -> str:
    return _run(cwd, sys.executable, "-m", "dvc", *args)


def _set(repo: Path, dotted: str, value) -> None:
    data = yaml.safe_load((repo / "params.yaml").read_text())
    node = data
    *parents, leaf = dotted.split(".")
    for p in parents:
        node = node[p]
    node[leaf] = value
    (repo / "params.yaml").write_text(yaml.safe_dump(data, sort_keys=False))


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    """A git copy of the tracked (and untracked, not ignored) files, with the tiny profile."""
    dest = tmp_path_factory.mktemp("e2e") / "repo"
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=REPO,
                           capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        src = REPO / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    for stale in ("dvc.lock", "reports"):
        shutil.rmtree(dest / stale, ignore_errors=True) if (dest / stale).is_dir() else \
            (dest / stale).unlink(missing_ok=True)
    write_profile(PARAMS, TINY, dest / "params.yaml")
    _run(dest, "git", "init", "-q", "-b", "main")
    # One cache for every copy of the session: a later module's copy (the queue's sweep)
    # restores the stages an earlier one ran from DVC's run-cache instead of rerunning them.
    _dvc(dest, "cache", "dir", "--local", str(tmp_path_factory.getbasetemp() / "dvc-cache"))
    _run(dest, "git", "add", "-A")
    _run(dest, "git", "commit", "-qm", "tiny profile")
    return dest


def _ran(log: str) -> set[str]:
    return {line.split("'")[1] for line in log.splitlines() if line.startswith("Running stage")}


def test_repro_runs_the_dag_then_nothing(repo):
    log = _dvc(repo, "repro")
    assert {"prep_primitives", "label_primitives", "augment@primitives", "train@primitives",
            "train_success", "evaluate_primitives", "latent", "prep_ycb", "sample_ycb",
            "train_ranker", "plan_ycb", "label_ycb", "augment@ycb", "train@ycb",
            "evaluate_ycb", "evaluate_own@fixtures", "plots", "baselines_primitives",
            "baselines_ycb"} <= _ran(log)
    labels = pd.read_parquet(repo / "data/labels/primitives.parquet")
    top_k = Params.load(repo / "params.yaml").label_primitives.top_k
    assert 0 < len(labels) <= 6 * top_k  # the sim filter keeps up to top_k per object
    assert (labels.groupby("object_id")["rank"].max() < top_k).all()
    assert validate_shards(repo / "data/shards/primitives") == len(labels) * 2  # 2 rotations
    metrics = json.loads((repo / "reports/metrics/primitives.json").read_text())
    assert metrics["baseline"]["trials"] == 6
    assert (repo / "reports/table1.md").read_text().startswith("# Table 1")
    assert list((repo / "reports/figures/latent").glob("latent_*.png"))
    own = (repo / "reports/own/fixtures.md").read_text()
    assert own.startswith("# Own objects 'fixtures'") and "Beside the paper" not in own
    assert sorted(pd.read_parquet(repo / "data/own/fixtures/objects.parquet").object_id) == [
        "juice_box", "tin"]
    assert "gan" in json.loads((repo / "reports/metrics/own_fixtures.json").read_text())
    figures = sorted(p.name for p in (repo / "reports/plots").glob("*.png"))
    assert len(figures) == 8 and "ycb_gallery.png" in figures, figures
    _dvc(repo, "plots", "show", "reports/plots", "-o", "plots_html")
    page = (repo / "plots_html" / "index.html").read_text()
    assert "<script" not in page and page.count("<img") == 8  # readable offline
    assert _ran(_dvc(repo, "repro")) == set()


def test_library_edit_shows_in_dvc_status_for_the_stages_that_run_it(repo):
    source = repo / "lib/graspwgan/gan/sampling.py"
    original = source.read_text()
    source.write_text(original + "\n# an edit\n")
    try:
        changed = set(json.loads(_dvc(repo, "status", "--json")))
    finally:
        source.write_text(original)
    assert {"train@primitives", "train@ycb", "train_success", "evaluate_primitives",
            "evaluate_ycb", "latent"} <= changed
    # the baselines' trials import no network of the GAN: a GAN edit leaves them be
    assert not changed & {"prep_primitives", "label_primitives", "sample_ycb", "augment@ycb",
                          "baselines_primitives", "baselines_ycb"}
    assert json.loads(_dvc(repo, "status", "--json")) == {}


def test_rotation_change_reruns_only_augment_and_after(repo):
    _set(repo, "augment.primitives.rotations", 3)
    ran = _ran(_dvc(repo, "repro"))
    assert "augment@primitives" in ran and "train@primitives" in ran
    assert not ran & {"prep_primitives", "label_primitives"}
    labels = pd.read_parquet(repo / "data/labels/primitives.parquet")
    assert validate_shards(repo / "data/shards/primitives") == len(labels) * 3


def test_branch_param_change_shows_in_params_and_metrics_diff(repo):
    _run(repo, "git", "add", "-A")
    _run(repo, "git", "commit", "-qm", "main results")
    _run(repo, "git", "checkout", "-qb", "fewer-samples")
    _set(repo, "evaluate_primitives.diversity_samples", 3)
    ran = _ran(_dvc(repo, "repro"))
    # the critic's pick is one of these samples: its trial, and so the plots, may change
    assert {"evaluate_primitives"} <= ran <= {"evaluate_primitives", "plots"}
    _run(repo, "git", "add", "-A")
    _run(repo, "git", "commit", "-qm", "branch results")
    params = json.loads(_dvc(repo, "params", "diff", "main", "--json"))
    assert params["params.yaml"]["evaluate_primitives.diversity_samples"]["new"] == 3
    metrics = json.loads(_dvc(repo, "metrics", "diff", "main", "--json"))
    changed = metrics["reports/metrics/primitives.json"]
    assert changed["gan_diversity.samples_per_object"] == {"old": 2, "new": 3, "diff": 1}
