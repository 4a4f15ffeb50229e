"""A stage's outputs as dvc.yaml declares them, and the check that they can be written.

DVC deletes a stage's outputs before it runs the command, so a stage that fails after that
has lost them: cached outputs come back with `dvc checkout`, the committed reports
(`cache: false`) with `git checkout`. A stage run by DVC therefore checks, before any work,
that every output location is writable, and its error line says how to get the old outputs
back.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import yaml

from graspwgan.core.errors import GraspwganError


def dvc_stages(dvc_yaml: str | Path = "dvc.yaml", params: dict[str, Any] | None = None
               ) -> dict[str, dict[str, Any]]:
    """Every stage of `dvc_yaml`, foreach items expanded as `name@key` (`${key}`, `${item.x}`);
    a `foreach: ${section}` takes its items from `params` (default: the params.yaml beside
    `dvc_yaml`), as DVC does."""
    spec = yaml.safe_load(Path(dvc_yaml).read_text())["stages"]
    out = {}
    for name, stage in spec.items():
        if "foreach" not in stage:
            out[name] = stage
            continue
        for key, item in _foreach_items(stage["foreach"], Path(dvc_yaml), params).items():
            text = yaml.safe_dump(stage["do"]).replace("${key}", key)
            text = re.sub(r"\$\{item\.(\w+)\}", lambda m, it=item: str(it[m.group(1)]), text)
            out[f"{name}@{key}"] = yaml.safe_load(text)
    return out


def _foreach_items(foreach: Any, dvc_yaml: Path, params: dict[str, Any] | None
                   ) -> dict[str, Any]:
    if isinstance(foreach, dict):
        return foreach
    match = re.fullmatch(r"\$\{([\w.]+)\}", str(foreach))
    if match is None:
        raise GraspwganError(f"{dvc_yaml}: foreach {foreach!r} is neither a mapping nor "
                             "${params.section}")
    if params is None:
        params_file = dvc_yaml.with_name("params.yaml")
        params = yaml.safe_load(params_file.read_text()) if params_file.is_file() else {}
    node: Any = params
    for part in match.group(1).split("."):
        node = (node or {}).get(part, {})
    return dict(node or {})


def output_paths(stage: dict[str, Any]) -> list[Path]:
    """Paths of a stage's outs, metrics and plots."""
    paths = []
    for section in ("outs", "metrics", "plots"):
        for entry in stage.get(section, []):
            paths.append(Path(next(iter(entry)) if isinstance(entry, dict) else entry))
    return paths


def unwritable(paths: list[Path]) -> list[Path]:
    """The paths that cannot be created or replaced: the nearest existing ancestor of each
    must be a writable folder (and the path itself writable, when it exists)."""
    bad = []
    for path in paths:
        folder = path.parent
        while not folder.exists() and folder != folder.parent:
            folder = folder.parent
        if (path.exists() and not os.access(path, os.W_OK)) or not folder.is_dir() \
                or not os.access(folder, os.W_OK):
            bad.append(path)
    return bad


def check_stage_outputs(stage_name: str, dvc_yaml: str | Path = "dvc.yaml") -> None:
    """GraspwganError naming the outputs of `stage_name` that cannot be written."""
    if not Path(dvc_yaml).is_file():
        return
    stage = dvc_stages(dvc_yaml).get(stage_name.rpartition(":")[2])
    if stage is None:
        return
    bad = unwritable(output_paths(stage))
    if bad:
        raise GraspwganError(f"{stage_name}: cannot write {', '.join(map(str, bad))} "
                             "(permissions, or a file where a folder must be); nothing was run")


RECOVERY_HINT = ("DVC removed this stage's previous outputs before it ran: `dvc checkout "
                 "{stage}` restores the cached ones, `git checkout reports/` the committed "
                 "reports")
