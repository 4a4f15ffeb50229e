"""Stage prep_ycb: YCB meshes → cleaned, decomposed, resting objects and their table."""

import time
from pathlib import Path

import typer

from graspwgan.core.atomic import atomic_dir, write_parquet
from graspwgan.core.params import Params
from graspwgan.core.progress import summary
from graspwgan.core.runner import run_app
from graspwgan.objects.ycb import prep_ycb, write_skipped

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), out: Path = Path("data/ycb/objects.parquet"),
         meshes: Path = Path("data/ycb/meshes")) -> None:
    cfg = Params.load(params).prep_ycb
    start = time.perf_counter()
    with atomic_dir(meshes) as tmp:
        objects, skipped = prep_ycb(cfg, tmp)
        write_skipped(skipped, tmp)
    write_parquet(objects, out)
    seconds = time.perf_counter() - start
    counts = objects["split"].value_counts().to_dict() if len(objects) else {}
    summary(f"prep_ycb: {len(objects)} objects from {cfg.source} → {out} {counts}, "
            f"{len(skipped)} skipped, {seconds:.0f} s")


if __name__ == "__main__":
    run_app(app)
