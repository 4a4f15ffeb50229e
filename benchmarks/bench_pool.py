"""Trial workers kept for a stage and started light: the commit before and this one, alternated.

    python benchmarks/bench_pool.py --before WORKTREE/lib [--calls 200,50,12,3] [--rounds 2]

Each run is a child process that does what a stage does: its main module imports what
`stages.evaluate_primitives` imports (torch and most of the library), then it runs the calls'
planner trials one `evaluate_trials` call after another inside one `trial_engine` block, as
`label_primitives` does in its rounds (200, then the objects still short of labels, ...). The
earlier engine spawned fresh workers for every call and each worker reran the main module; the
records of both must be identical. `--before` is the `lib` folder of a checkout of the earlier
commit (`git worktree add`), put first on PYTHONPATH for its runs.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # `stages` is imported from the checkout, not installed
# What a stage's module imports at its top (spawn's default reran this in every worker).
importlib.import_module("stages.evaluate_primitives")

from bench_simulation import planner_trials  # noqa: E402 - benchmarks/ is the script's path

from graspwgan.core.params import EngineConfig  # noqa: E402
from graspwgan.sim.engine import evaluate_trials, trial_engine  # noqa: E402


def child(params: str, calls: list[int], workers: int, out: str) -> None:
    """Run the calls in one block; print their seconds as JSON; keep the records in `out`."""
    hand, sim, _, pairs = planner_trials(params)
    seconds, frames, start = [], [], 0
    begin = time.perf_counter()
    with trial_engine(EngineConfig()):
        for n in calls:
            objs = [o for o, _ in pairs[start:start + n]]
            grasps = np.stack([g for _, g in pairs[start:start + n]])
            t = time.perf_counter()
            frames.append(evaluate_trials(objs, grasps, None, sim, hand, workers=workers))
            seconds.append(time.perf_counter() - t)
            start += n
    total = time.perf_counter() - begin  # with the workers' shutdown at the block's end
    pd.concat(frames, ignore_index=True).to_parquet(out)
    print(json.dumps({"calls": seconds, "total": total}))


def run(lib: str | None, args, out: Path) -> dict:
    """One child run with `lib` first on PYTHONPATH (None: this checkout); its timings."""
    env = dict(os.environ)
    if lib:
        env["PYTHONPATH"] = os.pathsep.join([lib, env.get("PYTHONPATH", "")])
    cmd = [sys.executable, __file__, "--child", "--params", args.params, "--calls", args.calls,
           "--workers", str(args.workers), "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--params", default="params.yaml")
    ap.add_argument("--calls", default="200,50,12,3", help="trials per consecutive call")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--before", help="lib folder of the earlier commit")
    ap.add_argument("--child", action="store_true")
    ap.add_argument("--out")
    args = ap.parse_args()
    calls = [int(n) for n in args.calls.split(",")]
    if args.child:
        child(args.params, calls, args.workers, args.out)
        return
    if not args.before:
        ap.error("--before: the lib folder of the earlier commit is needed for the comparison")
    print(f"calls of {calls} trials on {args.workers} workers, inside one trial_engine block")
    with tempfile.TemporaryDirectory() as tmp:
        outs = {v: Path(tmp) / f"{v}.parquet" for v in ("before", "this")}
        for k in range(args.rounds):
            for version, lib in (("before", args.before), ("this", None)):
                r = run(lib, args, outs[version])
                per_call = ", ".join(f"{s:.1f}" for s in r["calls"])
                print(f"round {k + 1} {version:>6}: {r['total']:6.1f} s "
                      f"({sum(calls) / r['total']:.1f} trials/s); per call {per_call} s")
            same = pd.read_parquet(outs["before"]).equals(pd.read_parquet(outs["this"]))
            print(f"round {k + 1}: records {'identical' if same else 'DIFFER'}")


if __name__ == "__main__":
    main()
