"""Trials chunk by chunk vs in blocks stepped in C, and the physics alone, side by side.

The same planner trials (the default profile's training primitives, top 2 each) on one core, in
rounds that alternate three ways of running them, so the machine's drift hits all three alike:

- chunked: `mj_step` per chunk, Python checks after each (the engine before blocks);
- blocks: the engine now (`graspwgan.sim.blocks`);
- replay: the trials' recorded inputs stepped in one C call each, nothing else (the bound).

The records of chunked and blocks are compared, bit for bit.

    python benchmarks/bench_blocks.py [--trials 200] [--rounds 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from bench_simulation import planner_trials, replay_seconds

from graspwgan.core.params import HandConfig, SimulationConfig
from graspwgan.sim.trial import Trial, compiled_model


def run_all(pairs, hand: HandConfig, sim: SimulationConfig, batched: bool
            ) -> tuple[list, float]:
    """Every trial in this process, compiling each scene as the engine does; wall seconds."""
    compiled_model.cache_clear()
    t0 = time.perf_counter()
    out = []
    for obj, grasp in pairs:
        trial = Trial(compiled_model(obj, 0.0, hand), grasp, sim)
        trial.batched = batched
        out.append(trial.run())
    return out, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--params", default="params.yaml")
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    hand, sim, _, pairs = planner_trials(args.params)
    pairs = pairs[:args.trials]
    times: dict[str, list[float]] = {"chunked": [], "blocks": [], "replay": []}
    for r in range(args.rounds):
        chunked, tc = run_all(pairs, hand, sim, batched=False)
        blocks, tb = run_all(pairs, hand, sim, batched=True)
        assert chunked == blocks, "blocks changed a record"
        replay, steps = replay_seconds((pairs, hand, sim))
        for k, v in (("chunked", tc), ("blocks", tb), ("replay", replay)):
            times[k].append(v)
        print(f"round {r + 1}: chunked {len(pairs) / tc:.1f} trials/s, blocks "
              f"{len(pairs) / tb:.1f}, replay {len(pairs) / replay:.1f} ({steps / replay:,.0f} "
              "steps/s)")
    med = {k: statistics.median(v) for k, v in times.items()}
    n = len(pairs)
    print(f"{n} trials, medians of {args.rounds} rounds, 1 core: chunked {n / med['chunked']:.1f} "
          f"trials/s ({med['replay'] / med['chunked']:.0%} of the replay bound), blocks "
          f"{n / med['blocks']:.1f} ({med['replay'] / med['blocks']:.0%}), replay bound "
          f"{n / med['replay']:.1f}; blocks / chunked {med['chunked'] / med['blocks']:.2f}x; "
          "records identical")
    ratios = np.array(times["chunked"]) / np.array(times["blocks"])
    print(f"blocks / chunked per round: {', '.join(f'{x:.2f}x' for x in ratios)}")


if __name__ == "__main__":
    main()
