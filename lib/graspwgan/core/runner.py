"""How every graspwgan command and stage runs its Typer app: a known error is one line on
stderr, exit 2 for what the caller must fix (params, arguments) and 1 for a runtime failure;
`--debug` (anywhere on the command line) or `GRASPWGAN_DEBUG=1` shows the traceback instead.

Known errors are `GraspwganError` and the OS errors of a missing or unwritable file, whose
messages already name the file. Anything else is a bug and keeps its traceback.

SIGTERM ends a command like an error would, cleanup included; a stage that DVC runs (DVC sets
`DVC_STAGE`) also ends when DVC dies, through any shell in between, so `kill` of `dvc repro`
leaves no stage running on.
"""

from __future__ import annotations

import os
import sys

import typer

from graspwgan.core.atomic import output_set
from graspwgan.core.errors import GraspwganError, exit_code
from graspwgan.core.lifetime import die_with_owner, exit_on_sigterm
from graspwgan.core.outputs import RECOVERY_HINT, check_stage_outputs

DEBUG_ENV = "GRASPWGAN_DEBUG"
KNOWN_ERRORS = (GraspwganError, FileNotFoundError, PermissionError, IsADirectoryError)


def run_app(app: typer.Typer, argv: list[str] | None = None) -> None:
    """Run `app` on `argv` (default: the process's arguments) and exit as described above."""
    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    args = [a for a in args if a != "--debug"]
    exit_on_sigterm()
    stage = os.environ.get("DVC_STAGE")
    try:
        if stage:
            die_with_owner()
            check_stage_outputs(stage)
        with output_set():  # a command's outputs land together, or none of them
            _run(app, args)
    except KNOWN_ERRORS as exc:
        if debug:
            raise
        message = " ".join(str(exc).split()) or type(exc).__name__
        if stage:
            message += "; " + RECOVERY_HINT.format(stage=stage)
        sys.stderr.write(f"error: {message}\n")
        raise SystemExit(exit_code(exc)) from None


def _run(app: typer.Typer, args: list[str]) -> None:
    """`app(args)`, returning normally where click ends a successful command with exit 0; a
    usage error (unknown option, bad choice, malformed value) is one line, exit 2, like a
    params error, instead of click's boxed usage text."""
    try:
        code = app(args, standalone_mode=False)
    except typer.TyperException as exc:  # click's exceptions derive from it in this Typer
        if not hasattr(exc, "format_message"):
            raise
        ctx = getattr(exc, "ctx", None)
        hint = f" (see `{ctx.command_path} --help`)" if ctx is not None else ""
        message = " ".join(exc.format_message().split())
        sys.stderr.write(f"error: {message}{hint}\n")
        raise SystemExit(getattr(exc, "exit_code", 2)) from None
    except SystemExit as exc:
        if exc.code not in (0, None):
            raise
        return
    if isinstance(code, int) and code != 0:  # typer.Exit(code) without standalone mode
        raise SystemExit(code)
