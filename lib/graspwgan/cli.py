"""The `graspwgan` console script: user utilities (simulate one grasp, sample grasps, ...).

Pipeline stages are not here: each is `python -m stages.<name>`, run by DVC. Each command
imports what it needs inside its body: the library pulls in MuJoCo and torch, and
`graspwgan --help` or a usage error should not wait seconds for them.
"""

from __future__ import annotations

import math
import sys
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(no_args_is_help=True, add_completion=False,  # help: main_options' docstring
                  context_settings={"help_option_names": ["-h", "--help"]})


class Shape(StrEnum):
    """The primitive shapes (validated by the parser, before any heavy import)."""

    box = "box"
    cylinder = "cylinder"
    sphere = "sphere"


class Format(StrEnum):
    json = "json"
    csv = "csv"


class Latents(StrEnum):
    """How an image's n latents are drawn (params.yaml `sampling.latents`)."""

    uniform = "uniform"
    stratified = "stratified"


class View(StrEnum):
    """Which views a trial picture shows (graspwgan.reports.render): rows of the picture."""

    both = "both"
    side = "side"
    front = "front"


class Dataset(StrEnum):
    """Where `replay` looks up a trial's object (auto: from the row's shape, else both)."""

    auto = "auto"
    primitives = "primitives"
    ycb = "ycb"


class Units(StrEnum):
    """Length unit of a user's mesh file (`grasp --mesh`)."""

    m = "m"
    cm = "cm"
    mm = "mm"


def _picture_size(text: str, hint: str) -> tuple[int, int]:
    """`WxH` in pixels (e.g. 640x480), checked here so a typo fails before MuJoCo loads."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise typer.BadParameter(f"{text!r} is not WIDTHxHEIGHT, e.g. 640x480",
                                 param_hint=hint) from None
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        raise typer.BadParameter(f"{text!r}: each side must be 16 to 4096 pixels",
                                 param_hint=hint)
    return width, height


def _views(view: View) -> tuple[str, ...]:
    return ("side", "front") if view is View.both else (view.value,)


def _version(value: bool) -> None:
    if value:
        from graspwgan import __version__

        typer.echo(__version__)
        raise typer.Exit()


@app.callback()
def main_options(version: Annotated[bool, typer.Option(
        "--version", callback=_version, is_eager=True, help="Print the version and exit.")]
        = False) -> None:
    """graspwgan utilities. Pipeline stages run through `dvc repro`."""


@app.command("exp-args")
def exp_args_command(profile: str, base: str = "params.yaml") -> None:
    """Print `-S key=value` arguments of a params profile, for `dvc exp run`."""
    import shlex

    from graspwgan.core.profiles import exp_args

    typer.echo(" ".join(shlex.quote(a) for a in exp_args(profile, base)))


@app.command()
def repro(
    targets: Annotated[list[str] | None, typer.Argument(
        help="stages to bring up to date, with everything upstream (default: all)")] = None,
    jobs: Annotated[int, typer.Option("-j", "--jobs", min=1,
                                      help="stages at most running at once")] = 2,
    force: Annotated[bool, typer.Option("-f", "--force",
                                        help="rerun every stage, as `dvc repro -f`")] = False,
) -> None:
    """`dvc repro` with independent stages side by side (DVC runs one at a time); each
    stage's output goes to .dvc/tmp/repro/<stage>.log."""
    from graspwgan.pipeline.parallel import repro as run_repro

    run_repro(targets or [], jobs, Path("."), force)


