"""Ray as the trial engine's backend: the same records as the local pool, bit for bit, for any
number of workers; and the engine section reruns no stage."""

from __future__ import annotations

import subprocess
import sys

import pandas as pd
import pytest
import yaml

from tests.conftest import REPO

pytest.importorskip("ray")

TRIALS = """
import sys
import numpy as np
from graspwgan.baselines.planner import plan_grasps
from graspwgan.core.params import EngineConfig, Params
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials, trial_engine

if __name__ == "__main__":
    backend, workers, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    p = Params.load("params.yaml")
    boxes = [PrimitiveObject(f"box{i}", "box", (0.04, 0.05 + 0.01 * i, 0.08), 0.1, 1.0)
             for i in range(3)]
    pairs = [(o, g) for o in boxes for g in plan_grasps(o, p.planner, 3)]
    grasps = np.stack([g for _, g in pairs])
    grasps[1, 0] += 0.3  # one grasp far off the object: a failure among the successes
    with trial_engine(EngineConfig(backend, "")):
        records = evaluate_trials([o for o, _ in pairs], grasps, np.linspace(0, 1, len(pairs)),
                                  p.simulation, p.hand, workers=workers)
    records.to_pickle(out)
"""


def _records(tmp_path, backend: str, workers: int) -> pd.DataFrame:
    out = tmp_path / f"{backend}-{workers}.pkl"
    subprocess.run([sys.executable, "-c", TRIALS, backend, str(workers), str(out)], cwd=REPO,
                   check=True, timeout=300)
    return pd.read_pickle(out)


def test_ray_records_are_the_local_pools_for_any_worker_count(tmp_path):
    local = _records(tmp_path, "local", 1)
    assert local["success"].any() and not local["success"].all()
    for workers in (1, 2):
        pd.testing.assert_frame_equal(_records(tmp_path, "ray", workers), local)


def test_no_stage_lists_the_engine_section():
    """Where trials run changes no record, so changing it must rerun nothing."""
    stages = yaml.safe_load((REPO / "dvc.yaml").read_text())["stages"]
    listed = [p for stage in stages.values()
              for p in stage.get("params", stage.get("do", {}).get("params", []))]
    assert "simulation" in listed
    assert not [p for p in listed if str(p).split(".")[0] == "engine"]
