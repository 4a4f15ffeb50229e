"""Where a power wrap holds: the planner's side-wrap placement swept, and bottles of 4.5-7 cm.

1. Placement sweep: on `--objects` seeded test primitives, the planner's best side power wrap
   of every box and cylinder (every depth and width, no limits), for each palm-frame
   placement of the object axis (x, z) and palm gap in the grid; success under both
   protocols, overall and within the params' size limits (wrap width <= width_max[power],
   depth <= power_side_depth_max). The earlier placement is in the grid.
2. Top wraps: the planner's best top power wrap of every test object, as the earlier planner
   proposed them (`power_top: true`, power widths 4-12 cm), with the success by shape.
3. Balls: the params' side wrap on the test balls (placed as for a cylinder of the ball's
   size), which the planner does not propose.
4. Bottles: the params' side wrap on upright cylinders of 4.5-7 cm diameter, 10 and 14 cm
   tall, under both protocols.
5. Tall objects: upright cylinders and square boxes 4-7 cm wide and 8-20 cm tall, at four
   yaws, with the wrap axis at most `top` below the object's top for each `top` of the sweep
   (`planner.power_side_top_max`; 1.0 m: always at half height, the earlier planner). None of
   them is a test object.

    python benchmarks/bench_power.py [--objects 90] [--workers 2] [--part tall ...]
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path
from typing import Annotated

import numpy as np
import pandas as pd
import typer
from bench_evaluate import seeded_test_primitives  # benchmarks/ is the script's path

from graspwgan.baselines.planner import Candidate, candidate_grasps
from graspwgan.core.grasp import rotate_grasps_about_z
from graspwgan.core.params import Params, PlannerConfig
from graspwgan.scene.depth import object_yaws
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials, simulate_table

REPO = Path(__file__).resolve().parents[1]
CENTERS = [(-0.02, 0.06), (-0.04, 0.05), (-0.04, 0.06), (-0.04, 0.07), (-0.05, 0.06),
           (-0.03, 0.06)]
GAPS = [0.02, 0.035]


def _unlimited(cfg: PlannerConfig, **placement: object) -> PlannerConfig:
    widths = tuple(cfg.width_max[:3]) + (1.0,)
    return dataclasses.replace(cfg, power_side_depth_max=1.0, width_max=widths, **placement)


def best_power(obj: PrimitiveObject, planner: PlannerConfig, approach: str = "side"
               ) -> Candidate | None:
    """The planner's best `approach` ("side" or "top") power candidate of `obj`, if any."""
    return next((c for c in candidate_grasps(obj, planner)
                 if c.label.startswith(f"power:{approach}")), None)


def power_trials(params: Params, objects: list, planner: PlannerConfig, approach: str
                 ) -> pd.DataFrame:
    """The best `approach` ("side" or "top") power candidate of each object, at its seeded yaw."""
    yaws = object_yaws(len(objects), params.evaluate_primitives.seed)
    rows = []
    for obj, yaw in zip(objects, yaws, strict=True):
        cand = best_power(obj, planner, approach)
        if cand is None:
            continue
        heading = float(cand.label.rsplit("-", 1)[1])
        depth, wrap = (obj.size[0], obj.size[1]) if heading % 180 == 0 else obj.size[1::-1]
        rows.append({"object_id": obj.object_id, "shape": obj.shape, "depth": depth,
                     "wrap": wrap, "yaw": float(yaw),
                     "grasp": rotate_grasps_about_z(cand.grasp, float(yaw))[0]})
    return pd.DataFrame(rows)


def _rate(rec: pd.DataFrame) -> str:
    return (f"{rec.success.sum()}/{len(rec)} lift, {rec.disturb_success.sum()}/{len(rec)} "
            "with pushes")


def placement_sweep(params: Params, objects: list) -> None:
    cfg = params.planner
    print("== side power wraps by placement (object axis at palm x, z; gap palm origin to "
          "surface)")
    for (x, z), gap in itertools.product(CENTERS, GAPS):
        planner = _unlimited(cfg, power_side_center=(x, z), power_side_gap=gap)
        rec = simulate_table(power_trials(params, objects, planner, "side"), objects,
                             params.simulation, params.hand)
        fits = rec[(rec.wrap <= cfg.width_max[3]) & (rec.depth <= cfg.power_side_depth_max)]
        mark = " (params)" if ((x, z), gap) == (tuple(cfg.power_side_center),
                                                 cfg.power_side_gap) else ""
        print(f"x {x:+.2f} z {z:.2f} gap {gap:.3f}{mark}: all {_rate(rec)}; within the size "
              f"limits {_rate(fits)}")


def top_wraps(params: Params, objects: list) -> None:
    """Top wraps as the earlier planner proposed them (its power widths: 4-12 cm, best 8)."""
    widths = tuple(params.planner.width_max[:3]) + (0.12,)
    prefs = tuple(params.planner.width_pref[:3]) + (0.08,)
    planner = dataclasses.replace(params.planner, power_top=True, width_max=widths,
                                  width_pref=prefs)
    rec = simulate_table(power_trials(params, objects, planner, "top"), objects,
                         params.simulation, params.hand)
    by_shape = rec.groupby("shape").success.agg(["sum", "size"]).to_dict("index")
    print(f"== top power wraps (power_top: true): {_rate(rec)}; by shape {by_shape}")


