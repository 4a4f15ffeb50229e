"""Offscreen pictures of a grasp trial's key moments, to see why a grasp failed.

Each picture is a grid: one row per view, one column per moment the trial reports (start, closed,
lifted, …, end). The views are placed from the grasp, not fixed in the world, so that the fingers
and the object are both in sight whatever the approach:

- ``side``: across the approach (horizontal and perpendicular to the palm's −Y axis; along
  the thumb axis when the approach is near vertical), from the fingertips' side when that
  line runs along the fingers, else from the thumb's side; raised 30° above the horizontal;
- ``front``: beyond the object, looking back along the approach at the palm; raised to at
  least 30° above the table when the approach points down (then from the fingertips' side),
  so the table never hides the hand.

Both look at the point midway between the palm and the object's body, taken from the state of
each frame, so the lifted frames follow the object up. The pictures are drawn on a copy of the
trial's model with render-only changes (a brighter headlight, a key light from above casting
shadows, a slate table, an orange object, a light grey background); physics is that of
`run_trial`.

Uses MuJoCo's offscreen renderer through EGL (GPU or Mesa) or OSMesa (software). MuJoCo picks
the backend from the environment variable MUJOCO_GL when it is first imported, so set
``MUJOCO_GL=egl`` (or ``osmesa``) before Python starts; `graspwgan simulate --render` and
`graspwgan replay` set egl themselves when the variable is unset. Debian/Ubuntu packages:
``libegl1 libgl1`` (plus ``libegl-mesa0`` without an NVIDIA driver) for EGL, ``libosmesa6``
for OSMesa.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from graspwgan.core.atomic import atomic_file
from graspwgan.core.errors import RenderUnavailableError
from graspwgan.core.grasp import GRASP_TYPES, POS, QUAT, grasp_type_index
from graspwgan.core.params import HandConfig, SimulationConfig
from graspwgan.core.rotations import quat_to_mat
from graspwgan.scene.spec import TABLE_GEOM, PrimitiveObject, SceneObject
from graspwgan.sim.hand import HandIndex, compile_hand_scene
from graspwgan.sim.trial import Trial, TrialOutcome, check_grasp

GL_HELP = ("MuJoCo offscreen rendering needs EGL or OSMesa: install the Debian packages "
           "libegl1 libgl1 libegl-mesa0 (EGL) or libosmesa6 (OSMesa) and set MUJOCO_GL=egl or "
           "MUJOCO_GL=osmesa before starting Python")
VIEWS: tuple[str, ...] = ("side", "front")
OBJECT_RGBA = (1.0, 0.42, 0.0, 1.0)  # saturated orange: stands out from hand and table
TABLE_RGBA = (0.42, 0.5, 0.6, 1.0)  # slate, not light grey: the hand is near-white
BACKGROUND = (235, 235, 235)  # RGB where no geom is in view
SIDE_ELEVATION = np.radians(30.0)
MIN_ELEVATION = np.radians(30.0)
MAX_ELEVATION = np.radians(70.0)
PALM_POINT = np.array([0.0, -0.02, 0.08])  # between palm and finger roots, palm frame


@dataclass(frozen=True)
class Frame:
    """One picture: the trial moment, the view it was taken from and the RGB pixels."""

    moment: str
    view: str
    time: float
    image: np.ndarray  # (height, width, 3) uint8


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _raised(v: np.ndarray, fallback: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """`v` with its elevation clipped to [lo, hi] (radians): a camera below the table top sees
    only the table, one straight above sees the back of the hand. `fallback` gives the heading
    when `v` is (nearly) vertical."""
    horizontal = np.array([v[0], v[1], 0.0])
    if np.linalg.norm(horizontal) < 1e-3:
        horizontal = np.array([fallback[0], fallback[1], 0.0])
    if np.linalg.norm(horizontal) < 1e-3:
        horizontal = np.array([1.0, 0.0, 0.0])
    elevation = float(np.clip(np.arcsin(np.clip(v[2], -1.0, 1.0)), lo, hi))
    return np.cos(elevation) * _unit(horizontal) + np.array([0.0, 0.0, np.sin(elevation)])


def view_directions(grasp: np.ndarray) -> dict[str, np.ndarray]:
    """Unit vectors from the look-at point to the camera of each view in `VIEWS`, computed from
    the palm axes of `grasp` (approach = palm −Y, thumb side = palm +X, fingers = palm +Z)."""
    axes = quat_to_mat(np.asarray(grasp, dtype=np.float64)[QUAT])
    thumb, approach, fingers = axes[:, 0], -axes[:, 1], axes[:, 2]
    across = np.cross(approach, [0.0, 0.0, 1.0])  # horizontal, perpendicular to the approach
    if np.linalg.norm(across) < 0.3:  # approach close to vertical: look along the thumb axis
        across = thumb
    # from the fingertips' side when across runs along the fingers (the forearm stays behind
    # the hand), else from the thumb's side
    toward = fingers if abs(np.dot(_unit(across), fingers)) > 0.5 else thumb
    across = across if np.dot(across, toward) >= 0 else -across
    side = _raised(across, thumb, SIDE_ELEVATION, SIDE_ELEVATION)
    front = _raised(approach, fingers, MIN_ELEVATION, MAX_ELEVATION)
    return {"side": side, "front": front}


def render_model(obj: SceneObject, yaw: float, hand_cfg: HandConfig) -> mujoco.MjModel:
    """The trial's scene with the hand's visual meshes (the trials' own model leaves them out:
    the physics is the same, `graspwgan.sim.hand.drop_visual_meshes`) and render-only
    settings: colours and the headlight."""
    model = compile_hand_scene(obj, hand_cfg, float(yaw), visual=True)
    ix = HandIndex.of(model)
    model.geom_rgba[ix.object_geoms] = OBJECT_RGBA
    model.geom_matid[ix.object_geoms] = -1  # rgba applies only without a material
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    model.geom_rgba[table] = TABLE_RGBA
    model.geom_matid[table] = -1
    model.vis.headlight.active = 1
    model.vis.headlight.ambient[:] = 0.35
    model.vis.headlight.diffuse[:] = 0.45
    model.vis.headlight.specular[:] = 0.1
    model.vis.map.shadowclip = 3.0  # the key light's shadow map covers the table in view
    return model


def _renderer(model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as exc:  # the GL backends raise assorted errors when libraries are missing
        raise RenderUnavailableError(f"{GL_HELP} ({type(exc).__name__}: {exc})") from exc


def _add_key_light(scene: mujoco.MjvScene, target: np.ndarray) -> None:
    """A directional light from above and to one side, casting shadows: the headlight alone
    lights everything from the eye and flattens the fingers against the object. Added to the
    scene after `update_scene`, which is where MuJoCo collects the model's (absent) lights."""
    if scene.nlight >= len(scene.lights):
        return
    light = scene.lights[scene.nlight]
    scene.nlight += 1
    direction = _unit(np.array([0.3, 0.2, -1.0]))
    light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    light.headlight = 0
    light.castshadow = 1
    light.dir[:] = direction
    light.pos[:] = target - 1.5 * direction
    light.ambient[:] = 0.1
    light.diffuse[:] = 0.55
    light.specular[:] = 0.2
    light.attenuation[:] = [1.0, 0.0, 0.0]
    light.cutoff, light.exponent, light.intensity = 180.0, 0.0, 1.0


