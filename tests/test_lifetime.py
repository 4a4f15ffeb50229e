"""No process outlives its parent: killing a stage's main process takes its pool workers and
the resource tracker with it, and a stage DVC started ends when DVC dies."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import REPO

pytestmark = pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads /proc (Linux)")

EVALUATE = """
from graspwgan.baselines.planner import plan_grasps
from graspwgan.core.lifetime import exit_on_sigterm
from graspwgan.core.params import Params
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials

exit_on_sigterm()
p = Params.load("params.yaml")
box = PrimitiveObject("box", "box", (0.05, 0.06, 0.08), 0.1, 1.0)
grasps = plan_grasps(box, p.planner, 4)
evaluate_trials([box] * 400, [grasps[i % len(grasps)] for i in range(400)], None,
                p.simulation, p.hand, workers=2)
"""

RAY = """
from graspwgan.baselines.planner import plan_grasps
from graspwgan.core.lifetime import exit_on_sigterm
from graspwgan.core.params import EngineConfig, Params
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials, trial_engine

exit_on_sigterm()
p = Params.load("params.yaml")
box = PrimitiveObject("box", "box", (0.05, 0.06, 0.08), 0.1, 1.0)
grasps = plan_grasps(box, p.planner, 4)
with trial_engine(EngineConfig("ray", "")):  # a private Ray instance: its agents, workers
    evaluate_trials([box] * 400, [grasps[i % len(grasps)] for i in range(400)], None,
                    p.simulation, p.hand, workers=2)
"""

POOL = """
import time
from graspwgan.core.lifetime import exit_on_sigterm
from graspwgan.core.pool import map_in_processes

exit_on_sigterm()
list(map_in_processes(time.sleep, [60.0] * 4, 2))
"""

SLEEPER = """
import time, typer
from graspwgan.core.runner import run_app
app = typer.Typer()
@app.command()
def main() -> None:
    time.sleep(120)
run_app(app, [])
"""

PARENT = """
import os, subprocess, sys, time
child = subprocess.Popen([sys.executable, "-c", sys.argv[1]], env={**os.environ, "DVC_STAGE": "x"})
print(child.pid, flush=True)
time.sleep(120)
"""


def _children() -> dict[int, list[int]]:
    tree: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        tree.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    return tree


def _descendants(pid: int) -> set[int]:
    tree, out, todo = _children(), set(), [pid]
    while todo:
        for child in tree.get(todo.pop(), []):
            out.add(child)
            todo.append(child)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _wait(condition, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.2)
    return condition()


def _running_ray_task(pid: int) -> bool:
    """A Ray worker below `pid` is running a chunk of trials (its title names the task)."""
    for child in _descendants(pid):
        try:
            if Path(f"/proc/{child}/cmdline").read_bytes().startswith(b"ray::run_chunk"):
                return True
        except OSError:
            pass
    return False


@pytest.mark.parametrize("script", [EVALUATE, POOL, RAY],
                         ids=["trial-engine", "process-pool", "ray-instance"])
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_the_main_process_leaves_no_worker(sig: int, script: str) -> None:
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=REPO)
    started = ((lambda: _running_ray_task(proc.pid)) if script is RAY
               else (lambda: len(_descendants(proc.pid)) >= 3))
    try:
        assert _wait(started, 60), "workers never started"
        time.sleep(1.0)  # the workers are simulating
        family = _descendants(proc.pid)
        os.kill(proc.pid, sig)
        proc.wait(30)
        assert _wait(lambda: not any(_alive(p) for p in family), 15), \
            f"survivors: {[p for p in family if _alive(p)]}"
    finally:
        proc.kill()


def test_a_stage_under_dvc_ends_when_its_parent_dies() -> None:
    parent = subprocess.Popen([sys.executable, "-c", PARENT, SLEEPER], stdout=subprocess.PIPE,
                              text=True)
    try:
        child = int(parent.stdout.readline())
        time.sleep(1.0)
        assert _alive(child)
        parent.kill()
        parent.wait(10)
        assert _wait(lambda: not _alive(child), 10), "the stage outlived its parent"
    finally:
        parent.kill()


DVC_STAGE_SCRIPT = """
import pathlib, time, typer
from graspwgan.core.runner import run_app
app = typer.Typer()
@app.command()
def main() -> None:
    pathlib.Path("started").write_text("yes")
    time.sleep(60)
    pathlib.Path("out.txt").write_text("written after DVC died")
run_app(app, [])
"""


@pytest.mark.parametrize("shell", ["/bin/sh", "/bin/bash"])
def test_killing_dvc_repro_ends_the_stage_it_runs(tmp_path: Path, shell: str) -> None:
    """A real `dvc repro` killed with SIGKILL: its stage ends too and writes nothing after.
    DVC runs the stage through `$SHELL -c`; bash execs the command, dash (/bin/sh on Debian,
    DVC's default without SHELL) stays in between as the stage's parent."""
    if not Path(shell).exists():
        pytest.skip(f"no {shell}")
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "DVC_NO_ANALYTICS": "1", "SHELL": shell}
    (tmp_path / "stage.py").write_text(DVC_STAGE_SCRIPT)
    (tmp_path / "dvc.yaml").write_text("stages:\n  slow:\n    cmd: python stage.py\n"
                                       "    deps: [stage.py]\n    outs: [out.txt]\n")
    for cmd in (["git", "init", "-q"], [sys.executable, "-m", "dvc", "init", "-q"]):
        subprocess.run(cmd, cwd=tmp_path, env=env, check=True, capture_output=True)
    dvc = subprocess.Popen([sys.executable, "-m", "dvc", "repro"], cwd=tmp_path, env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert _wait(lambda: (tmp_path / "started").is_file(), 60), "the stage never started"
        family = _descendants(dvc.pid)
        assert family, "no stage process under dvc"
        dvc.kill()
        dvc.wait(10)
        assert _wait(lambda: not any(_alive(p) for p in family), 10), \
            f"survivors: {[p for p in family if _alive(p)]}"
        time.sleep(1.0)
        assert not (tmp_path / "out.txt").exists()
    finally:
        dvc.kill()
