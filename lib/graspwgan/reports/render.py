"""Offscreen pictures of a grasp trial's key moments, to see why a grasp failed.

Uses MuJoCo's offscreen renderer through EGL (GPU or Mesa) or OSMesa (software). MuJoCo picks
the backend from the environment variable MUJOCO_GL when it is first imported, so set
``MUJOCO_GL=egl`` (or ``osmesa``) before Python starts; `graspwgan simulate --render` sets egl
itself when the variable is unset. Debian/Ubuntu packages: ``libegl1 libgl1`` (plus
``libegl-mesa0`` without an NVIDIA driver) for EGL, ``libosmesa6`` for OSMesa.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from graspwgan.core.atomic import atomic_file
from graspwgan.core.errors import RenderUnavailableError
from graspwgan.core.grasp import grasp_type_index
from graspwgan.core.params import HandConfig, SimulationConfig
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.trial import Trial, check_grasp, compiled_model

GL_HELP = ("MuJoCo offscreen rendering needs EGL or OSMesa: install the Debian packages "
           "libegl1 libgl1 libegl-mesa0 (EGL) or libosmesa6 (OSMesa) and set MUJOCO_GL=egl or "
           "MUJOCO_GL=osmesa before starting Python")




def _renderer(model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as exc:  # the GL backends raise assorted errors when libraries are missing
        raise RenderUnavailableError(f"{GL_HELP} ({type(exc).__name__}: {exc})") from exc


def _camera(model: mujoco.MjModel, obj: PrimitiveObject) -> mujoco.MjvCamera:
    cam = mujoco.MjvCamera()
    cam.lookat[:] = [0.0, 0.0, obj.size[2] / 2 + 0.05]
    cam.distance = 0.55
    cam.azimuth, cam.elevation = 135.0, -20.0
    return cam


def render_trial(obj: PrimitiveObject, grasp: np.ndarray, hand_cfg: HandConfig,
                 cfg: SimulationConfig, path: str | Path, yaw: float = 0.0,
                 width: int = 320, height: int = 240) -> list[Path]:
    """Rerun the trial, snapshot start / closed / lifted / end, save them side by side as one
    PNG at `path`; returns the written paths. Raises RenderUnavailableError without GL."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    error = check_grasp(grasp, cfg)
    if error is not None:
        raise ValueError(f"cannot render an invalid grasp: {error}")
    model = compiled_model(obj, float(yaw), hand_cfg)
    renderer = _renderer(model, width, height)
    cam = _camera(model, obj)
    frames: list[tuple[str, np.ndarray]] = []

    def snap(name: str, data: mujoco.MjData) -> None:
        renderer.update_scene(data, cam)
        frames.append((f"{name}, t={data.time:.2f}s", renderer.render().copy()))

    trial = Trial(model, np.asarray(grasp, dtype=np.float64), cfg)
    trial.on_moment = snap
    outcome = trial.run()
    if not frames:  # start_collision: the trial never stepped; show the start pose
        snap("start (in collision)", trial.d)
    fig, axes = plt.subplots(1, len(frames), figsize=(3.2 * len(frames), 2.8), squeeze=False)
    for ax, (title, img) in zip(axes[0], frames, strict=True):
        ax.imshow(img)
        ax.set_title(title, fontsize=8)
        ax.axis("off")
    verdict = "success" if outcome.success else f"{outcome.reason}: {outcome.detail}"
    fig.suptitle(f"{obj.shape} {np.round(obj.size, 3).tolist()}, type "
                 f"{int(grasp_type_index(grasp))}: {verdict}", fontsize=9)
    path = Path(path)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=100, bbox_inches="tight", format="png")
    plt.close(fig)
    return [path]
