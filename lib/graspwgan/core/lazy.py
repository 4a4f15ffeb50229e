"""Package faces that import on first use.

Each subpackage's `__init__` names its public API with `attach`: `from graspwgan.sim import
run_trial` works, but importing `graspwgan.sim.hand` does not import the rest of `sim`. That
keeps start-up short and, more important, keeps what a stage runs (and so its DVC deps, see
docs/architecture.md) to the modules it really imports.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def attach(package: str, names: dict[str, list[str]]
           ) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """`__getattr__`, `__dir__` and `__all__` for `package`, whose public names live in the
    submodules named by `names` (module -> names)."""
    where = {name: module for module, public in names.items() for name in public}
    public = sorted(where)

    def __getattr__(name: str) -> Any:
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{where[name]}"), name)

    def __dir__() -> list[str]:
        return public

    return __getattr__, __dir__, public
