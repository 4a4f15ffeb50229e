"""Where a 2-worker trial pool's speed-up goes: the dispatcher's CPU, the workers' busy share,
and what one trial costs in CPU with both cores stepping.

    python benchmarks/bench_worker_cpu.py [--trials 300] [--rounds 3] [--params params.yaml]

The planner's trials of the training primitives (as bench_simulation's speed rounds), run on
1 worker (in this process) and on 2 (a pool), alternating. For each run: the wall time; the
dispatching process's own CPU time; the workers' CPU time (getrusage of the waited-for
children); the workers' busy share, CPU ÷ (2 × wall); and their CPU per trial against the
1-worker run's. Speed-up = busy share × 2 ÷ (CPU per trial ratio), so a pool whose workers are
busy all the time and whose dispatcher costs nothing can still fall short of 2× when a trial
costs more CPU with both cores stepping at once (shared cache, memory and clock). The records
of every run must be identical.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

import numpy as np
from bench_simulation import planner_trials

from graspwgan.sim.engine import evaluate_trials


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(objs: list, grasps: np.ndarray, sim, hand, workers: int) -> tuple[dict, object]:
    """One timed run: wall, the dispatcher's and the workers' CPU seconds, and its records."""
    cpu0, kids0, t0 = time.process_time(), children_cpu(), time.perf_counter()
    records = evaluate_trials(objs, grasps, None, sim, hand, workers=workers, progress=False)
    wall = time.perf_counter() - t0
    own, kids = time.process_time() - cpu0, children_cpu() - kids0
    work = own if workers == 1 else kids  # one worker runs in this process
    return {"wall": wall, "dispatch": 0.0 if workers == 1 else own, "work": work}, records


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--params", default="params.yaml")
    args = parser.parse_args()
    hand, sim, _, pairs = planner_trials(args.params)
    pairs = pairs[:args.trials]
    objs, grasps = [o for o, _ in pairs], np.array([g for _, g in pairs])
    rows: list[dict] = []
    first = None
    for r in range(args.rounds):
        one, rec1 = run(objs, grasps, sim, hand, 1)
        two, rec2 = run(objs, grasps, sim, hand, 2)
        first = rec1 if first is None else first
        assert rec1.equals(rec2) and rec1.equals(first), "the runs' records differ"
        row = {"speedup": one["wall"] / two["wall"], "busy": two["work"] / (2 * two["wall"]),
               "dispatch": two["dispatch"] / two["wall"], "cost": two["work"] / one["work"],
               "rate1": len(pairs) / one["wall"], "rate2": len(pairs) / two["wall"]}
        rows.append(row)
        print(f"round {r + 1}: 1 worker {row['rate1']:.1f} trials/s, 2 workers "
              f"{row['rate2']:.1f} ({row['speedup']:.2f}x); 2 workers busy {row['busy']:.1%} "
              f"of the wall, dispatcher {row['dispatch']:.1%} of a core; CPU per trial on 2 "
              f"workers {row['cost']:.3f}x that of 1")
    med = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
    print(f"median of {len(rows)} rounds, {len(pairs)} trials each (records identical): "
          f"speed-up {med['speedup']:.2f}x; workers busy {med['busy']:.1%}; dispatcher "
          f"{med['dispatch']:.1%}; CPU per trial {med['cost']:.3f}x; "
          f"2 x busy / cost = {2 * med['busy'] / med['cost']:.2f}x")


if __name__ == "__main__":
    main()
