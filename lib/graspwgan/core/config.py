"""Typed, validated views of `params.yaml`.

Every number the pipeline uses lives in `params.yaml`; each stage reads its own section into a
frozen dataclass through `load_section`. Validation happens before any work: an unknown key, a
missing key, a wrong type or an out-of-range value raises `ConfigError` naming the dotted key.

Ranges are declared on fields with `bounded(...)` metadata, so the rule sits beside the field.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from pathlib import Path
from typing import Any, Literal, TypeVar, get_args, get_origin, get_type_hints

import yaml

from graspwgan.core.errors import ConfigError

T = TypeVar("T")


def bounded(
    *, ge: float | None = None, gt: float | None = None, le: float | None = None,
    lt: float | None = None, length: int | None = None,
) -> dict[str, Any]:
    """Field metadata: numeric bounds (applied to every element of a list) and list length."""
    return {"ge": ge, "gt": gt, "le": le, "lt": lt, "length": length}


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping, with an error that names the file when it is missing or malformed."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"params file {path} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"params file {path} is not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"params file {path} must hold a mapping at the top level")
    return data


def load_section(path: str | Path, dotted: str, cls: type[T]) -> T:
    """Load the section `dotted` (e.g. ``"augment.primitives"``) of a params file into `cls`."""
    node: Any = read_yaml(path)
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            raise ConfigError(f"{dotted}: section missing from {path}")
        node = node[part]
    return from_dict(cls, node, dotted)


def from_dict(cls: type[T], data: Any, prefix: str) -> T:
    """Build dataclass `cls` from a mapping, validating keys, types and bounds recursively."""
    if not isinstance(data, dict):
        raise ConfigError(f"{prefix or 'params'}: expected a mapping, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(
            f"{_join(prefix, unknown[0])}: unknown parameter (known: {', '.join(sorted(fields))})"
        )
    hints = get_type_hints(cls)
    values: dict[str, Any] = {}
    for name, field in fields.items():
        key = _join(prefix, name)
        if name not in data:
            if field.default is not dataclasses.MISSING:
                continue
            if field.default_factory is not dataclasses.MISSING:
                continue
            raise ConfigError(f"{key}: required parameter is missing")
        value = _convert(hints[name], data[name], key)
        _check_bounds(field.metadata, value, key)
        values[name] = value
    return cls(**values)


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _convert(hint: Any, value: Any, key: str) -> Any:
    origin = get_origin(hint)
    if dataclasses.is_dataclass(hint):
        return from_dict(hint, value, key)
    if origin in (typing.Union, types.UnionType):
        args = get_args(hint)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _convert(arg, value, key)
            except ConfigError as exc:
                errors.append(str(exc))
        raise ConfigError(errors[0] if errors else f"{key}: invalid value {value!r}")
    if origin is Literal:
        choices = get_args(hint)
        if value not in choices:
            raise ConfigError(f"{key}: {value!r} is not one of {list(choices)}")
        return value
    if origin in (tuple, list):
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{key}: expected a list, got {value!r}")
        args = get_args(hint)
        item = args[0] if args else Any
        return tuple(_convert(item, v, f"{key}[{i}]") for i, v in enumerate(value))
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{key}: expected a mapping, got {value!r}")
        _, val_hint = get_args(hint)
        return {k: _convert(val_hint, v, f"{key}.{k}") for k, v in value.items()}
    if hint is Any:
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: expected true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{key}: expected an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{key}: expected a number, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"{key}: {value!r} is not allowed (must be a finite number)")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key}: expected a string, got {value!r}")
        return value
    raise ConfigError(f"{key}: unsupported parameter type {hint!r}")


def _check_bounds(meta: Any, value: Any, key: str) -> None:
    if not meta:
        return
    length = meta.get("length")
    if length is not None and len(value) != length:
        raise ConfigError(f"{key}: expected {length} values, got {len(value)}")
    items = value if isinstance(value, tuple) else (value,)
    for v in items:
        if not isinstance(v, int | float) or isinstance(v, bool):
            continue
        for op, bound, ok in (
            (">=", meta.get("ge"), lambda a, b: a >= b),
            (">", meta.get("gt"), lambda a, b: a > b),
            ("<=", meta.get("le"), lambda a, b: a <= b),
            ("<", meta.get("lt"), lambda a, b: a < b),
        ):
            if bound is not None and not ok(v, bound):
                raise ConfigError(f"{key}: {v!r} is out of range (must be {op} {bound})")
