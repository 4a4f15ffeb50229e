"""Atomic outputs: a stage either leaves a complete file/directory or none at all.

Everything is written to a temporary sibling first and renamed into place on success, so an
interrupted stage never leaves a half-written output for DVC or the next stage to trust.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pandas as pd

from graspwgan.core.errors import InputFileError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_file(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it to `path` if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp makes 0600; outputs are shared files
        os.replace(tmp_path, path)
    finally:
        tmp_path.unlink(missing_ok=True)


@contextmanager
def atomic_dir(path: str | Path) -> Iterator[Path]:
    """Yield a temporary directory beside `path`; it replaces `path` if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent))
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
        if path.exists():
            shutil.rmtree(path)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)


def write_parquet(df: pd.DataFrame, path: str | Path) -> None:
    """Write a DataFrame to Parquet atomically."""
    with atomic_file(path) as tmp:
        df.to_parquet(tmp, index=False)


def write_text(text: str, path: str | Path) -> None:
    """Write a text file atomically."""
    with atomic_file(path) as tmp:
        tmp.write_text(text)


def write_torch(payload: object, path: str | Path) -> None:
    """`torch.save` atomically, with the same bytes for the same payload.

    Saved straight to the temporary file, torch names the archive inside after that file's
    random name, so every save of equal weights differs and DVC reruns what depends on it.
    torch is imported here, not at the top: the stages that never touch a network start
    without it."""
    import io

    import torch

    buffer = io.BytesIO()
    torch.save(payload, buffer)
    with atomic_file(path) as tmp:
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
    """Metrics JSON, stable key order, atomically."""
    write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", path)
