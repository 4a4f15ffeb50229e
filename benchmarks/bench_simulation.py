"""Simulation figures: the trial-rate bounds, trials/s on 1 and 2 workers, 3,000-trial wall
time, and planner success in simulation on the default profile's objects by shape and grasp type.

Two bounds, in the same run as the engine:
- held: bare mj_step/s/core of the hand holding an object x cores / mean steps a trial. The
  steps of a trial are dearer than those of a still grasp (contacts come and go, the solver's
  warm start helps less), so no engine can reach it.
- replay: the very steps of the measured trials, their recorded inputs replayed in one C call
  per trial (`mujoco.rollout`), no Python between them: what the physics alone costs.

    python benchmarks/bench_simulation.py [--params params.yaml] [--speed-trials 160]
        [--rounds 1] [--speed-only]

With `--rounds R` the engine (1 and 2 workers) and the replay bound are timed R times,
alternating, and each figure's median is printed: on a VM whose speed drifts between minutes
a ratio from one round is not settled. Two figures are built not to drift:
- paired: each process (1, then 2 at once) runs its trials scene by scene, the engine's own
  call for a scene's trials (`run_chunk`, its scene compiled afresh) and the replay of the same
  trials back to back, which one first alternating; the engine/replay ratio of the sums.
- bracketed: the 2-worker pool's wall time (process start included) against the mean of a
  2-core replay timed just before and just after it.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np
import pandas as pd
from mujoco import rollout

from graspwgan.baselines.planner import plan_grasps
from graspwgan.core.config import load_section
from graspwgan.core.grasp import make_grasp
from graspwgan.core.params import (
    HandConfig,
    PlannerConfig,
    PrimitivesConfig,
    SimulationConfig,
)
from graspwgan.core.pool import map_in_processes
from graspwgan.core.rotations import quat_canonical
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from graspwgan.sim.blocks import CONTROL, EVERYTHING, PHYSICS
from graspwgan.sim.engine import evaluate_trials
from graspwgan.sim.trial import Trial, compiled_model
from graspwgan.sim.worker import run_chunk

TOP_K = 2  # the planner's top 2 per object, as the paper labels (params-paper-recipe.yaml)


def step_rate(obj, grasp, hand: HandConfig, sim: SimulationConfig, steps: int = 20000) -> float:
    """mj_step/s of the hand-and-object model with the object held (6-10 active contacts)."""
    trial = Trial(compiled_model(obj, 0.0, hand), grasp, sim)
    trial._place()
    trial.d.ctrl[:] = trial.closed
    mujoco.mj_step(trial.m, trial.d, nstep=300)
    t0 = time.perf_counter()
    mujoco.mj_step(trial.m, trial.d, nstep=steps)
    return steps / (time.perf_counter() - t0)


def _step_rate_job(job) -> float:
    return step_rate(*job)


def recorded_inputs(obj, grasp, hand: HandConfig, sim: SimulationConfig
                    ) -> tuple[np.ndarray, np.ndarray] | None:
    """A trial's state before its first step and the inputs of every step it took (stepped
    chunk by chunk, recording what each chunk was given); None if it never stepped."""
    trial = Trial(compiled_model(obj, 0.0, hand), grasp, sim)
    trial.batched = False
    m, d, real = trial.m, trial.d, trial._advance
    start, inputs = [], []

    def advance(nstep: int):
        if not start:
            start.append(np.empty(mujoco.mj_stateSize(m, EVERYTHING)))
            mujoco.mj_getState(m, d, start[0], EVERYTHING)
        control = np.empty(mujoco.mj_stateSize(m, CONTROL))
        mujoco.mj_getState(m, d, control, CONTROL)
        inputs.append(np.repeat(control[None], nstep, axis=0))
        return real(nstep)

    trial._advance = advance
    trial.run()
    return (start[0], np.concatenate(inputs)) if start else None


def replay_one(obj, hand: HandConfig, start: np.ndarray, inputs: np.ndarray) -> float:
    """Seconds to replay one recorded trial in one rollout call (the model compiled before)."""
    m = compiled_model(obj, 0.0, hand)
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, start, EVERYTHING)
    state0 = np.empty((1, mujoco.mj_stateSize(m, PHYSICS)))
    mujoco.mj_getState(m, d, state0[0], PHYSICS)
    t0 = time.perf_counter()
    rollout.rollout([m], [d], state0, inputs[None], control_spec=CONTROL, skip_checks=True,
                    nstep=len(inputs), initial_warmstart=d.qacc_warmstart[None].copy())
    return time.perf_counter() - t0


def replay_seconds(job) -> tuple[float, int]:
    """Wall time of replaying recorded trials, one rollout call each, and their steps."""
    pairs, hand, sim = job
    recorded = [(o, r) for o, g in pairs if (r := recorded_inputs(o, g, hand, sim))]
    seconds = steps = 0
    for obj, (start, inputs) in recorded:
        seconds += replay_one(obj, hand, start, inputs)
        steps += len(inputs)
    return seconds, steps


def paired_seconds(job) -> tuple[float, float]:
    """Engine and replay seconds of the same trials, scene by scene (module docstring): the
    engine runs a scene's trials as a worker does (`run_chunk`), compiling the scene as a
    worker does once per scene; the replay steps what they stepped. Which of the two runs
    first alternates, so a drift of the machine's speed weighs on both alike."""
    pairs, hand, sim = job
    scenes: dict[str, list] = {}
    for obj, grasp in pairs:
        scenes.setdefault(obj.object_id, []).append((obj, grasp))
    engine = replay = 0.0
    for k, scene in enumerate(scenes.values()):
        recorded = [r for o, g in scene if (r := recorded_inputs(o, g, hand, sim))]
        tasks = [(i, o, g, 0.0) for i, (o, g) in enumerate(scene)]
        for part in ("engine", "replay") if k % 2 else ("replay", "engine"):
            if part == "engine":
                compiled_model.cache_clear()
                t0 = time.perf_counter()
                run_chunk(tasks, hand, sim)
                engine += time.perf_counter() - t0
            else:
                replay += sum(replay_one(scene[0][0], hand, *r) for r in recorded)
    return engine, replay


