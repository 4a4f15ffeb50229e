"""What stiffer finger servos would do: the planner's best grasp of each type under other gains.

The hand model's finger servos are kp = 1 N·m/rad with ±0.72-0.9 N·m (gymnasium-robotics and
MuJoCo Menagerie alike); Shadow's own robot description (sr_description) limits the finger
flexion joints to 2 N·m. Shadow's own simulated controllers (`--shadow`) are the reference
for the gains; the other variants are sensitivity figures, not settings: for each (kp,
torque limit) the planner's best grasp of every grasp type on `--objects` seeded test
primitives is simulated under both protocols. The gains are changed in this process only (one
worker), on every finger and thumb actuator.

`--thumb` changes the thumb's servos only (kp 2 and 3, every thumb joint at ±3 N·m: the limit
sr_description gives the thumb's proximal joint), the fingers keep the model's.

`--dexgraspbench` compares the model's servos with DexGraspBench's (JYChen18/DexGraspBench,
`assets/hand/shadow/right_hand.xml`: kp 5 and ±3 N·m on every hand actuator; its README: the
hand's kp raised from 1 to 5), fingers and thumb alike.

`--spec-limits` compares the model's servos with the same gain under the torque limits of Shadow's
own robot description (shadow-robot/sr_common, `sr_description/hand/xacro`: every finger joint
2 N·m; thumb base 5, proximal 3, hub 2, middle 2, distal 1 N·m), fingers and thumb alike.

`--shadow` compares the model's servos with Shadow Robot's own simulated controllers
(`hand.servos: shadow`, graspwgan.sim.servos: PID with a bounded integral term, from
shadow-robot/sr_common `sr_description/hand/config/rh_controller_gazebo.yaml`).

`--reference` also judges the reference set of `tests/test_judge_reference.py` (20 good grasps,
103 must-fail ones) under each variant.

`--ramp S` also runs each variant with the finger targets moved from the pre-grasp to the grasp
posture over S seconds of the close, as a trajectory controller would, instead of at once.

    python benchmarks/bench_gains.py [--objects 60] [--ramp 0.3] [--thumb | --dexgraspbench |
                                     --spec-limits | --shadow] [--reference]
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
from graspwgan.sim.engine import evaluate_trials, simulate_table
from graspwgan.sim.trial import Trial, compiled_model

REPO = Path(__file__).resolve().parents[1]
VARIANTS = [(1.0, None), (3.0, 2.0), (10.0, 2.0)]  # (kp, ±limit N·m; None: the model's)
THUMB_VARIANTS = [(1.0, None), (2.0, 3.0), (3.0, 3.0)]  # ±3: sr_description's thumb proximal joint
DEXGRASPBENCH_VARIANTS = [(1.0, None), (5.0, 3.0)]  # its Shadow hand's servos
# sr_description's effort limits by the model's actuator (its THJ4 is Shadow's THJ5, ...);
# every other finger actuator 2 N·m.
SR_DESCRIPTION_LIMITS = {"A_THJ4": 5.0, "A_THJ3": 3.0, "A_THJ2": 2.0, "A_THJ1": 2.0,
                         "A_THJ0": 1.0}
SPEC = "sr_description"
SPEC_VARIANTS = [(1.0, None), (1.0, SPEC)]
_configure = hand_module._configure_hand


def spec_limit(actuator_name: str) -> float:
    """sr_description's torque limit of the joint the model's actuator drives."""
    return SR_DESCRIPTION_LIMITS.get(actuator_name.split(":")[-1], 2.0)


def use_gains(kp: float, limit: float | str | None, thumb_only: bool = False) -> None:
    """Every later compiled hand gets finger and thumb servos (or the thumb's only) of gain
    `kp` (and `limit`: a bound in N·m, or `SPEC` for sr_description's per joint)."""
    def configure(hand, cfg) -> None:
        _configure(hand, cfg)
        for actuator in hand.actuators:
            if "THJ" in actuator.name or not thumb_only and "WRJ" not in actuator.name:
                actuator.gainprm[0], actuator.biasprm[1] = kp, -kp
                bound = spec_limit(actuator.name) if limit == SPEC else limit
                if bound is not None:
                    actuator.forcerange = [-bound, bound]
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


def judge_reference(servos: str) -> dict[str, list[tuple[str, str, bool, str]]]:
    """The judge's reference set judged under `servos` and whatever is patched in this process
    (its trials run here, `workers` 1): tests/test_judge_reference.py's good and must-fail rows."""
    import sys

    sys.path.insert(0, str(REPO))
    import tests.test_judge_reference as ref

    ref.evaluate_trials = lambda *a, **k: evaluate_trials(*a, **{**k, "workers": 1})
    return ref.judge.__wrapped__(servos)


def reference_set(servos: str = "model") -> str:
    """The judge's reference set under the gains in use: good grasps that hold, must-fail
    grasps that succeed (in this process: the gains are patched here only)."""
    judged = judge_reference(servos)
    good = [(o, k, r) for o, k, s, r in judged["good"] if not s]
    bad = sum(s for *_, s, _ in judged["bad"])
    return (f"reference set: {len(judged['good']) - len(good)} of {len(judged['good'])} good "
            f"grasps hold, {bad} of {len(judged['bad'])} must-fail succeed; failing good: {good}")


def print_records(title: str, rec: pd.DataFrame) -> None:
    """One variant's totals under both protocols, then its success by grasp type."""
    print(f"== {title}: {len(rec)} trials, success {100 * rec.success.mean():.1f}%, with pushes "
          f"{100 * rec.disturb_success.mean():.1f}%")
    print(rec.groupby("kind")[["success", "disturb_success"]].mean().mul(100).round(1)
          .to_string())


def compare_servos(params: Params, test: list, reference: bool) -> None:
    """The model's position servos against Shadow's simulated PID controllers, both as
    `hand.servos` selects them (no patching: any worker count), the planner placing its
    grasps for the grip of each."""
    for servos in ("model", "shadow"):
        with_servos = params.with_servos(servos)
        table = best_of_each_type(with_servos, test)
        rec = simulate_table(table, test, with_servos.simulation, with_servos.hand)
        print_records(f"servos {servos}", rec)
        print(rec.groupby("kind")["reason"].value_counts().unstack(fill_value=0).to_string())
        if reference:
            print(reference_set(servos))


def main(objects: int = 60, ramp: float = 0.0, thumb: bool = False,
         dexgraspbench: bool = False, spec_limits: bool = False, shadow: bool = False,
         reference: bool = False) -> None:
    params = Params.load(REPO / "params.yaml")
    test = seeded_test_primitives(params, objects)
    if shadow:
        return compare_servos(params, test, reference)
    params = params.with_servos("model")  # the variants change the model's position servos
    sim = dataclasses.replace(params.simulation, workers=1)  # the patch lives in this process
    table = best_of_each_type(params, test)
    variants = (THUMB_VARIANTS if thumb else DEXGRASPBENCH_VARIANTS if dexgraspbench
                else SPEC_VARIANTS if spec_limits else VARIANTS)
    for (kp, limit), seconds in [(v, r) for v in variants for r in sorted({0.0, ramp})]:
        use_gains(kp, limit, thumb_only=thumb)
        use_ramp(seconds)
        rec = simulate_table(table, test, sim, params.hand)
        servos = "thumb" if thumb else "fingers and thumb"
        bound = ("model" if limit is None else limit if limit == SPEC
                 else f"±{limit} N·m")
        print_records(f"{servos}: kp {kp} N·m/rad, limit {bound}, close "
                      f"{'at once' if seconds == 0 else f'ramped over {seconds} s'}", rec)
        if reference:
            print(reference_set("model"))


if __name__ == "__main__":
    typer.run(main)
