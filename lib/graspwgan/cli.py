"""The `graspwgan` console script: user utilities (simulate one grasp, sample grasps, ...).

Pipeline stages are not here: each is `python -m stages.<name>`, run by DVC.
"""

from __future__ import annotations

import typer

app = typer.Typer(help="graspwgan utilities. Pipeline stages run through `dvc repro`.",
                  no_args_is_help=True, add_completion=False)


@app.command()
def version() -> None:
    """Print the package version."""
    from graspwgan import __version__

    typer.echo(__version__)


if __name__ == "__main__":
    app()