def planner_trials(params: str) -> tuple[HandConfig, SimulationConfig, list, list]:
    """The hand and trial settings of `params`, its training primitives, and the planner's
    top-K grasps of each as (object, grasp) pairs, objects in order."""
    hand = load_section(params, "hand", HandConfig)
    sim = load_section(params, "simulation", SimulationConfig)
    planner = load_section(params, "planner", PlannerConfig)
    objects = objects_from_table(sample_primitives(
        load_section(params, "prep_primitives", PrimitivesConfig)))
    pairs = [(o, g) for o in objects for g in plan_grasps(o, planner, TOP_K)]
    return hand, sim, objects, pairs


def trial_timestep(obj, hand: HandConfig) -> float:
    return float(compiled_model(obj, 0.0, hand).opt.timestep)


def timed(objs, grasps, sim, hand, workers) -> tuple[pd.DataFrame, float]:
    t0 = time.perf_counter()
    df = evaluate_trials(objs, grasps, None, sim, hand, workers=workers)
    return df, time.perf_counter() - t0


def speed_round(pairs: list, hand: HandConfig, sim: SimulationConfig, rate: float,
                both: list[float]) -> dict[str, float]:
    """One round: the paired timings, the trials on 1 and 2 workers, their replay on 1 and 2
    cores, and the 2-worker pool again with a 2-core replay after it, so that the engine and
    its bound are timed minutes apart at most; the figures of the round."""
    n = len(pairs)
    objs, grasps = [o for o, _ in pairs], np.array([g for _, g in pairs])
    halves = [(pairs[k::2], hand, sim) for k in range(2)]  # two trials a scene: whole scenes
    paired1 = paired_seconds((pairs, hand, sim))
    paired2 = list(map_in_processes(paired_seconds, halves, 2))
    one, t1 = timed(objs, grasps, sim, hand, 1)
    two, t2 = timed(objs, grasps, sim, hand, 2)
    assert one.equals(two), "1 and 2 workers disagree"
    steps = float(one.sim_time.mean()) / trial_timestep(objs[0], hand)
    bound = rate / steps  # trials/s one core could reach if it only stepped the physics
    shared = sum(both) / steps  # what two cores stepping at once could reach
    print(f"{n} trials, mean {steps:.0f} physics steps a trial: held bound {bound:.1f} trials/s "
          f"on 1 core, {2 * bound:.1f} on 2 (2 x the lone rate), {shared:.1f} on 2 (both cores "
          "stepping at once)")
    lone_s, replayed = replay_seconds((pairs, hand, sim))
    both_s = list(map_in_processes(replay_seconds, halves, 2))
    replay = n / lone_s
    replay2 = n / max(s for s, _ in both_s)
    _, t2b = timed(objs, grasps, sim, hand, 2)  # bracketed by the 2-core replays
    after = list(map_in_processes(replay_seconds, halves, 2))
    bracket = (max(s for s, _ in both_s) + max(s for s, _ in after)) / 2 / t2b
    pair1 = paired1[1] / paired1[0]
    pair2 = sum(r for _, r in paired2) / sum(e for e, _ in paired2)
    print(f"paired, scene by scene: the engine's trials run at {pair1:.0%} of their replay in "
          f"one process, {pair2:.0%} with two processes at once; bracketed: 2 workers "
          f"{n / t2b:.1f} trials/s = {bracket:.0%} of the mean of the 2-core replays just "
          "before and after")
    print(f"replay bound: the same {n} trials' {replayed:,} steps ({replayed / lone_s:,.0f} "
          f"steps/s) replayed in C: {replay:.1f} trials/s on 1 core, {replay2:.1f} on 2 (half "
          "each, both cores at once)")
    print(f"1 worker {n / t1:.1f} trials/s ({n / t1 / bound:.0%} of the held bound, "
          f"{n / t1 / replay:.0%} of the replay bound); 2 workers {n / t2:.1f} trials/s "
          f"({n / t2 / shared:.0%} of the held bound, {n / t2 / replay2:.0%} of the replay "
          f"bound on 2 cores; process start included); speed-up {t1 / t2:.2f}x; records "
          "identical")
    return {"one": n / t1, "two": n / t2, "replay1": replay, "replay2": replay2,
            "ratio1": n / t1 / replay, "ratio2": n / t2 / replay2, "speedup": t1 / t2,
            "paired1": pair1, "paired2": pair2, "bracket2": bracket}


