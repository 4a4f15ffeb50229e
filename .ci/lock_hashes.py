"""Write the sha256 of every released file of each locked version into requirements.lock.

pip checks every download against them (`pip install --require-hashes`), so a fresh clone
installs the very files the committed results were produced with, on any platform: the
hashes of all of a version's wheels and its sdist are kept, not only this machine's. They come
from the index's simple JSON API (PEP 691; PyPI by default, GRASPWGAN_INDEX for a mirror).

    .venv/bin/python .ci/lock_hashes.py      # rewrites requirements.lock in place (make lock)
"""

from __future__ import annotations

import json
import os
import re
import sys
import urllib.request
from pathlib import Path

from packaging.utils import (InvalidSdistFilename, InvalidWheelFilename, canonicalize_name,
                             parse_sdist_filename, parse_wheel_filename)
from packaging.version import InvalidVersion, Version

LOCK = Path(__file__).resolve().parent.parent / "requirements.lock"
INDEX = os.environ.get("GRASPWGAN_INDEX", "https://pypi.org/simple")
HEADER = """\
# Exact versions of every dependency, with the sha256 of each of their released files: `make`
# installs them with `pip install --require-hashes --no-deps -r requirements.lock`, so every
# download is checked. torch is pinned in the Makefile (TORCH, the CPU build by default), not
# here. After a deliberate upgrade: .venv/bin/pip freeze --exclude-editable | grep -v '^torch=='
# > requirements.lock, then `make lock` adds the hashes; rerun `dvc repro` and commit dvc.lock
# and reports/ from it (docs/reproducibility.md).
"""
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s\\;]+)")


def file_hashes(name: str, version: str) -> list[str]:
    """The sha256 of each file the index holds for `name==version`, sorted."""
    request = urllib.request.Request(f"{INDEX}/{canonicalize_name(name)}/",
                                     headers={"Accept": "application/vnd.pypi.simple.v1+json"})
    with urllib.request.urlopen(request, timeout=60) as reply:
        files = json.load(reply)["files"]
    hashes = sorted({f["hashes"]["sha256"] for f in files
                     if _version(f["filename"]) == Version(version) and "sha256" in f["hashes"]})
    if not hashes:
        raise SystemExit(f"{name}=={version}: the index lists no files for this version")
    return hashes


def _version(filename: str) -> Version | None:
    try:
        if filename.endswith(".whl"):
            return parse_wheel_filename(filename)[1]
        return parse_sdist_filename(filename)[1]
    except (InvalidSdistFilename, InvalidWheelFilename, InvalidVersion):
        return None  # eggs, .exe installers and other old formats pip does not install


def pins(text: str) -> list[tuple[str, str]]:
    """The (name, version) pins of a lock or of `pip freeze`, with or without hashes."""
    return [match.groups() for line in text.splitlines() if (match := PIN.match(line))]


def main() -> None:
    locked = pins(LOCK.read_text())
    lines = HEADER.splitlines()
    for i, (name, version) in enumerate(locked, 1):
        hashes = file_hashes(name, version)
        lines.append(f"{name}=={version} \\")
        lines += [f"    --hash=sha256:{h}" + (" \\" if j < len(hashes) - 1 else "")
                  for j, h in enumerate(hashes)]
        print(f"\r{i}/{len(locked)} {name}", end="", file=sys.stderr)
    LOCK.write_text("\n".join(lines) + "\n")
    print(f"\n{LOCK.name}: {len(locked)} pins with their file hashes", file=sys.stderr)


if __name__ == "__main__":
    main()
