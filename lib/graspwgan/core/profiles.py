"""Parameter profiles: a YAML file of overrides on top of `params.yaml`.

`params-paper.yaml` holds the paper's sizes; `dvc exp run` takes them as `-S key=value`
arguments (`graspwgan exp-args params-paper.yaml`), so the paper profile is one command and
an experiment, not a code edit.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import yaml

from graspwgan.core.config import read_yaml
from graspwgan.core.errors import ConfigError

# Sections whose entries the user names (params.yaml has none by default): a profile may add
# entries there; everywhere else an override must name an existing parameter.
OPEN_SECTIONS = ("own_objects",)


def flatten(tree: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Dotted keys to leaf values: {"a": {"b": 1}} -> {"a.b": 1}."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, f"{dotted}."))
        else:
            out[dotted] = value
    return out


def apply_overrides(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """`base` with each dotted override set; an override naming no existing key is an error."""
    result = copy.deepcopy(base)
    for dotted, value in flatten(overrides).items():
        node = result
        *parents, leaf = dotted.split(".")
        open_section = dotted.split(".")[0] in OPEN_SECTIONS and len(parents) > 0
        for part in parents:
            if open_section and part not in node:
                node[part] = {}
            if not isinstance(node.get(part), dict):
                raise ConfigError(f"{dotted}: no such section in params.yaml")
            node = node[part]
        if leaf not in node and not open_section:
            raise ConfigError(f"{dotted}: no such parameter in params.yaml")
        node[leaf] = value
    return result


def _present(tree: dict[str, Any], dotted: str) -> bool:
    node: Any = tree
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
    return True


def exp_args(profile: str | Path, base: str | Path = "params.yaml") -> list[str]:
    """`-S key=value` arguments for `dvc exp run`, checked against the base params first."""
    overrides, base_params = read_yaml(profile), read_yaml(base)
    apply_overrides(base_params, overrides)
    args = []
    for key, value in flatten(overrides).items():
        add = "" if _present(base_params, key) else "+"  # DVC's syntax for a new key
        args += ["-S", f"{add}{key}={json.dumps(value)}"]
    return args


def write_profile(base: str | Path, overrides: dict[str, Any], out: str | Path) -> None:
    """Write `base` with `overrides` applied to `out` (tests use it for a tiny profile)."""
    merged = apply_overrides(read_yaml(base), overrides)
    Path(out).write_text(yaml.safe_dump(merged, sort_keys=False))