@app.command()
def simulate(
    shape: Annotated[Shape, typer.Option(help="the primitive")] = Shape.box,
    size: Annotated[tuple[float, float, float], typer.Option(
        help="full extent x y z in metres (cylinder/sphere: diameter diameter height)")] = (
        0.06, 0.06, 0.08),
    grasp: Annotated[str | None, typer.Option(
        help='"px,py,pz,qw,qx,qy,qz,t0,t1,t2,t3" in the world frame')] = None,
    planner_rank: Annotated[int | None, typer.Option(
        help="use the planner's grasp of this rank instead of --grasp")] = None,
    yaw: Annotated[float, typer.Option(help="object rotation about z, radians")] = 0.0,
    params: Annotated[Path, typer.Option(help="params file")] = Path("params.yaml"),
    render: Annotated[Path | None, typer.Option(help="save key-moment pictures to PNG")] = None,
    render_size: Annotated[str, typer.Option(
        help="size of each picture of --render, WIDTHxHEIGHT pixels")] = "320x240",
    view: Annotated[View, typer.Option(help="views of --render: side, front or both")]
        = View.both,
) -> None:
    """Run one grasp trial on one primitive and print its outcome as JSON."""
    import json
    import os

    for extent in size:
        _finite(extent, "--size", positive=True)
    _finite(yaw, "--yaw")

    width, height = _picture_size(render_size, "--render-size")
    if render is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")  # read by MuJoCo at import; must come first

    import numpy as np

    from graspwgan.baselines.planner import plan_grasps
    from graspwgan.core.params import Params
    from graspwgan.scene.spec import PrimitiveObject
    from graspwgan.sim.trial import check_grasp, run_trial

    p = Params.load(params)
    prim = p.prep_primitives
    sx, sy, sz = size
    volume = {"box": sx * sy * sz, "cylinder": np.pi * sx * sx / 4 * sz,
              "sphere": np.pi * sx ** 3 / 6}[shape.value]
    obj = PrimitiveObject("cli", shape.value, (sx, sy, sz), prim.density * volume, prim.friction)
    if (grasp is None) == (planner_rank is None):
        raise typer.BadParameter("give exactly one of --grasp and --planner-rank")
    if grasp is not None:
        try:
            g = np.array([float(v) for v in grasp.split(",")])
        except ValueError as exc:
            raise typer.BadParameter(f"not a list of numbers: {exc}",
                                     param_hint="--grasp") from exc
        if (error := check_grasp(g, p.simulation)) is not None:
            raise typer.BadParameter(error, param_hint="--grasp")
    else:
        grasps = plan_grasps(obj, p.planner, planner_rank + 1)
        if planner_rank >= len(grasps):
            raise typer.BadParameter(f"the planner has only {len(grasps)} grasps for this object",
                                     param_hint="--planner-rank")
        g = grasps[planner_rank]
    hand_cfg, sim_cfg = p.hand, p.simulation
    if yaw:
        from graspwgan.core.grasp import rotate_grasps_about_z

        g = rotate_grasps_about_z(g, yaw)[0]
    out = run_trial(obj, g, hand_cfg, sim_cfg, yaw)
    result = {"object": {"shape": shape.value, "size": list(size), "mass": obj.mass},
              "grasp": np.round(g, 6).tolist(), **out.as_dict()}
    if render is not None:
        from graspwgan.core.errors import RenderUnavailableError
        from graspwgan.reports.render import render_trial

        try:
            result["pictures"] = [str(f) for f in render_trial(
                obj, g, hand_cfg, sim_cfg, render, yaw, width, height, _views(view))]
        except RenderUnavailableError as exc:  # the trial's outcome still stands
            sys.stderr.write(f"warning: no pictures: {exc}\n")
    typer.echo(json.dumps(result, indent=2))


@app.command()
def replay(
    trials: Annotated[Path, typer.Argument(
        help="trials table, e.g. data/evaluation/primitives_trials.parquet or ycb_trials.parquet")],
    row: Annotated[int, typer.Option(help="row of the table, from 0")],
    out: Annotated[Path, typer.Option(help="PNG file to write")],
    params: Annotated[Path, typer.Option(help="params file (hand and simulation)")]
        = Path("params.yaml"),
    data_dir: Annotated[Path, typer.Option(help="folder of <dataset>/objects.parquet")]
        = Path("data"),
    dataset: Annotated[Dataset, typer.Option(help="objects table of the row's object")]
        = Dataset.auto,
    size: Annotated[str, typer.Option(help="size of each picture, WIDTHxHEIGHT pixels")]
        = "320x240",
    view: Annotated[View, typer.Option(help="side, front or both")] = View.both,
) -> None:
    """Rerun one stored trial (a row of an evaluation's trials table) and save its pictures."""
    import os

    width, height = _picture_size(size, "--size")
    os.environ.setdefault("MUJOCO_GL", "egl")  # read by MuJoCo at import; must come first

    from graspwgan.core.params import Params
    from graspwgan.reports.replay import replay_trial, stored_trial

    stored = stored_trial(trials, row, data_dir, None if dataset is Dataset.auto else dataset.value)
    paths = replay_trial(stored, out, Params.load(params), width, height, _views(view))
    typer.echo("\n".join(str(p) for p in paths))


@app.command()
def version() -> None:
    """Print the package version (as `graspwgan --version`)."""
    _version(True)


