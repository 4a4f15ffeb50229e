"""dvc.yaml's deps are true: every source file a stage runs is covered by the stage's deps.

"Runs" is the transitive closure of first-party imports from the stage module: module-level
imports and imports inside functions, the `__init__` of every package on the way, and the
submodule behind each name taken from a lazy package face (`graspwgan.core.lazy.attach`);
only `if TYPE_CHECKING:` blocks are skipped, since they never execute. A stage's library deps
must also be exactly the package folders it runs, so a dep can go neither missing nor stale.
"""

from __future__ import annotations

import ast
import copy
import re
from pathlib import Path

import pytest
import yaml

from graspwgan.core.outputs import dvc_stages

REPO = Path(__file__).resolve().parents[1]
ROOTS = {"graspwgan": REPO / "lib", "stages": REPO}
LIB = REPO / "lib" / "graspwgan"


def module_file(name: str) -> Path | None:
    """The source file of first-party module `name`, or None for a third-party one."""
    parts = name.split(".")
    if parts[0] not in ROOTS:
        return None
    base = ROOTS[parts[0]].joinpath(*parts)
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


def _face_names(init: Path) -> dict[str, str]:
    """Public name -> submodule, read from a package face's `attach(__name__, {...})`."""
    for node in ast.walk(ast.parse(init.read_text())):
        if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "attach":
            mapping = ast.literal_eval(node.args[1])
            return {n: m for m, names in mapping.items() for n in names}
    return {}


def _executed_nodes(tree: ast.AST):
    """Every node except those under `if TYPE_CHECKING:`."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING"):
            stack.extend(node.orelse)
            continue
        yield node
        stack.extend(ast.iter_child_nodes(node))


def imported_modules(name: str) -> set[str]:
    """First-party modules that module `name` imports anywhere in its body."""
    path = module_file(name)
    assert path is not None, name
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in _executed_nodes(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            found.add(base)
            target = module_file(base)
            face = _face_names(target) if target and target.name == "__init__.py" else {}
            for alias in node.names:
                if module_file(f"{base}.{alias.name}"):
                    found.add(f"{base}.{alias.name}")
                elif alias.name in face:
                    found.add(f"{base}.{face[alias.name]}")
    return {m for m in found if module_file(m)}


def runs(module: str) -> set[Path]:
    """Source files executed by importing `module` and calling anything in it."""
    seen: set[str] = set()
    todo = [module]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        parts = name.split(".")
        parents = (".".join(parts[:i]) for i in range(1, len(parts)))
        todo.extend(p for p in parents if module_file(p))  # a namespace package runs nothing
        todo.extend(imported_modules(name))
    return {module_file(m) for m in seen}


# params.yaml defines no own_objects by default; one entry makes evaluate_own a stage to check.
OWN = {"own_objects": {"mine": {"root": "tests/fixtures/own_meshes", "scale": 0.001}}}


def stages() -> dict[str, dict]:
    """Every stage of dvc.yaml, foreach items expanded (`name@key`)."""
    params = yaml.safe_load((REPO / "params.yaml").read_text()) | OWN
    return dvc_stages(REPO / "dvc.yaml", params)


def stage_module(stage: dict) -> str:
    match = re.match(r"python -m (stages\.\w+)", stage["cmd"])
    assert match, f"stage command {stage['cmd']!r} is not `python -m stages.<name>`"
    return match.group(1)


def uncovered(stage: dict) -> list[str]:
    """Files the stage runs that none of its deps covers (a dep covers itself or a folder)."""
    deps = [REPO / d for d in stage.get("deps", [])]
    files = runs(stage_module(stage))
    return sorted(str(f.relative_to(REPO)) for f in files
                  if not any(f == d or d in f.parents for d in deps))


def package_folders(files: set[Path]) -> set[str]:
    """lib/graspwgan/<package> of every file under a subpackage."""
    return {str(f.parent.relative_to(REPO)) for f in files
            if f.parent.parent == LIB}


@pytest.mark.parametrize("name", sorted(stages()))
def test_every_file_a_stage_runs_is_a_dep(name: str) -> None:
    missing = uncovered(stages()[name])
    assert not missing, f"{name} runs {missing} but dvc.yaml does not list them (or a folder)"


@pytest.mark.parametrize("name", sorted(stages()))
def test_library_deps_are_the_packages_the_stage_runs(name: str) -> None:
    stage = stages()[name]
    listed = {d for d in stage.get("deps", []) if d.startswith("lib/")}
    needed = package_folders(runs(stage_module(stage))) | {"lib/graspwgan/__init__.py"}
    assert listed == needed, (f"{name}: extra {sorted(listed - needed)}, "
                              f"missing {sorted(needed - listed)}")


def test_a_removed_dep_is_caught() -> None:
    stage = copy.deepcopy(stages()["train@primitives"])
    stage["deps"].remove("lib/graspwgan/core")
    assert "lib/graspwgan/core/grasp.py" in uncovered(stage)


def test_walk_follows_imports_inside_functions_and_package_faces() -> None:
    files = {str(f.relative_to(REPO)) for f in runs("graspwgan.cli")}
    assert "lib/graspwgan/sim/trial.py" in files  # imported inside `simulate`
    assert "lib/graspwgan/core/lazy.py" in files  # every package face
    assert "lib/graspwgan/cli.py" not in runs("stages.prep_primitives")


def test_bytecode_caches_are_ignored_by_dvc() -> None:
    patterns = (REPO / ".dvcignore").read_text().split()
    assert "__pycache__/" in patterns or "__pycache__" in patterns


def test_the_lock_holds_only_stages_of_dvc_yaml() -> None:
    """DVC keeps a renamed or removed stage's entry in dvc.lock; a stale one misleads a reader
    of the lock (and `dvc exp show`) about what ran."""
    locked = yaml.safe_load((REPO / "dvc.lock").read_text())["stages"]
    stale = set(locked) - set(dvc_stages(REPO / "dvc.yaml"))
    assert not stale, f"dvc.lock: stages no longer in dvc.yaml: {sorted(stale)}"
