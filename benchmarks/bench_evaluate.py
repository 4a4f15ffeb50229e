"""Table 1 on fresh test objects, and the wall time of evaluate_primitives.

Runs the stage's library call (planner, planner on the fitted shape, GAN, the critic's pick
of the GAN's samples and the success ranker's; both judge protocols) on `--objects` test
primitives (a third of each shape, drawn like the pipeline's test split, at seeded yaws) with
the trained networks in models/primitives and models/success (the hold head at the params'
`sampling.hold_weight`, or `--hold-weight`), and writes the whole Table 1 report for them
(`--out`). Needs trained models (`dvc repro`). The success-coverage study is left out: it is
90 objects at any size.

    python benchmarks/bench_evaluate.py [--objects 3000] [--workers 2] [--out FILE] \
        [--hold-weight W]
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.params import Params
from graspwgan.gan.holding import attach_hold_head
from graspwgan.gan.sampling import load_critic, load_generator
from graspwgan.objects.primitives import objects_from_table, sample_primitives
from graspwgan.reports.table1 import (
    METHOD_NAMES,
    against_baseline,
    evaluate_primitives,
    table1_markdown,
)

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"
SUCCESS = Path("models/success/primitives.pt")
HOLD = Path("models/success/hold.pt")


def seeded_test_primitives(params: Params, n: int) -> list:
    """`n` test primitives (a third of each shape) drawn like the pipeline's test split; the
    other benchmarks on primitives use the same draw."""
    prim = dataclasses.replace(params.prep_primitives, n_train=1, n_test_per_shape=n // 3)
    table = sample_primitives(prim)
    return objects_from_table(table[table.split == "test"])


def main(objects: int = 3000, workers: int = 2, out: Path | None = None,
         hold_weight: float | None = None) -> None:
    params = Params.load(PARAMS)
    test = seeded_test_primitives(params, objects)
    params = dataclasses.replace(
        params, simulation=dataclasses.replace(params.simulation, workers=workers),
        evaluate_primitives=dataclasses.replace(params.evaluate_primitives, coverage_objects=0))
    weight = params.sampling.hold_weight if hold_weight is None else hold_weight
    generator = attach_hold_head(load_generator("models/primitives", sampling=params.sampling)[0],
                                 HOLD, weight)
    start = time.perf_counter()
    records, div = evaluate_primitives(test, generator, params, progress=False,
                                       critic=load_critic("models/primitives"),
                                       success=load_ranker(SUCCESS))
    total = time.perf_counter() - start
    print(f"evaluate_primitives: {len(test)} objects x {records['method'].nunique()} methods = "
          f"{len(records)} trials on {workers} workers in {total:.0f} s "
          f"({len(records) / total:.1f} trials/s overall)")
    for method, per in against_baseline(records).items():
        print(f"{METHOD_NAMES[method]} - Baseline, paired: " + "; ".join(
            f"{col} {100 * d['diff']:+.1f} points ({100 * d['low']:+.1f} to "
            f"{100 * d['high']:+.1f})" for col, d in per.items()))
    report = table1_markdown(records, div)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(report.replace("# Table 1 — grasp success on primitives",
                                      f"# Table 1 on {len(test)} fresh test primitives", 1)
                       + f"\nMade by `python benchmarks/bench_evaluate.py --objects {objects}"
                       f"{'' if hold_weight is None else f' --hold-weight {hold_weight:g}'}` "
                       f"in {total:.0f} s on {workers} workers.\n")
        print(f"report: {out}")
    else:
        print(report)


if __name__ == "__main__":
    typer.run(main)