@app.command()
def sample(
    model: Annotated[Path, typer.Option(help="Model dir (with generator.pt) or the .pt file.")],
    depth: Annotated[Path, typer.Option(help=".npy depth image(s), metres: (32,32), (B,32,32).")],
    n: Annotated[int, typer.Option("-n", "--n", help="Grasps per image.")] = 5,
    format: Annotated[Format, typer.Option(help="Output format.")] = Format.json,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the latents z ~ U[-1,1]^latent_dim.")]
        = 0,
    soft: Annotated[bool, typer.Option(help="Print the type softmax instead of a one-hot type "
                                            "(one-hot grasps go straight into `simulate`).")]
        = False,
    type_temperature: Annotated[float, typer.Option(
        min=0.01, help="Type head: draw types from p(type | depth) ** (1 / T), as "
                       "params.yaml `sampling.type_temperature` (the stages' 0.7).")] = 0.7,
    type_weights: Annotated[str, typer.Option(
        help="Type head: then weight the four types' probabilities by these, in the order "
             "two,three,all-finger,power, as params.yaml `sampling.type_weights` (the "
             "stages' 0.1,0.3,0.2,0.5).")] = "0.1,0.3,0.2,0.5",
    survival_weight: Annotated[float, typer.Option(
        min=0.0, help="Survival head: then weight each type by its P(survives the pushes | "
                      "depth) ** this, as params.yaml `sampling.survival_weight` (the stages' "
                      "1; 0: none; ignored by a generator without the head).")] = 1.0,
    hold: Annotated[Path | None, typer.Option(
        help="Hold head (train_success's models/success/hold.pt, for models/primitives): then "
             "weight each type by its P(holds | depth) ** --hold-weight, as the stages do.")]
        = None,
    hold_weight: Annotated[float, typer.Option(
        min=0.0, help="With --hold: the power of the hold head, as params.yaml "
                      "`sampling.hold_weight` (the stages' 1).")] = 1.0,
    latents: Annotated[Latents, typer.Option(
        help="An image's n latents independent (uniform) or a Latin hypercube (stratified: "
             "each still uniform, together spread over z), as params.yaml "
             "`sampling.latents` (the stages' stratified).")] = Latents.stratified,
) -> None:
    """Print grasps sampled from a trained generator for the given depth image(s)."""
    weights = _floats(type_weights, 4, "--type-weights")
    if min(weights) <= 0:
        raise typer.BadParameter(f"{type_weights!r}: every weight must be > 0",
                                 param_hint="--type-weights")
    from graspwgan.core.params import SamplingConfig
    from graspwgan.gan.holding import attach_hold_head
    from graspwgan.gan.sampling import (
        format_grasps,
        load_depth_file,
        load_generator,
        sample_grasps,
        types_to_one_hot,
    )

    generator, _ = load_generator(model, sampling=SamplingConfig(
        type_temperature, weights, survival_weight, latents=latents.value))
    if hold is not None:
        generator = attach_hold_head(generator, hold, hold_weight)
    images = load_depth_file(depth, generator.depth_range)
    grasps = sample_grasps(generator, images, n, seed=seed)
    typer.echo(format_grasps(grasps if soft else types_to_one_hot(grasps), format.value),
               nl=False)


def _floats(text: str | None, count: int, hint: str) -> tuple[float, ...] | None:
    """`a,b,c` as `count` floats, checked before anything heavy loads."""
    if text is None:
        return None
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise typer.BadParameter(f"{text!r}: want {count} comma-separated finite numbers",
                                 param_hint=hint)
    return values


def _finite(value: float | None, hint: str, positive: bool = False) -> None:
    """Refuse NaN and infinity (and, with `positive`, values <= 0) before any work."""
    if value is not None and not (math.isfinite(value) and (value > 0 or not positive)):
        want = "a finite number > 0" if positive else "a finite number"
        raise typer.BadParameter(f"{value}: want {want}", param_hint=hint)


def _sensor_points(depth: Path | None, cloud: Path | None, intrinsics: tuple[float, ...] | None,
                   camera_pose: tuple[float, ...] | None, depth_units: str):
    """The table-frame points of `grasp --cloud`, or of a real camera's `--depth` file."""
    from graspwgan.api.views import depth_to_cloud, load_cloud, load_npy

    if cloud is not None:
        return load_cloud(cloud)
    image = load_npy(depth, "--depth")
    return depth_to_cloud(image, intrinsics, camera_pose, depth_units, f"--depth {depth}")