def print_medians(rounds: list[dict[str, float]]) -> None:
    """Each figure's median over the rounds and its range: the VM's speed drifts by a fifth
    between minutes, so one round does not settle a ratio."""
    names = {"one": "1 worker, trials/s", "two": "2 workers, trials/s",
             "replay1": "replay bound, 1 core", "replay2": "replay bound, 2 cores",
             "ratio1": "1 worker / replay bound", "ratio2": "2 workers / replay bound",
             "speedup": "2 workers / 1 worker",
             "paired1": "paired: engine / replay, 1 process",
             "paired2": "paired: engine / replay, 2 processes at once",
             "bracket2": "bracketed: 2 workers / the 2-core replays around them"}
    print(f"\nover {len(rounds)} rounds, median (range):")
    for key, name in names.items():
        values = np.array([r[key] for r in rounds])
        fmt = "{:.0%}" if key.startswith(("ratio", "paired", "bracket")) else "{:.2f}"
        print(f"  {name}: {fmt.format(np.median(values))} ({fmt.format(values.min())} to "
              f"{fmt.format(values.max())})")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--params", default="params.yaml")
    ap.add_argument("--speed-trials", type=int, default=160)
    ap.add_argument("--random-trials", type=int, default=100)
    ap.add_argument("--rounds", type=int, default=1,
                    help="time the engine and the replay bound this many times, alternating")
    ap.add_argument("--speed-only", action="store_true",
                    help="stop after the rates: no full run, success tables or random poses")
    args = ap.parse_args()
    hand, sim, objects, pairs = planner_trials(args.params)
    planned = {o.object_id for o, _ in pairs}
    no_grasp = [o for o in objects if o.object_id not in planned]
    objs, grasps = [o for o, _ in pairs], np.array([g for _, g in pairs])

    rate = step_rate(objs[0], grasps[0], hand, sim)
    both = list(map_in_processes(_step_rate_job, [(objs[0], grasps[0], hand, sim)] * 2, 2))
    print(f"bare mj_step, object grasped: {rate:,.0f} steps/s/core alone; "
          f"{min(both):,.0f} and {max(both):,.0f} with both cores stepping at once")

    n = min(args.speed_trials, len(objs))
    pairs = list(zip(objs[:n], grasps[:n], strict=True))
    rounds = [speed_round(pairs, hand, sim, rate, both) for _ in range(args.rounds)]
    if args.rounds > 1:
        print_medians(rounds)
    if args.speed_only:
        return
    full, tf = timed(objs, grasps, sim, hand, 2)
    print(f"all {len(objs)} planner trials on 2 workers: {tf:.1f} s ({len(objs) / tf:.1f}/s); "
          f"3,000 trials extrapolated: {3000 / (len(objs) / tf):.0f} s")
    print(f"simulated time per trial: mean {full.sim_time.mean():.2f} s "
          f"(full length {sim.settle_time + sim.close_time + sim.lift_time + sim.hold_time:.2f})")

    full["rank"] = full.groupby("object_id").cumcount()
    print("\nplanner success in simulation (all top-K grasps), by shape and grasp type:")
    print(full.pivot_table(index="shape", columns="grasp_type", values="success",
                           aggfunc=["mean", "count"], margins=True).round(3).to_string())
    top = full[full["rank"] == 0]
    print("\ntop-1 grasp success by shape:")
    print(top.groupby("shape").success.agg(["mean", "count"]).round(3).to_string())
    print(f"total: top-1 {top.success.mean():.3f}, all top-K {full.success.mean():.3f}; "
          f"objects without any planner grasp: {len(no_grasp)} of {len(objects)}")
    print("failure reasons:", full[~full.success].reason.value_counts().to_dict())

    rng = np.random.default_rng(0)
    rand_objs = [objects[i] for i in rng.integers(len(objects), size=args.random_trials)]
    rand = np.array([make_grasp(rng.uniform([-0.12, -0.12, 0.02], [0.12, 0.12, 0.22]),
                                quat_canonical(rng.normal(size=4)), int(rng.integers(4)))
                     for _ in rand_objs])
    rdf = evaluate_trials(rand_objs, rand, None, sim, hand, workers=2)
    print(f"random poses near the object (sanity check of the judge): "
          f"{rdf.success.mean():.3f} success of {len(rdf)}; reasons "
          f"{rdf.reason.value_counts().to_dict()}")


if __name__ == "__main__":
    main()
