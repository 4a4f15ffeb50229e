"""Atomic outputs: a stage either leaves a complete file/directory or none at all.

Everything is written to a temporary sibling first and renamed into place on success, so an
interrupted stage never leaves a half-written output for DVC or the next stage to trust.
Inside `output_set()` the renames wait for the end of the block and happen together: a stage
that fails half-way through writing its outputs leaves none of the new ones beside old ones.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pandas as pd

from graspwgan.core.errors import GraspwganError, InputFileError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_OPEN_SETS: list[list[tuple[Path, Path]]] = []  # the moves (temporary, final) of each set


@contextmanager
def output_set() -> Iterator[None]:
    """Outputs written in the block land together at its end, or none if it fails.

    Files and folders written through this module inside the block stay at their temporary
    paths until the block succeeds; then all are moved into place, in the order they were
    finished. On an exception every temporary is removed and no old output is touched."""
    moves: list[tuple[Path, Path]] = []
    _OPEN_SETS.append(moves)
    try:
        yield
    except BaseException:
        for tmp, _ in moves:
            _remove(tmp)
        raise
    finally:
        _OPEN_SETS.pop()
    blocked = [final for tmp, final in moves if final.is_dir() and not tmp.is_dir()]
    if blocked:
        for tmp, _ in moves:
            _remove(tmp)
        raise GraspwganError(f"output {blocked[0]} is a folder where a file must go; no output "
                             "was replaced")
    for tmp, final in moves:
        _finish(tmp, final)


def _finish(tmp: Path, final: Path, now: bool = False) -> None:
    """Move a finished temporary into place, now or at the end of the open output set."""
    if _OPEN_SETS and not now:
        _OPEN_SETS[-1].append((tmp, final))
        return
    if tmp.is_dir() and final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)


def place_dir(staging: str | Path, path: str | Path) -> None:
    """Move a folder another library wrote at `staging` into place as `path`, at the end of
    the open output set like every other output (DVCLive's curves, which it writes as it goes)."""
    _finish(Path(staging), Path(path))


def _remove(tmp: Path) -> None:
    if tmp.is_dir():
        shutil.rmtree(tmp)
    else:
        tmp.unlink(missing_ok=True)


@contextmanager
def atomic_file(path: str | Path, now: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside `path`; it becomes `path` if the block succeeds (`now`:
    at once, even inside an output set: checkpoints and caches, which must survive a crash)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp makes 0600; outputs are shared files
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    _finish(tmp_path, path, now)


@contextmanager
def atomic_dir(path: str | Path) -> Iterator[Path]:
    """Yield a temporary directory beside `path`; it replaces `path` if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent))
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _finish(tmp, path)


def write_parquet(df: pd.DataFrame, path: str | Path) -> None:
    """Write a DataFrame to Parquet atomically."""
    with atomic_file(path) as tmp:
        df.to_parquet(tmp, index=False)


def write_text(text: str, path: str | Path) -> None:
    """Write a text file atomically."""
    with atomic_file(path) as tmp:
        tmp.write_text(text)


def write_torch(payload: object, path: str | Path, now: bool = False) -> None:
    """`torch.save` atomically, with the same bytes for the same payload.

    Saved straight to the temporary file, torch names the archive inside after that file's
    random name, so every save of equal weights differs and DVC reruns what depends on it.
    torch is imported here, not at the top: the stages that never touch a network start
    without it."""
    import io

    import torch

    buffer = io.BytesIO()
    torch.save(payload, buffer)
    with atomic_file(path, now) as tmp:
        tmp.write_bytes(buffer.getvalue())


def read_parquet(path: str | Path, what: str) -> pd.DataFrame:
    """Read a Parquet table, with an error naming the missing input and the stage that makes it."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{what} not found at {path}: run the stage that produces it")
    return pd.read_parquet(path)


def read_torch(path: str | Path, what: str) -> dict:
    """`torch.load` of a graspwgan file (tensors and plain data only), with errors that name
    the file: missing, or unreadable (truncated, not a torch file)."""
    import torch  # as in write_torch

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{what} not found at {path}: run the stage that produces it")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises assorted errors for a damaged archive
        raise InputFileError(f"{what} {path} is unreadable (truncated or not a torch file): "
                             f"{type(exc).__name__}: {exc}") from exc
    if not isinstance(payload, dict):
        raise InputFileError(f"{what} {path} does not hold a graspwgan payload")
    return payload


def write_json(data: dict, path: str | Path) -> None:
    """Metrics JSON, stable key order, atomically. A non-finite number (a rate of an empty
    cell) is written as `null`: bare NaN is not JSON and most parsers reject it."""
    write_text(json.dumps(_finite_or_null(data), indent=2, sort_keys=True, allow_nan=False)
               + "\n", path)


def _finite_or_null(value: object) -> object:
    if isinstance(value, dict):
        return {k: _finite_or_null(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite_or_null(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
