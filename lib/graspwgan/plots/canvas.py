"""One place that sets up matplotlib for files (no display) and writes a figure atomically."""

from __future__ import annotations

from pathlib import Path

from graspwgan.core.atomic import atomic_file


def pyplot():
    """matplotlib.pyplot on the Agg backend: the stages run where no display exists."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: str | Path, dpi: int = 110) -> Path:
    """Write `fig` as a PNG at `path` (temporary sibling, then rename) and close it."""
    path = Path(path)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format="png",
                    metadata={"Software": None})  # no matplotlib version in the bytes
    pyplot().close(fig)
    return path
