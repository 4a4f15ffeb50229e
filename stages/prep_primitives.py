"""Stage prep_primitives: sample the seeded box, cylinder and sphere objects table."""

from pathlib import Path

import typer

from graspwgan.core.atomic import write_parquet
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.objects.primitives import sample_primitives

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"),
         out: Path = Path("data/primitives/objects.parquet")) -> None:
    cfg = Params.load(params).prep_primitives
    objects = sample_primitives(cfg)
    write_parquet(objects, out)
    counts = objects.groupby(["split", "shape"]).size().to_dict()
    summary(f"prep_primitives: {len(objects)} objects → {out} {counts}")


if __name__ == "__main__":
    run_app(app)