def _image(renderer: mujoco.Renderer) -> np.ndarray:
    """The scene's RGB pixels with what lies beyond the table (the model's green skybox, or
    black) painted a neutral light grey, found by a segmentation pass: no geom there."""
    image = renderer.render().copy()
    renderer.enable_segmentation_rendering()
    try:
        empty = renderer.render()[..., 0] < 0
    finally:
        renderer.disable_segmentation_rendering()
    image[empty] = BACKGROUND
    return image


def _look_at(data: mujoco.MjData, ix: HandIndex) -> np.ndarray:
    """Midway between the palm (a point between the palm and the finger roots) and the object's
    body, from the state now: it follows the object as it is lifted, for any object shape."""
    palm = data.xpos[ix.palm_body] + data.xmat[ix.palm_body].reshape(3, 3) @ PALM_POINT
    return 0.5 * (palm + data.xpos[ix.object_body])


def _camera(target: np.ndarray, direction: np.ndarray, distance: float) -> mujoco.MjvCamera:
    """A free camera at `target + distance * direction`, looking at `target`."""
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = target
    cam.distance = distance
    cam.azimuth = float(np.degrees(np.arctan2(-direction[1], -direction[0])))
    cam.elevation = float(np.degrees(np.arcsin(-direction[2])))
    return cam


