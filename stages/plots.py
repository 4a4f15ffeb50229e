"""Stage plots: PNG figures of training and evaluation, for `dvc plots show` without network."""

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # the YCB gallery; read when MuJoCo is first imported

import typer

from graspwgan.core.atomic import atomic_dir
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.plots.figures import all_figures

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), data: Path = Path("data"),
         reports: Path = Path("reports")) -> None:
    out = reports / "plots"
    with atomic_dir(out) as tmp:  # the figures of one run, never beside an earlier run's
        written = all_figures(Params.load(params), data, reports, tmp)
    summary(f"plots: {len(written)} PNG figures → {out}")


if __name__ == "__main__":
    run_app(app)
