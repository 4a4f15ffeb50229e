"""What stiffer finger servos would do: the planner's best grasp of each type under other gains.

The hand model's finger servos are kp = 1 N·m/rad with ±0.72-0.9 N·m (gymnasium-robotics and
MuJoCo Menagerie alike); Shadow's own robot description (sr_description) limits the finger
flexion joints to 2 N·m. No reference gives the real hand's position gain, so this is a
sensitivity figure, not a setting: for each (kp, torque limit) the planner's best grasp of every
grasp type on `--objects` seeded test primitives is simulated under both protocols. The gains
are changed in this process only (one worker), on every finger and thumb actuator.

`--ramp S` also runs each variant with the finger targets moved from the pre-grasp to the grasp
posture over S seconds of the close, as a trajectory controller would, instead of at once.

    python benchmarks/bench_gains.py [--objects 60] [--ramp 0.3]
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pandas as pd
import typer
from bench_evaluate import seeded_test_primitives  # benchmarks/ is the script's path

import graspwgan.sim.hand as hand_module
from graspwgan.baselines.planner import candidate_grasps
from graspwgan.core.grasp import rotate_grasps_about_z
from graspwgan.core.params import Params
from graspwgan.scene.depth import object_yaws
from graspwgan.sim.engine import simulate_table
from graspwgan.sim.trial import Trial, compiled_model

REPO = Path(__file__).resolve().parents[1]
VARIANTS = [(1.0, None), (3.0, 2.0), (10.0, 2.0)]  # (kp, ±limit N·m; None: the model's)
_configure = hand_module._configure_hand


def use_gains(kp: float, limit: float | None) -> None:
    """Every later compiled hand gets finger and thumb servos of gain `kp` (and `limit`)."""
    def configure(hand, cfg) -> None:
        _configure(hand, cfg)
        for actuator in hand.actuators:
            if "WRJ" not in actuator.name:
                actuator.gainprm[0], actuator.biasprm[1] = kp, -kp
                if limit is not None:
                    actuator.forcerange = [-limit, limit]
    hand_module._configure_hand = configure
    compiled_model.cache_clear()


def use_ramp(seconds: float) -> None:
    """Later trials close with targets moved linearly over `seconds` (0: at once, the
    protocol), then held at the grasp posture for the rest of the close."""
    def close(self: Trial, chunks: int) -> str | None:
        ramp = min(chunks, max(1, int(round(seconds / self.m.opt.timestep))
                               // self.cfg.chunk_steps))
        for i in range(chunks):
            self.d.ctrl[:] = self.pre + (self.closed - self.pre) * min(1.0, (i + 1) / ramp)
            if error := self._advance(self.cfg.chunk_steps):
                return error
        return None

    Trial._close = _close if seconds == 0 else close


_close = Trial._close


def best_of_each_type(params: Params, objects: list) -> pd.DataFrame:
    yaws = object_yaws(len(objects), params.evaluate_primitives.seed)
    rows = []
    for obj, yaw in zip(objects, yaws, strict=True):
        seen: set[str] = set()
        for cand in candidate_grasps(obj, params.planner):
            kind = cand.label.split(":")[0]
            if kind not in seen:
                seen.add(kind)
                rows.append({"object_id": obj.object_id, "yaw": float(yaw), "kind": kind,
                             "grasp": rotate_grasps_about_z(cand.grasp, float(yaw))[0]})
    return pd.DataFrame(rows)


def main(objects: int = 60, ramp: float = 0.0) -> None:
    params = Params.load(REPO / "params.yaml")
    sim = dataclasses.replace(params.simulation, workers=1)  # the patch lives in this process
    test = seeded_test_primitives(params, objects)
    table = best_of_each_type(params, test)
    for (kp, limit), seconds in [(v, r) for v in VARIANTS for r in sorted({0.0, ramp})]:
        use_gains(kp, limit)
        use_ramp(seconds)
        rec = simulate_table(table, test, sim, params.hand)
        by_type = rec.groupby("kind")[["success", "disturb_success"]].mean().mul(100).round(1)
        print(f"== kp {kp} N·m/rad, limit {'model' if limit is None else f'±{limit} N·m'}, "
              f"close {'at once' if seconds == 0 else f'ramped over {seconds} s'}: "
              f"{len(rec)} trials, success {100 * rec.success.mean():.1f}%, with pushes "
              f"{100 * rec.disturb_success.mean():.1f}%")
        print(by_type.to_string())


if __name__ == "__main__":
    typer.run(main)
