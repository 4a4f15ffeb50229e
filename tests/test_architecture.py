"""The library's shape, as docs/architecture.md draws it: packages in layers that import only
downwards, no import cycle between modules, no private name used across modules, and a map
in the docs that lists every module there is."""

from __future__ import annotations

import ast
import re

from tests.test_dvc_deps import LIB, REPO, imported_modules

# Lower layers first; a package imports its own modules and those of lower layers only.
LAYERS = [{"core"}, {"scene"}, {"objects", "sim"}, {"baselines"}, {"data"}, {"gan", "ycb"},
          {"reports"}, {"plots", "api", "pipeline"}]
LAYER = {pkg: i for i, layer in enumerate(LAYERS) for pkg in layer}


def library_modules() -> list[str]:
    out = []
    for path in sorted(LIB.rglob("*.py")):
        parts = list(path.relative_to(LIB.parent).with_suffix("").parts)
        out.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return out


def package(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYER else None


def test_every_package_has_a_layer() -> None:
    folders = {p.name for p in LIB.iterdir() if (p / "__init__.py").is_file()}
    assert folders == set(LAYER)


def test_packages_import_only_downwards() -> None:
    wrong = []
    for module in library_modules():
        own = package(module)
        if own is None:
            continue
        for target in imported_modules(module):
            other = package(target)
            if other and other != own and LAYER[other] >= LAYER[own]:
                wrong.append(f"{module} -> {target}")
    assert not wrong, wrong


def test_no_import_cycle_between_modules() -> None:
    graph = {m: imported_modules(m) - {m} for m in library_modules()}
    state: dict[str, int] = {}

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in graph.get(node, ()):
            if nxt.endswith(("graspwgan", ".lazy")) or nxt not in graph:
                continue
            if state.get(nxt) == 1:
                raise AssertionError(f"import cycle: {' -> '.join([*path, node, nxt])}")
            if nxt not in state:
                visit(nxt, [*path, node])
        state[node] = 2

    for module in graph:
        if module not in state:
            visit(module, [])


def test_no_private_name_is_imported_from_another_module() -> None:
    wrong = []
    for path in [*LIB.rglob("*.py"), *(REPO / "stages").glob("*.py"),
                 *(REPO / "benchmarks").glob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("graspwgan"):
                wrong += [f"{path.name}: {node.module}.{a.name}" for a in node.names
                          if a.name.startswith("_") and not a.name.endswith("__")]
    assert not wrong, wrong


def test_the_architecture_doc_names_every_module() -> None:
    doc = (REPO / "docs" / "architecture.md").read_text()
    named = set(re.findall(r"`((?:[a-z_]+/)?[a-z0-9_]+\.py)`", doc))
    modules = {str(p.relative_to(LIB)) for p in LIB.rglob("*.py") if p.name != "__init__.py"}
    assert modules <= named, f"docs/architecture.md does not name {sorted(modules - named)}"
    listed = {n for n in named if n.split("/")[0] in LAYER}
    assert listed <= modules, f"docs/architecture.md names gone modules {sorted(listed - modules)}"
