"""`graspwgan repro --jobs N`: `dvc repro` with independent stages running side by side.

`dvc repro` runs one stage at a time. DVC's documented way to run independent stages in
parallel is to launch `dvc repro` more than once: it holds its repo lock while it reads the
pipeline and while it records a stage, not while the stage's command runs. This does that along
the DAG: each stage is its own `dvc --wait-for-lock repro --single-item STAGE`, started once
every stage upstream of it has finished, at most `jobs` at a time. DVC records each stage as
`dvc repro` would (`dvc.lock`, its cache, `dvc status`). A stage's outputs do not depend on
what runs beside it (trials and trainings fix their worker and thread counts), so only the
wall time changes.

A stage marked `meta: {background: true}` in dvc.yaml runs at a lower CPU priority (nice
`BACKGROUND_NICE`): its results are needed later than those of the stages beside it, so it
takes the cores they leave idle instead of slowing them. The baselines' trials are such stages:
run beside the one-thread training with two trial workers, they took a third of its core.

Each stage writes its output to a log (`LOG_DIR/<stage>.log`). A failed stage stops new
starts; the stages already running finish, as `make -j` does, and the command fails naming the
stage and its log. Every `dvc` started here gets SIGTERM if this process dies.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from rich.live import Live
from rich.table import Table

from graspwgan.core.errors import GraspwganError
from graspwgan.core.lifetime import PR_SET_PDEATHSIG
from graspwgan.core.outputs import dvc_stages
from graspwgan.core.progress import console, summary
from graspwgan.pipeline.dag import Dag, read_dag

LOG_DIR = Path(".dvc/tmp/repro")
POLL_S = 0.2
BACKGROUND_NICE = 10  # CFS weight 110 against 1024 at nice 0: about a tenth of a shared core
DVC = (sys.executable, "-m", "dvc")


class StageFailedError(GraspwganError, RuntimeError):
    """A stage's `dvc repro` exited non-zero; its log says why."""


@dataclass(frozen=True)
class StageRun:
    """How one stage's `dvc repro` ended: `ran` False where DVC found it up to date or
    restored its outputs from the run cache."""

    stage: str
    returncode: int
    seconds: float
    ran: bool
    log: Path


@dataclass
class Running:
    stage: str
    process: subprocess.Popen
    started: float
    log: Path


def _die_with_us() -> None:
    """In the child before exec: SIGTERM when this process dies (Linux; a no-op elsewhere)."""
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM))


def _in_background() -> None:
    """`_die_with_us`, at nice `BACKGROUND_NICE` (inherited by the stage and its workers)."""
    os.nice(BACKGROUND_NICE)
    _die_with_us()


def background_stages(cwd: Path) -> set[str]:
    """The stages of `cwd`'s dvc.yaml marked `meta: {background: true}`."""
    return {name for name, stage in dvc_stages(cwd / "dvc.yaml").items()
            if (stage.get("meta") or {}).get("background") is True}


def stage_env() -> dict[str, str]:
    """The environment of every stage: this interpreter's bin folder first on PATH, so the
    stages' `python -m stages.<name>` runs in this install's environment."""
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    return env


def start(stage: str, cwd: Path, force: bool, env: dict[str, str], background: bool = False
          ) -> Running:
    """Start `dvc repro --single-item STAGE`, its output to the stage's log; `background`: at
    nice `BACKGROUND_NICE`."""
    log = cwd / LOG_DIR / f"{stage}.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    args = [*DVC, "--wait-for-lock", "repro", "--single-item", *(["--force"] if force else []),
            stage]
    with log.open("w") as out:
        process = subprocess.Popen(args, cwd=cwd, stdout=out, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, env=env,
                                   preexec_fn=_in_background if background else _die_with_us)
    return Running(stage, process, time.monotonic(), log)


def finished(run: Running, code: int) -> StageRun:
    """The `StageRun` of a `dvc repro` that exited with `code`; DVC's log says whether the
    stage's command ran."""
    text = run.log.read_text(errors="replace")
    return StageRun(run.stage, code, time.monotonic() - run.started,
                    f"Running stage '{run.stage}'" in text, run.log)


