"""Where a precision pinch sags: do the fingertips give way with the object (servo compliance),
or does the object slide past them (contact slip)?

For boxes 5.5-9 cm wide and 8 cm tall at the params' density, the planner's best precision
grasp of each type is simulated under the params' judge. Between the moment the fingers have
closed and the end of the hold, the script reports how far the object and the thumb, first and
middle fingertips moved in the palm frame (x to the thumb side, y out of the palm, z along the
fingers), and the object's move relative to the mean of those tips.

    python benchmarks/bench_sag.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import typer

from graspwgan.baselines.planner import plan_grasps
from graspwgan.core.params import Params
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.trial import Trial, compiled_model, grasp_type_name, in_palm

REPO = Path(__file__).resolve().parents[1]
TIPS = ("th", "ff", "mf")
PRECISION = ("two_finger_precision", "three_finger_precision", "all_finger_precision")


def in_palm_frame(trial: Trial, d, point: np.ndarray) -> np.ndarray:
    palm = trial.ix.palm_body
    return in_palm(d.xmat[palm], d.xpos[palm], point)


def moves(obj: PrimitiveObject, grasp: np.ndarray, params: Params) -> dict:
    """The trial's verdict and what moved, in mm, from 'closed' to 'held'."""
    trial = Trial(compiled_model(obj, 0.0, params.hand), grasp, params.simulation)
    seen: dict[str, np.ndarray] = {}

    def grab(name: str, d) -> None:
        points = [d.xpos[trial.ix.object_body]] + [d.site(f"robot0:S_{f}tip").xpos for f in TIPS]
        seen[name] = np.stack([in_palm_frame(trial, d, p) for p in points])

    trial.on_moment = grab
    out = trial.run()
    row = {"object": obj.object_id, "mass_g": round(obj.mass * 1000), "type":
           grasp_type_name(grasp), "verdict": out.reason or "firm"}
    if {"closed", "held"} <= seen.keys():
        shift = (seen["held"] - seen["closed"]) * 1000
        row |= {"object_mm": np.round(shift[0], 1).tolist(),
                **{f"{f}_tip_mm": round(float(np.linalg.norm(shift[1 + i])), 1)
                   for i, f in enumerate(TIPS)},
                "object_past_tips_mm": round(float(np.linalg.norm(shift[0] - shift[1:].mean(0))),
                                             1)}
    return row


def main(widths: str = "0.055,0.065,0.075,0.085,0.09") -> None:
    params = Params.load(REPO / "params.yaml")
    density = params.prep_primitives.density
    rows = []
    for w in (float(x) for x in widths.split(",")):
        obj = PrimitiveObject(f"box_{w * 100:.1f}cm", "box", (w, w, 0.08), density * w * w * 0.08,
                              params.prep_primitives.friction)
        done: set[str] = set()
        for grasp in plan_grasps(obj, params.planner, 12):
            kind = grasp_type_name(grasp)
            if kind in PRECISION and kind not in done:
                done.add(kind)
                rows.append(moves(obj, grasp, params))
    print(pd.DataFrame(rows).to_string(index=False))


if __name__ == "__main__":
    typer.run(main)
