"""The two-finger pre-grasp thumb under Shadow's controllers: which rotation lets the pinch close.

Under `hand.servos: shadow` the thumb flexes ahead of its rotation, so the pre-grasp thumb
rotation (THJ4) decides whether the pinch closes across a narrow box or the thumb meets its far
end first (graspwgan.sim.postures, docs/simulation.md). For each THJ4 value this reruns, in a
fresh process and in-process (`workers` 1, so the patched posture is the one every trial uses),
the planner's top-2 two-finger grasps of the default primitives and the judge's reference set,
with the default params (Shadow's servos):

    python benchmarks/bench_pinch.py --thumb 0.3 --thumb 0.45 --thumb 0.5 --thumb 0.53
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

REPO = Path(__file__).resolve().parents[1]


def measure(thumb: float) -> dict:
    """Two-finger successes by shape and the reference set's good grasps that hold, with the
    two-finger pre-grasp THJ4 at `thumb` (this process only)."""
    sys.path.insert(0, str(REPO / "benchmarks"))
    from bench_gains import judge_reference
    from bench_simulation import planner_trials

    import graspwgan.sim.postures as postures
    from graspwgan.sim.engine import evaluate_trials

    postures.SHADOW_PRE_GRASP["two_finger_precision"]["THJ4"] = thumb
    judged = judge_reference("shadow")
    hand, sim, _, pairs = planner_trials(str(REPO / "params.yaml"))
    pinch = [(o, g) for o, g in pairs if int(np.argmax(g[7:11])) == 0]
    rec = evaluate_trials([o for o, _ in pinch], np.stack([g for _, g in pinch]), None, sim, hand,
                          workers=1)
    by_shape = rec.groupby("shape")["success"].agg(["sum", "size"])
    return {"thumb": thumb, "pinches": {s: [int(r["sum"]), int(r["size"])]
                                        for s, r in by_shape.iterrows()},
            "reference_good": [sum(s for _, _, s, _ in judged["good"]), len(judged["good"])],
            "must_fail_succeed": sum(s for _, _, s, _ in judged["bad"])}


def main(thumb: Annotated[list[float] | None, typer.Option(help="THJ4 values to compare")] = None,
         one: Annotated[bool, typer.Option(hidden=True)] = False) -> None:
    thumb = thumb or [0.3, 0.5]
    if one:
        print(json.dumps(measure(thumb[0])))
        return
    print("| two-finger pre-grasp THJ4 | box pinches | cylinder pinches | reference set good "
          "| must-fail succeed |")
    print("|---|---|---|---|---|")
    for value in thumb:
        out = subprocess.run([sys.executable, __file__, "--one", "--thumb", str(value)],
                             check=True, capture_output=True, text=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        cells = [f"{r['pinches'].get(s, [0, 0])[0]} of {r['pinches'].get(s, [0, 0])[1]}"
                 for s in ("box", "cylinder")]
        good, total = r["reference_good"]
        print(f"| {value} | {cells[0]} | {cells[1]} | {good} of {total} "
              f"| {r['must_fail_succeed']} |", flush=True)


if __name__ == "__main__":
    typer.run(main)