def render_frames(obj: SceneObject, grasp: np.ndarray, hand_cfg: HandConfig,
                  cfg: SimulationConfig, yaw: float = 0.0, views: tuple[str, ...] = VIEWS,
                  width: int = 320, height: int = 240) -> tuple[list[Frame], TrialOutcome]:
    """Rerun the trial and snapshot each key moment from each view (the pixels, for callers
    that check or compose them). Raises RenderUnavailableError without GL, ValueError for an
    invalid grasp or an unknown view."""
    if unknown := set(views) - set(VIEWS):
        raise ValueError(f"unknown views {sorted(unknown)} (known: {', '.join(VIEWS)})")
    grasp = np.asarray(grasp, dtype=np.float64)
    if (error := check_grasp(grasp, cfg)) is not None:
        raise ValueError(f"cannot render an invalid grasp: {error}")
    model = render_model(obj, yaw, hand_cfg)
    renderer = _renderer(model, width, height)
    ix, directions = HandIndex.of(model), view_directions(grasp)
    distance = 0.42 + 1.2 * float(max(obj.size))  # the hand and the object in frame
    frames: list[Frame] = []

    def snap(moment: str, data: mujoco.MjData) -> None:
        target = _look_at(data, ix)
        for view in views:
            renderer.update_scene(data, _camera(target, directions[view], distance))
            _add_key_light(renderer.scene, target)
            frames.append(Frame(moment, view, float(data.time), _image(renderer)))

    trial = Trial(model, grasp, cfg)
    trial.on_moment = snap
    try:
        outcome = trial.run()
        if not frames:  # start_collision: the trial never stepped; show the start pose
            snap("start (in collision)", trial.d)
    finally:
        renderer.close()
    return frames, outcome


def describe(obj: SceneObject) -> str:
    """The object as the title names it: shape and size of a primitive, id of a mesh."""
    if isinstance(obj, PrimitiveObject):
        return f"{obj.shape} {np.round(obj.size, 3).tolist()}"
    return f"{obj.object_id} ({obj.shape})"


def verdict(outcome: TrialOutcome) -> str:
    """`success`, or the failure reason with its detail."""
    return "success" if outcome.success else f"{outcome.reason}: {outcome.detail}"


def render_trial(obj: SceneObject, grasp: np.ndarray, hand_cfg: HandConfig,
                 cfg: SimulationConfig, path: str | Path, yaw: float = 0.0,
                 width: int = 320, height: int = 240, views: tuple[str, ...] = VIEWS,
                 caption: str = "") -> list[Path]:
    """Rerun the trial and save its key moments (columns) from each view (rows) as one PNG at
    `path`, titled with the object, the grasp type's name, the verdict and `caption`; returns
    the written paths. Raises RenderUnavailableError without GL."""
    frames, outcome = render_frames(obj, grasp, hand_cfg, cfg, yaw, views, width, height)
    title = (f"{describe(obj)}, {GRASP_TYPES[int(grasp_type_index(grasp))]} at "
             f"{np.round(np.asarray(grasp)[POS], 3).tolist()}: {verdict(outcome)}")
    path = Path(path)
    _save_grid(frames, [v for v in VIEWS if v in views], f"{title}\n{caption}".strip(), path)
    return [path]


def _save_grid(frames: list[Frame], views: list[str], title: str, path: Path) -> None:
    """Frames as a grid (a row per view, a column per moment), saved atomically as PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    moments = list(dict.fromkeys(f.moment for f in frames))
    height, width = frames[0].image.shape[:2]  # one pixel per pixel at dpi 100
    fig, axes = plt.subplots(len(views), len(moments), squeeze=False,
                             figsize=(len(moments) * width / 100 + 0.2,
                                      len(views) * (height / 100 + 0.3) + 0.5))
    for f in frames:
        ax = axes[views.index(f.view)][moments.index(f.moment)]
        ax.imshow(f.image)
        ax.set_title(f"{f.view}: {f.moment}, t={f.time:.2f}s", fontsize=8)
    for ax in axes.ravel():
        ax.axis("off")
    fig.suptitle(title, fontsize=9)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=100, bbox_inches="tight", format="png")
    plt.close(fig)
