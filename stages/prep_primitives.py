"""Stage prep_primitives: sample the primitive objects table."""

from pathlib import Path

import typer

from graspwgan.atomic import write_parquet
from graspwgan.config import load_section
from graspwgan.primitives import PrimitivesConfig, sample_primitives
from graspwgan.progress import summary

app = typer.Typer(add_completion=False)


@app.command()
def main(params: Path = Path("params.yaml"),
         out: Path = Path("data/primitives/objects.parquet")) -> None:
    cfg = load_section(params, "primitives", PrimitivesConfig)
    objects = sample_primitives(cfg)
    write_parquet(objects, out)
    counts = objects.groupby(["split", "shape"]).size().to_dict()
    summary(f"prep_primitives: {len(objects)} objects → {out} {counts}")


if __name__ == "__main__":
    app()
