"""The installed packages are those of requirements.lock: the committed dvc.lock and reports
were produced with exactly these versions, and a different MuJoCo or numpy changes them
(docs/reproducibility.md)."""

from __future__ import annotations

import re
from importlib import metadata

from tests.conftest import REPO


def _normal(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def locked_entries() -> dict[str, tuple[str, list[str]]]:
    """Each pin of requirements.lock: normalised name → (version, its sha256 hashes)."""
    out: dict[str, tuple[str, list[str]]] = {}
    text = (REPO / "requirements.lock").read_text().replace("\\\n", " ")
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        if line:
            pin, *options = line.split()
            name, _, version = pin.partition("==")
            assert version, f"requirements.lock: {pin!r} is not an exact pin (name==version)"
            out[_normal(name)] = (version, [o.removeprefix("--hash=sha256:") for o in options])
    return out


def locked_versions() -> dict[str, str]:
    return {name: version for name, (version, _) in locked_entries().items()}


def test_installed_versions_match_the_lock() -> None:
    installed = {_normal(d.metadata["Name"]): d.version for d in metadata.distributions()}
    wrong = {n: (v, installed.get(n)) for n, v in locked_versions().items()
             if installed.get(n) != v}
    assert not wrong, ("installed versions differ from requirements.lock (locked, installed): "
                       f"{wrong}; reinstall with `make clean install`")


def test_every_pin_has_file_hashes() -> None:
    """`make` installs with --require-hashes: a pin without hashes would stop the install."""
    bad = [n for n, (_, hashes) in locked_entries().items()
           if not hashes or not all(re.fullmatch(r"[0-9a-f]{64}", h) for h in hashes)]
    assert not bad, f"requirements.lock: pins without sha256 hashes: {bad}; run `make lock`"


def test_the_lock_pins_the_physics_and_numerics() -> None:
    assert {"mujoco", "numpy", "scipy", "trimesh", "coacd", "pandas", "pyarrow",
            "gymnasium-robotics", "dvc"} <= set(locked_versions())


def test_torch_is_the_makefile_pin() -> None:
    """torch is pinned in the Makefile (TORCH ?= torch==X), not in the lock: training floats
    depend on it, so a different torch is reported like any other unlocked version."""
    pin = re.search(r"^TORCH \?= torch==(\S+)$", (REPO / "Makefile").read_text(), re.M)
    assert pin, "Makefile: no `TORCH ?= torch==<version>` line"
    installed = metadata.version("torch").split("+")[0]
    assert installed == pin.group(1), (f"torch {installed} installed, the Makefile pins "
                                       f"{pin.group(1)}; reinstall with `make clean install`")