@app.command()
def grasp(
    mesh: Annotated[Path | None, typer.Option(
        help="your object: a .obj, .stl or .ply mesh file")] = None,
    depth: Annotated[Path | None, typer.Option(
        help="or a real camera's z-depth image, .npy (H, W), with --intrinsics and "
             "--camera-pose")] = None,
    cloud: Annotated[Path | None, typer.Option(
        help="or a point cloud in the table frame, .npy (N, 3) or .ply, metres")] = None,
    intrinsics: Annotated[str | None, typer.Option(help="fx,fy,cx,cy of --depth, pixels")]
        = None,
    camera_pose: Annotated[str | None, typer.Option(
        help="x,y,z,qw,qx,qy,qz of the --depth camera (OpenCV axes) in the table frame: "
             "table top z = 0, object near x = y = 0")] = None,
    depth_units: Annotated[Units, typer.Option(help="unit of --depth values (m or mm)")]
        = Units.m,
    units: Annotated[Units, typer.Option(help="length unit of the mesh file")] = Units.m,
    scale: Annotated[float | None, typer.Option(
        help="multiply the mesh by this to get metres (instead of --units)")] = None,
    model: Annotated[Path, typer.Option(help="trained model dir (generator.pt, critic.pt)")]
        = Path("models/ycb"),
    n: Annotated[int, typer.Option("-n", "--n", min=1, help="grasps to print, best first")]
        = 5,
    candidates: Annotated[int, typer.Option(min=1, help="GAN samples the critic ranks")] = 32,
    seed: Annotated[int, typer.Option(min=0, help="seed of the latents z")] = 0,
    params: Annotated[Path, typer.Option(help="params file (camera, hand, trial)")]
        = Path("params.yaml"),
    simulate: Annotated[bool, typer.Option(
        help="run each grasp through the trial: on the mesh, or on the object as --depth or "
             "--cloud saw it (the hull of its points and their footprint on the table)")]
        = False,
    render: Annotated[Path | None, typer.Option(
        help="folder for a picture of each grasp's trial (needs EGL or OSMesa)")] = None,
) -> None:
    """Grasps for your own object, from a mesh (prepared as prep_ycb prepares YCB meshes), a
    real camera's depth image or a point cloud: sampled by the GAN, ranked by its critic,
    printed as JSON; with --simulate and --render, each grasp's trial and pictures."""
    import json
    import os
    import sys

    given = [name for name, v in (("--mesh", mesh), ("--depth", depth), ("--cloud", cloud))
             if v is not None]
    if len(given) != 1:
        raise typer.BadParameter("give exactly one of --mesh, --depth, --cloud"
                                 + (f" (got {', '.join(given)})" if given else ""))
    _finite(scale, "--scale", positive=True)
    pose = _floats(camera_pose, 7, "--camera-pose")
    focal = _floats(intrinsics, 4, "--intrinsics")
    if depth is not None and (focal is None or pose is None):
        from graspwgan.core.errors import UsageError

        raise UsageError("--depth needs --intrinsics fx,fy,cx,cy and --camera-pose "
                         "x,y,z,qw,qx,qy,qz (the camera in the table frame)")
    if render is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")  # read by MuJoCo at import; must come first
    from graspwgan.api import Grasper
    from graspwgan.core.errors import RenderUnavailableError

    grasper = Grasper.load(model, params)
    if mesh is not None:
        obj = grasper.prepare(mesh, units.value, scale)
        best = grasper.grasps(obj, n, candidates, seed)
        trial_grasps = best
        about = {"mesh": str(mesh), "size_m": [round(float(v), 4) for v in obj.size],
                 "mass_kg": round(obj.mass, 4)}
    else:
        what = f"--cloud {cloud}" if cloud is not None else f"--depth {depth}"
        points = _sensor_points(depth, cloud, focal, pose, depth_units.value)
        best = grasper.grasps_for_image(grasper.image_from_cloud(points), n, candidates, seed)
        about = {"cloud" if cloud is not None else "depth": str(cloud or depth)}
        if simulate or render is not None:  # on the object as seen (graspwgan.api.seen)
            obj, shift = grasper.seen_object(points, what=what)
            trial_grasps = [g.moved(-shift) for g in best]
            about["seen_object"] = {"size_m": [round(float(v), 4) for v in obj.size],
                                    "mass_kg": round(obj.mass, 4),
                                    "footprint_centre_m": [round(float(v), 4) for v in shift]}
    rows = [g.as_dict() for g in best]
    if simulate:
        for row, out in zip(rows, grasper.simulate(obj, trial_grasps), strict=True):
            row["trial"] = out.as_dict()
    if render is not None:
        try:
            for i, (row, g) in enumerate(zip(rows, trial_grasps, strict=True)):
                pictures = grasper.render(obj, g, render / f"grasp_{i}.png")
                row["pictures"] = [str(p) for p in pictures]
        except RenderUnavailableError as exc:  # the grasps and trials still stand
            sys.stderr.write(f"warning: no pictures: {exc}\n")
    typer.echo(json.dumps({"object": about, "model": str(model), "grasps": rows}, indent=2))


def main() -> None:
    """Entry point of the console script (errors as one line, see graspwgan.core.runner)."""
    from graspwgan.core.runner import run_app

    run_app(app)


if __name__ == "__main__":
    main()
