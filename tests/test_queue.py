"""A parameter sweep with DVC's experiment queue, as the README documents it: two queued
learning rates on the tiny profile, run by two queue workers, compared with one readable
`dvc exp show`, and no worker left behind.

The sweep is of the YCB training's rate. The stages before the trainings come from the
run-cache that the session's pipeline copies share (tests/test_pipeline_e2e.py); the
trainings, whose checkpoints are not cached, and what follows them run in each experiment."""

from __future__ import annotations

import subprocess
import time

import pytest

from tests.test_pipeline_e2e import _dvc, repo  # noqa: F401  (the tiny-profile git copy)

pytestmark = pytest.mark.slow


def _queue_busy(repo) -> bool:  # noqa: F811
    status = _dvc(repo, "queue", "status")
    return any(word in status for word in ("Queued", "Running"))


def test_queued_sweep_runs_and_compares(repo):  # noqa: F811
    for lr in ("1e-3", "5e-4"):
        assert "Queued experiment" in _dvc(repo, "exp", "run", "--queue", "-S",
                                           f"train.ycb.lr={lr}")
    _dvc(repo, "queue", "start", "-j", "2")
    deadline = time.monotonic() + 900
    while _queue_busy(repo):
        assert time.monotonic() < deadline, _dvc(repo, "queue", "status")
        time.sleep(5)
    status = _dvc(repo, "queue", "status")
    assert status.count("Success") == 2, status
    table = _dvc(repo, "exp", "show", "--md", "--drop", ".*", "--keep",
                 r"Experiment|^train\.ycb\.lr$|.*ycb\.json:gan\.best_of_k$")
    # a metric that two files hold (ycb.json and an own-objects report) is named with its file
    assert "0.001" in table and "0.0005" in table and "ycb.json:gan.best_of_k" in table
    workers = subprocess.run(["pgrep", "-f", "dvc.*exp queue-worker"], capture_output=True,
                             text=True).stdout.split()
    assert workers == [], "queue workers outlived the sweep"