def ball_wraps(params: Params, balls: list) -> None:
    """The params side wrap on balls, which the planner does not propose it for."""
    rows = []
    yaws = object_yaws(len(balls), params.evaluate_primitives.seed)
    planner = _unlimited(params.planner)
    for ball, yaw in zip(balls, yaws, strict=True):
        cyl = PrimitiveObject(ball.object_id, "cylinder", ball.size, ball.mass, ball.friction)
        cand = best_power(cyl, planner)
        if cand is not None:  # placed as for the cylinder of the ball's size, then simulated
            rows.append({"object_id": ball.object_id, "yaw": float(yaw),
                         "grasp": rotate_grasps_about_z(cand.grasp, float(yaw))[0]})
    rec = simulate_table(pd.DataFrame(rows), balls, params.simulation, params.hand)
    print(f"== side power wraps on balls (params placement): {_rate(rec)}")


def _upright(shape: str, width: float, height: float, density: float) -> PrimitiveObject:
    """An upright cylinder or square box of `width` × `height` at `density`."""
    area = np.pi * width * width / 4 if shape == "cylinder" else width * width
    return PrimitiveObject(f"{shape}-{100 * width:.1f}x{100 * height:.0f}cm", shape,
                           (width, width, height), density * area * height, 1.0)


def bottles(params: Params) -> None:
    density = params.prep_primitives.density
    objs = [_upright("cylinder", d, h, density) for d, h in itertools.product(
        (0.045, 0.05, 0.055, 0.06, 0.065, 0.07), (0.10, 0.14))]
    grasps = [best_power(obj, params.planner).grasp for obj in objs]
    rec = evaluate_trials(objs, np.stack(grasps), None, params.simulation, params.hand)
    print(f"== bottles, the params' side wrap: {_rate(rec)}")
    print(rec[["object_id", "success", "disturb_success", "reason", "disturb_fail"]]
          .fillna("").to_string(index=False))


TALL_WIDTHS = (0.04, 0.045, 0.05, 0.055, 0.06, 0.065, 0.07)
TALL_HEIGHTS = (0.08, 0.10, 0.12, 0.14, 0.16, 0.18, 0.20)
TALL_YAWS = (0.3, 1.1, 1.9, 2.6)
TOPS = (1.0, 0.065, 0.06, 0.055, 0.05)


def tall_objects(params: Params) -> None:
    """How high on a tall object the side wrap must sit: the sweep of `power_side_top_max`."""
    print("== side power wraps on upright objects 4-7 cm wide, 8-20 cm tall, 4 yaws: the wrap "
          "axis at most `top` below the top (1.0: at half height)")
    density = params.prep_primitives.density
    for top in TOPS:
        planner = dataclasses.replace(params.planner, power_side_top_max=top)
        objs, grasps = [], []
        for shape, width, height, yaw in itertools.product(
                ("cylinder", "box"), TALL_WIDTHS, TALL_HEIGHTS, TALL_YAWS):
            obj = _upright(shape, width, height, density)
            objs.append(obj)
            grasps.append(rotate_grasps_about_z(best_power(obj, planner).grasp, yaw)[0])
        rec = evaluate_trials(objs, np.stack(grasps), None, params.simulation, params.hand)
        rec = rec.assign(height=[o.size[2] for o in objs])  # the records carry the shape
        mark = " (params)" if top == params.planner.power_side_top_max else ""
        print(f"top {top:.3f}{mark}: {_rate(rec)}; failures {rec.reason.value_counts().to_dict()}")
        for shape, part in rec.groupby("shape"):
            by_height = part.groupby("height").agg(lift=("success", "sum"),
                                                   pushes=("disturb_success", "sum"))
            by_height.index = [f"{100 * h:.0f} cm" for h in by_height.index]
            print(f"  {shape}: {_rate(part)}; of {len(TALL_WIDTHS) * len(TALL_YAWS)} a height:")
            print(by_height.T.to_string())


PARTS = ("placement", "top", "balls", "bottles", "tall")


def main(objects: int = 90, workers: int = 2,
         part: Annotated[list[str] | None, typer.Option(help=f"parts to run, of {PARTS}")] = None
         ) -> None:
    part = list(PARTS) if part is None else part
    unknown = sorted(set(part) - set(PARTS))
    if unknown:
        raise typer.BadParameter(f"unknown part {unknown}: choose from {PARTS}")
    params = Params.load(REPO / "params.yaml")
    params = dataclasses.replace(
        params, simulation=dataclasses.replace(params.simulation, workers=workers))
    test = seeded_test_primitives(params, objects)
    if "placement" in part:
        placement_sweep(params, [o for o in test if o.shape != "sphere"])
    if "top" in part:
        top_wraps(params, test)
    if "balls" in part:
        ball_wraps(params, [o for o in test if o.shape == "sphere"])
    if "bottles" in part:
        bottles(params)
    if "tall" in part:
        tall_objects(params)


if __name__ == "__main__":
    typer.run(main)