def last_line(log: Path) -> str:
    """The log's last non-empty line (what a running stage is doing), shortened."""
    try:
        with log.open("rb") as f:
            f.seek(max(0, f.seek(0, os.SEEK_END) - 4096))
            tail = f.read().decode(errors="replace")
    except OSError:
        return ""
    lines = [ln.strip() for ln in tail.replace("\r", "\n").splitlines() if ln.strip()]
    return lines[-1][:90] if lines else ""


def status_table(running: list[Running], done: int, total: int) -> Table:
    """What the live display shows: each running stage, its time and its log's last line."""
    table = Table.grid(padding=(0, 2))
    table.add_row(f"[bold]repro[/bold] {done}/{total} stages done", "", "")
    now = time.monotonic()
    for run in running:
        table.add_row(f"  [cyan]{run.stage}[/cyan]", f"{now - run.started:6.0f} s",
                      last_line(run.log))
    return table


def minutes(seconds: float) -> str:
    """`12 min 3 s`, as the stages' own summaries write durations."""
    whole = round(seconds)
    return f"{whole // 60} min {whole % 60} s"


def report(result: StageRun) -> None:
    """The line a finished stage leaves above the live display."""
    if result.returncode != 0:
        console.print(f"[red]✗[/red] {result.stage} failed after {minutes(result.seconds)} "
                      f"(exit {result.returncode}): {last_line(result.log)}")
    elif result.ran:
        console.print(f"[green]✓[/green] {result.stage} ran in {minutes(result.seconds)}")
    else:
        console.print(f"[green]✓[/green] {result.stage} up to date")


def run_dag(dag: Dag, jobs: int, cwd: Path, force: bool = False) -> list[StageRun]:
    """Run every stage of `dag`, each once its upstream stages have finished, `jobs` at a
    time; stop starting stages after a failure. Returns the stages' runs in finishing order."""
    env, running, results = stage_env(), [], []
    background = background_stages(cwd)
    started: set[str] = set()
    done: set[str] = set()
    failed = False
    try:
        with Live(status_table(running, 0, len(dag.stages)), console=console,
                  refresh_per_second=2, transient=True) as live:
            while True:
                if not failed:
                    for stage in dag.ready(done, started)[:jobs - len(running)]:
                        running.append(start(stage, cwd, force, env, stage in background))
                        started.add(stage)
                if not running:
                    break
                time.sleep(POLL_S)
                for run in [r for r in running if r.process.poll() is not None]:
                    running.remove(run)
                    result = finished(run, run.process.returncode)
                    results.append(result)
                    report(result)
                    failed = failed or result.returncode != 0
                    if result.returncode == 0:
                        done.add(run.stage)
                live.update(status_table(running, len(done), len(dag.stages)))
    finally:
        stop(running)
    return results


def stop(running: list[Running]) -> None:
    """Terminate stages still running (this process is ending early), then wait for them."""
    for run in running:
        if run.process.poll() is None:
            run.process.terminate()
    for run in running:
        try:
            run.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            run.process.kill()
            run.process.wait()


def repro(targets: Sequence[str], jobs: int, cwd: Path = Path("."),
          force: bool = False) -> list[StageRun]:
    """`dvc repro [TARGETS]` with up to `jobs` independent stages at once; prints a line per
    stage and a summary, and raises `StageFailedError` naming the first stage that failed."""
    dag = read_dag(DVC, cwd)
    if targets:
        dag = dag.closure(targets)
    for stage in dag.stages:  # no log of an earlier run left beside this run's
        (cwd / LOG_DIR / f"{stage}.log").unlink(missing_ok=True)
    t0 = time.monotonic()
    results = run_dag(dag, jobs, cwd, force)
    failures = [r for r in results if r.returncode != 0]
    if failures:
        first = failures[0]
        skipped = len(dag.stages) - len(results)
        raise StageFailedError(
            f"stage {first.stage} failed (exit {first.returncode}); its log: {first.log}"
            + (f"; {skipped} stage(s) downstream not run" if skipped else ""))
    ran = sum(r.ran for r in results)
    summary(f"repro: {len(results)} stages, {ran} ran, {len(results) - ran} up to date, "
            f"{jobs} at a time, {minutes(time.monotonic() - t0)}")
    return results
