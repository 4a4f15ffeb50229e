"""A picture of every YCB test object with its best GAN grasp, rerun and rendered.

"Best" is the GAN's first grasp (in its sampling order) that succeeded in the object's first
scene, else its first grasp: the grasp the best-of-k figure counts. The trial is rerun from the
stored grasp (same physics as the evaluation) and pictured from the side at the end of the
hold. Without GL the gallery is a panel saying so (the stage still completes, with a warning),
since a pipeline run must not depend on a display library.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd

from graspwgan.core.errors import RenderUnavailableError
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index
from graspwgan.core.params import HandConfig, SimulationConfig
from graspwgan.core.progress import console, track
from graspwgan.plots.canvas import pyplot, save_figure
from graspwgan.reports.render import GL_HELP, render_frames, verdict
from graspwgan.scene.spec import SceneObject

SHOWN_MOMENTS = ("held", "end", "lifted", "closed")  # the first of these the trial reached
CAPTION_WIDTH = 46  # characters a caption line holds under a 3.3-inch picture at size 7


def best_grasps(trials: pd.DataFrame, method: str = "gan") -> pd.DataFrame:
    """Per object: the row of `method`'s best grasp in the object's first scene."""
    mine = trials[trials["method"] == method]
    first_scene = mine[mine["scene"] == mine.groupby("object_id")["scene"].transform("min")]
    ordered = first_scene.sort_values(["object_id", "rank"])
    best = ordered[ordered["success"]].groupby("object_id").head(1)
    rest = ordered[~ordered["object_id"].isin(best["object_id"])].groupby("object_id").head(1)
    return pd.concat([best, rest]).sort_values("object_id").reset_index(drop=True)


def _picture(obj: SceneObject, row: pd.Series, hand: HandConfig, sim: SimulationConfig
             ) -> tuple[np.ndarray, str]:
    grasp = np.asarray(row["grasp"], dtype=np.float64)
    frames, outcome = render_frames(obj, grasp, hand, sim, float(row["yaw"]), views=("side",),
                                    width=320, height=240)
    by_moment = {f.moment: f for f in frames}
    frame = next((by_moment[m] for m in SHOWN_MOMENTS if m in by_moment), frames[-1])
    kind = GRASP_TYPES[int(grasp_type_index(grasp))].replace("_", " ")
    lines = textwrap.wrap(f"{kind}: {verdict(outcome)}", CAPTION_WIDTH)
    return frame.image, "\n".join([obj.object_id, *lines[:2]])


def ycb_gallery(objects: list[SceneObject], trials: pd.DataFrame, hand: HandConfig,
                sim: SimulationConfig, path: str | Path, progress: bool = True) -> Path:
    """The gallery PNG at `path` (see the module docstring)."""
    by_id = {o.object_id: o for o in objects}
    best = best_grasps(trials)
    best = best[best["object_id"].isin(by_id)]
    plt = pyplot()
    try:
        shots = [_picture(by_id[r.object_id], r, hand, sim)
                 for _, r in track(best.iterrows(), "YCB gallery", total=len(best),
                                   enabled=progress)]
    except RenderUnavailableError as exc:
        console.print(f"[yellow]warning[/yellow] YCB gallery not rendered: {exc}")
        fig, ax = plt.subplots(figsize=(8, 2))
        ax.text(0.5, 0.5, f"YCB gallery not rendered: no OpenGL.\n{GL_HELP}", ha="center",
                va="center", wrap=True, fontsize=8)
        ax.axis("off")
        return save_figure(fig, path)
    cols = min(5, max(1, len(shots)))
    rows = max(1, math.ceil(len(shots) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 2.9 * rows), squeeze=False)
    for ax, (image, caption) in zip(axes.ravel(), shots, strict=False):
        ax.imshow(image)
        ax.set_title(caption, fontsize=7)
    for ax in axes.ravel():
        ax.axis("off")
    held = int(best["success"].sum())
    fig.suptitle(f"YCB test objects, the GAN's best grasp in the first scene: {held} of "
                 f"{len(best)} held", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
