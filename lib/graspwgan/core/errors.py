"""The project's error classes: one base, so the CLI and the stages can tell a known error
(one line, exit 1 or 2) from a bug (a traceback).

`ConfigError` and `UsageError` are the caller's to fix (exit 2); every other
`GraspwganError` is a runtime failure on valid input (exit 1). Each derives from the builtin
class that earlier code raised (ValueError, RuntimeError), so callers that catch those still do.
"""

from __future__ import annotations

__all__ = ["ConfigError", "GraspwganError", "InputFileError", "InvalidGraspError", "MeshError",
           "RenderUnavailableError", "ShardDataError", "TrainingDivergedError", "UsageError",
           "WorkerPoolError", "exit_code"]


class GraspwganError(Exception):
    """Base of every error graspwgan raises on purpose."""


class ConfigError(GraspwganError, ValueError):
    """A parameter is missing, unknown, of the wrong type or out of range."""


class UsageError(GraspwganError, ValueError):
    """A command-line argument or input file cannot be used as given."""


class InvalidGraspError(GraspwganError, ValueError):
    """A grasp vector breaks the grasp contract (shape, finiteness, unit quaternion, qw >= 0)."""


class MeshError(GraspwganError, ValueError):
    """A mesh file cannot be read, is empty or degenerate, or fails the unit check."""


class ShardDataError(GraspwganError, ValueError):
    """A training shard is missing, unreadable or breaks the shard contract."""


class InputFileError(GraspwganError, ValueError):
    """An input file exists but cannot be read (truncated, another format) or holds bad values."""


class TrainingDivergedError(GraspwganError, RuntimeError):
    """A loss or a weight became non-finite; nothing of the run was saved after it."""


class WorkerPoolError(GraspwganError, RuntimeError):
    """The evaluation's worker processes could not run a single trial: no result means
    anything, so none is recorded."""


class RenderUnavailableError(GraspwganError, RuntimeError):
    """No OpenGL context could be made for offscreen rendering."""


def exit_code(exc: BaseException) -> int:
    """2 for errors the caller fixes (config, usage), 1 for runtime failures."""
    return 2 if isinstance(exc, ConfigError | UsageError) else 1
