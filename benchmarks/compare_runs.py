"""Two runs of the pipeline on the same test objects, paired: did a change help each method?

Every evaluation draws its test objects, yaws and YCB scenes from its own seed, so two runs
that differ in something upstream (a training param, a branch) face the same trials. Their
records pair per object (Table 1) and per scene (YCB), which gives intervals about half as
wide as the difference of two Wilson intervals (`graspwgan.reports.tables.paired_difference`):

    cp -r data/evaluation /tmp/run_a    # after `dvc repro` of one run; likewise the other
    python benchmarks/compare_runs.py /tmp/run_a /tmp/run_b [--names a b]

Prints, per method, each run's success and B minus A in points with its 95% interval: Table 1
under both protocols (lift and hold; with the six pushes) and YCB best of k (scenes paired,
the yaws of one object clustered).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from graspwgan.reports.tables import PROTOCOLS, paired_difference
from graspwgan.reports.ycb import PAIRED_METRICS


def paired_rows(a: pd.DataFrame, b: pd.DataFrame, metrics: list[str], pair: list[str],
                cluster: str | None, names: tuple[str, str]) -> list[dict[str, object]]:
    """One row per method both runs tried and metric: both rates and B − A, paired."""
    rows = []
    for method in [m for m in a["method"].unique() if m in set(b["method"])]:
        runs = a[a["method"] == method], b[b["method"] == method]
        both = pd.concat([runs[0].assign(method="a"), runs[1].assign(method="b")])
        for column in metrics:
            d = paired_difference(both, "b", "a", success=column, pair=pair, cluster=cluster)
            rows.append({"method": method, "metric": PROTOCOLS.get(column, column),
                         names[0]: f"{100 * runs[0][column].mean():.1f}%",
                         names[1]: f"{100 * runs[1][column].mean():.1f}%",
                         f"{names[1]} − {names[0]} (points, 95%)":
                             f"{100 * d['diff']:+.1f} ({100 * d['low']:+.1f} to "
                             f"{100 * d['high']:+.1f}), {d['pairs']} pairs"})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("a", type=Path, help="run A's data/evaluation folder")
    parser.add_argument("b", type=Path, help="run B's data/evaluation folder")
    parser.add_argument("--names", nargs=2, default=("A", "B"), help="the runs' names")
    args = parser.parse_args()
    names = tuple(args.names)
    table1 = [pd.read_parquet(folder / "primitives_trials.parquet") for folder in (args.a, args.b)]
    sections = [("Table 1 (objects paired)",
                 paired_rows(*table1, list(PROTOCOLS), ["object_id"], None, names))]
    if (args.a / "ycb_scenes.parquet").exists() and (args.b / "ycb_scenes.parquet").exists():
        ycb = [pd.read_parquet(folder / "ycb_scenes.parquet") for folder in (args.a, args.b)]
        sections.append(("YCB (scenes paired, clustered by object)",
                         paired_rows(*ycb, list(PAIRED_METRICS), ["object_id", "scene"],
                                     "object_id", names)))
    for title, rows in sections:
        print(f"\n## {title}\n\n{pd.DataFrame(rows).to_markdown(index=False)}")


if __name__ == "__main__":
    main()
