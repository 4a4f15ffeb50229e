"""`graspwgan repro --jobs N` (graspwgan.pipeline): DVC's stages along the DAG, independent
ones side by side, on real DVC projects in temporary git folders: stages that may overlap do,
a stage waits for its upstream, DVC's records are those of `dvc repro`, a failure stops new
starts and names the stage and its log, and a killed run leaves no stage running."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from graspwgan.core.errors import UsageError
from graspwgan.pipeline.dag import parse_dot

DOT = """strict digraph {
"a";
"b";
"c";
"d";
"a" -> "c";
"b" -> "c";
"c" -> "d";
}
"""


def test_the_dag_is_read_from_dvc_dot_and_gives_the_ready_stages() -> None:
    dag = parse_dot(DOT)
    assert dag.stages == ("a", "b", "c", "d")
    assert dag.ready(set(), set()) == ["a", "b"]
    assert dag.ready({"a"}, {"a", "b"}) == []  # c waits for b
    assert dag.ready({"a", "b"}, {"a", "b"}) == ["c"]
    assert dag.closure(["c"]).stages == ("a", "b", "c")
    with pytest.raises(UsageError, match="'e' is not a stage"):
        dag.closure(["e"])


def stamp(name: str, seconds: float, reads: tuple[str, ...] = (), fail: bool = False) -> str:
    """A stage command that records its start and end times and writes `<name>.out`."""
    body = (f"import time, json; t0 = time.time(); time.sleep({seconds}); "
            f"text = ''.join(open(f).read() for f in {list(reads)!r}) + {name!r}; "
            f"open({name!r} + '.out', 'w').write(text); "
            f"json.dump([t0, time.time()], open({name!r} + '.time', 'w'))"
            + ("; raise SystemExit(3)" if fail else ""))
    return f'python -c "{body}"'


def project(tmp_path: Path, stages: dict[str, dict]) -> Path:
    """A git + DVC project of `stages` (dvc.yaml entries) in `tmp_path`."""
    subprocess.run(["git", "init", "-q"], cwd=tmp_path, check=True)
    subprocess.run([sys.executable, "-m", "dvc", "init", "-q"], cwd=tmp_path, check=True)
    (tmp_path / "dvc.yaml").write_text(yaml.safe_dump({"stages": stages}))
    return tmp_path


def graspwgan_repro(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "graspwgan.cli", "repro", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def times(cwd: Path, name: str) -> tuple[float, float]:
    return tuple(json.loads((cwd / f"{name}.time").read_text()))


def diamond(tmp_path: Path, fail_b: bool = False) -> Path:
    return project(tmp_path, {
        "a": {"cmd": stamp("a", 3), "outs": ["a.out"]},
        "b": {"cmd": stamp("b", 1, fail=fail_b), "outs": ["b.out"]},
        "c": {"cmd": stamp("c", 0, ("a.out", "b.out")), "deps": ["a.out", "b.out"],
              "outs": ["c.out"]},
    })


@pytest.mark.slow
def test_independent_stages_overlap_and_dvc_records_them(tmp_path: Path) -> None:
    repo = diamond(tmp_path)
    done = graspwgan_repro(repo, "--jobs", "2")
    assert done.returncode == 0, done.stderr
    (a0, a1), (b0, b1), (c0, _) = (times(repo, s) for s in "abc")
    assert b0 < a1 and a0 < b1  # side by side
    assert c0 >= max(a1, b1)  # after both of its upstream stages
    assert (repo / "c.out").read_text() == "abc"
    assert "repro: 3 stages, 3 ran, 0 up to date, 2 at a time" in done.stderr
    status = subprocess.run([sys.executable, "-m", "dvc", "status", "--json"], cwd=repo,
                            capture_output=True, text=True, check=True)
    assert json.loads(status.stdout) == {}  # dvc.lock holds every stage, as after dvc repro
    again = graspwgan_repro(repo)
    assert "3 stages, 0 ran, 3 up to date" in again.stderr
    assert (repo / ".dvc/tmp/repro/a.log").read_text().count("didn't change") == 1


@pytest.mark.slow
def test_one_job_runs_them_in_turn(tmp_path: Path) -> None:
    repo = diamond(tmp_path)
    assert graspwgan_repro(repo, "-j", "1").returncode == 0
    (a0, a1), (b0, b1) = times(repo, "a"), times(repo, "b")
    assert a1 <= b0 or b1 <= a0


@pytest.mark.slow
def test_a_failed_stage_stops_what_follows_and_is_named(tmp_path: Path) -> None:
    repo = diamond(tmp_path, fail_b=True)
    done = graspwgan_repro(repo, "--jobs", "2")
    assert done.returncode == 1
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("error: stage b failed (exit ")  # dvc's exit code, not the cmd's
    assert "its log: .dvc/tmp/repro/b.log; 1 stage(s) downstream not run" in last
    assert "exited with 3" in (repo / ".dvc/tmp/repro/b.log").read_text()
    assert (repo / "a.out").read_text() == "a"  # the stage beside it finished
    assert not (repo / "c.out").exists()


@pytest.mark.slow
def test_a_killed_repro_leaves_no_stage_running(tmp_path: Path) -> None:
    body = ("import os, time; from graspwgan.core.lifetime import die_with_owner; "
            "die_with_owner(); open('pid', 'w').write(str(os.getpid())); time.sleep(120)")
    repo = project(tmp_path, {"slow": {"cmd": f'python -c "{body}"', "outs": ["never"]}})
    proc = subprocess.Popen([sys.executable, "-m", "graspwgan.cli", "repro"], cwd=repo,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while not (repo / "pid").exists():
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.2)
    stage = int((repo / "pid").read_text())
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    deadline = time.monotonic() + 10
    while alive(stage):
        assert time.monotonic() < deadline, "the stage outlived graspwgan repro"
        time.sleep(0.2)


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f"/proc/{pid}/stat").read_text().split()[2] not in ("Z", "X")


def test_a_background_stage_runs_at_a_lower_priority(tmp_path: Path) -> None:
    """`meta: {background: true}` stages (the baselines' trials) yield the cores to the stages
    beside them: they and the processes they start run at nice BACKGROUND_NICE."""
    from graspwgan.pipeline.parallel import BACKGROUND_NICE

    def niceness(name: str) -> str:
        return f"python -c \"import os; open('{name}.out', 'w').write(str(os.nice(0)))\""

    cwd = project(tmp_path, {
        "fg": {"cmd": niceness("fg"), "outs": ["fg.out"]},
        "bg": {"cmd": niceness("bg"), "outs": ["bg.out"], "meta": {"background": True}},
    })
    done = graspwgan_repro(cwd, "--jobs", "2")
    assert done.returncode == 0, done.stdout + done.stderr
    fg, bg = (int((cwd / f"{n}.out").read_text()) for n in ("fg", "bg"))
    assert bg == min(fg + BACKGROUND_NICE, 19)


def test_a_stage_reports_the_cpu_time_of_its_whole_process_tree(tmp_path: Path) -> None:
    """The CPU time of a stage counts the workers it starts (as a trial stage's pool), so the
    summary's total is the run's work: here a child process spins for 2 s of CPU while the
    stage waits for it, and a stage beside it sleeps as long, which a wall clock alone cannot
    tell apart."""
    (tmp_path / "spin.py").write_text(
        "import subprocess, sys, time\n"
        "if sys.argv[1:] == ['child']:\n"
        "    t = time.process_time()\n"
        "    while time.process_time() - t < 2.0:\n"
        "        pass\n"
        "else:\n"
        "    subprocess.run([sys.executable, __file__, 'child'], check=True)\n"
        "    open('spin.out', 'w').write('x')\n")
    cwd = project(tmp_path, {"spin": {"cmd": "python spin.py", "deps": ["spin.py"],
                                      "outs": ["spin.out"]},
                             "idle": {"cmd": stamp("idle", 2), "outs": ["idle.out"]}})
    done = graspwgan_repro(cwd, "--jobs", "2")
    assert done.returncode == 0, done.stderr
    rows = {r["stage"]: r for r in json.loads((cwd / ".dvc/tmp/repro/timings.json").read_text())}
    assert rows["spin"]["cpu_s"] >= 2.0  # the child's 2 s, and dvc's own
    assert rows["idle"]["cpu_s"] < rows["spin"]["cpu_s"] - 1.5  # sleeping is not work
    assert rows["spin"]["end_s"] - rows["spin"]["start_s"] >= 2.0
    assert "; CPU " in done.stderr and " on " in done.stderr.split("; CPU ")[1]
