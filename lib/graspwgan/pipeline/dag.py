"""The pipeline's stage graph as DVC sees it, and which stages may start.

Read from `dvc dag --dot --full` (DVC's own expansion of foreach stages and of every dep that
is another stage's output) rather than from dvc.yaml, so the graph is the one `dvc repro`
walks.
"""

from __future__ import annotations

import re
import subprocess
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from graspwgan.core.errors import UsageError

NODE = re.compile(r'^"(?P<stage>[^"]+)";$')
EDGE = re.compile(r'^"(?P<up>[^"]+)" -> "(?P<down>[^"]+)";$')


@dataclass(frozen=True)
class Dag:
    """Stages in DVC's order and, for each, the stages whose outputs it reads."""

    stages: tuple[str, ...]
    upstream: dict[str, frozenset[str]]

    def closure(self, targets: Iterable[str]) -> Dag:
        """The `targets` and every stage upstream of them, as `dvc repro TARGETS` runs."""
        keep: set[str] = set()
        todo = list(targets)
        for name in todo:
            if name not in self.upstream:
                raise UsageError(f"{name!r} is not a stage of this pipeline (dvc stage list "
                                 "names them)")
        while todo:
            name = todo.pop()
            if name not in keep:
                keep.add(name)
                todo.extend(self.upstream[name])
        return Dag(tuple(s for s in self.stages if s in keep),
                   {s: self.upstream[s] for s in self.stages if s in keep})

    def ready(self, done: set[str], started: set[str]) -> list[str]:
        """Stages not yet started whose upstream stages have all finished, in DVC's order."""
        return [s for s in self.stages
                if s not in started and self.upstream[s] <= done]


def parse_dot(text: str) -> Dag:
    """The graph of `dvc dag --dot` output."""
    stages: list[str] = []
    upstream: dict[str, set[str]] = {}
    for line in (raw.strip() for raw in text.splitlines()):
        if m := NODE.match(line):
            stages.append(m["stage"])
            upstream.setdefault(m["stage"], set())
        elif m := EDGE.match(line):
            upstream.setdefault(m["down"], set()).add(m["up"])
    missing = set(upstream) - set(stages)
    if missing:
        raise UsageError(f"dvc dag names edges of stages it does not list: {sorted(missing)}")
    return Dag(tuple(stages), {s: frozenset(upstream[s]) for s in stages})


def read_dag(dvc: Sequence[str], cwd: Path) -> Dag:
    """The pipeline of the DVC project at `cwd`, by `dvc dag --dot --full`."""
    done = subprocess.run([*dvc, "dag", "--dot", "--full"], cwd=cwd, capture_output=True,
                          text=True, check=False)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no message"])[-1]
        raise UsageError(f"dvc dag failed in {cwd}: {last}")
    return parse_dot(done.stdout)
