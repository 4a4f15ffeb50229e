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

Each stage's line gives its wall time and its CPU time (user + system of the stage's whole
process tree: `dvc`, the stage, its trial workers), and the summary the total CPU time and what
that total needs at least on this machine's cores, so a run shows how far its wall time is from
the work it did (`LOG_DIR/timings.json` keeps each stage's start, end and CPU seconds).

Each stage writes its output to a log (`LOG_DIR/<stage>.log`). A failed stage stops new
starts; the stages already running finish, as `make -j` does, and the command fails naming the
stage and its log. Every `dvc` started here gets SIGTERM if this process dies.
"""

from __future__ import annotations

import ctypes
import json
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
    cpu_seconds: float = 0.0  # user + system time of the stage's process tree
    started: float = 0.0      # seconds after the run began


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


def reaped(run: Running) -> tuple[int, float] | None:
    """(exit code, CPU seconds) of a stage's `dvc repro` that has ended, else None.

    `os.wait4` gives the rusage of that one child, which includes every descendant it waited
    for (the stage and its trial workers); `Popen.poll` would reap it without. Where there is
    no `wait4` the CPU time reads 0."""
    if not hasattr(os, "wait4"):
        code = run.process.poll()
        return None if code is None else (code, 0.0)
    pid, status, usage = os.wait4(run.process.pid, os.WNOHANG)
    if pid == 0:
        return None
    run.process.returncode = os.waitstatus_to_exitcode(status)
    return run.process.returncode, usage.ru_utime + usage.ru_stime


def finished(run: Running, code: int, cpu_seconds: float, t0: float) -> StageRun:
    """The `StageRun` of a `dvc repro` that exited with `code`; DVC's log says whether the
    stage's command ran. `t0`: when the whole run began (monotonic)."""
    text = run.log.read_text(errors="replace")
    return StageRun(run.stage, code, time.monotonic() - run.started,
                    f"Running stage '{run.stage}'" in text, run.log, cpu_seconds,
                    run.started - t0)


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
        console.print(f"[green]✓[/green] {result.stage} ran in {minutes(result.seconds)} "
                      f"(CPU {minutes(result.cpu_seconds)})")
    else:
        console.print(f"[green]✓[/green] {result.stage} up to date")


def run_dag(dag: Dag, jobs: int, cwd: Path, force: bool = False) -> list[StageRun]:
    """Run every stage of `dag`, each once its upstream stages have finished, `jobs` at a
    time; stop starting stages after a failure. Returns the stages' runs in finishing order."""
    env, running, results, t0 = stage_env(), [], [], time.monotonic()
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
                for run, (code, cpu) in [(r, e) for r in running if (e := reaped(r))]:
                    running.remove(run)
                    result = finished(run, code, cpu, t0)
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
    write_timings(cwd / LOG_DIR / "timings.json", results)
    failures = [r for r in results if r.returncode != 0]
    if failures:
        first = failures[0]
        skipped = len(dag.stages) - len(results)
        raise StageFailedError(
            f"stage {first.stage} failed (exit {first.returncode}); its log: {first.log}"
            + (f"; {skipped} stage(s) downstream not run" if skipped else ""))
    ran = sum(r.ran for r in results)
    cpu, cores = sum(r.cpu_seconds for r in results), usable_cores()
    summary(f"repro: {len(results)} stages, {ran} ran, {len(results) - ran} up to date, "
            f"{jobs} at a time, {minutes(time.monotonic() - t0)}; CPU {minutes(cpu)}: at "
            f"least {minutes(cpu / cores)} on {cores} cores")
    return results


def usable_cores() -> int:
    """The cores this process may run on (its affinity where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def write_timings(path: Path, results: list[StageRun]) -> None:
    """Each stage's start and end (seconds after the run began), wall and CPU seconds, in
    finishing order: the run's timeline, for a benchmark to read."""
    rows = [{"stage": r.stage, "ran": r.ran, "start_s": round(r.started, 1),
             "end_s": round(r.started + r.seconds, 1), "wall_s": round(r.seconds, 1),
             "cpu_s": round(r.cpu_seconds, 1)} for r in results]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rows, indent=1) + "\n")
