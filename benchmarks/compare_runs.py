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

from graspwgan.reports.tables import paired_difference

PRIMITIVE_METRICS = {"lift and hold": "success", "with the pushes": "pushes"}
YCB_METRICS = {"best of k": "best_of_k", "best of k, pushes": "best_of_k_pushed"}


def primitive_records(folder: Path) -> pd.DataFrame:
    """Table 1's trial records of one run, with protocol 2's outcome as a column."""
    records = pd.read_parquet(folder / "primitives_trials.parquet")
    return records.assign(pushes=records["success"] & records["disturb_success"].fillna(False)
                          .astype(bool))


def paired_rows(a: pd.DataFrame, b: pd.DataFrame, metrics: dict[str, str], pair: list[str],
                cluster: str | None, names: tuple[str, str]) -> list[dict[str, object]]:
    """One row per method both runs tried and metric: both rates and B − A, paired."""
    rows = []
    for method in [m for m in a["method"].unique() if m in set(b["method"])]:
        both = pd.concat([a[a["method"] == method].assign(method="a"),
                          b[b["method"] == method].assign(method="b")])
        for label, column in metrics.items():
            d = paired_difference(both, "b", "a", success=column, pair=pair, cluster=cluster)
            rows.append({"method": method, "metric": label,
                         names[0]: f"{100 * a.loc[a.method == method, column].mean():.1f}%",
                         names[1]: f"{100 * b.loc[b.method == method, column].mean():.1f}%",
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
    sections = [("Table 1 (objects paired)",
                 paired_rows(primitive_records(args.a), primitive_records(args.b),
                             PRIMITIVE_METRICS, ["object_id"], None, names))]
    if (args.a / "ycb_scenes.parquet").exists() and (args.b / "ycb_scenes.parquet").exists():
        ycb = [pd.read_parquet(folder / "ycb_scenes.parquet") for folder in (args.a, args.b)]
        sections.append(("YCB (scenes paired, clustered by object)",
                         paired_rows(*ycb, YCB_METRICS, ["object_id", "scene"], "object_id",
                                     names)))
    for title, rows in sections:
        print(f"\n## {title}\n\n{pd.DataFrame(rows).to_markdown(index=False)}")


if __name__ == "__main__":
    main()
