"""Success-rate tables with confidence intervals, as Markdown, CSV and metrics JSON.

Rates are reported with the trial count and a 95% Wilson score interval: with a few dozen
trials per cell the normal approximation is poor near 0% and 100%, Wilson's is not.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd

Z95 = 1.959963984540054


def wilson_interval(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """95% Wilson score interval of a binomial proportion (0, 1 when there are no trials)."""
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    denom = 1 + z**2 / trials
    centre = (p + z**2 / (2 * trials)) / denom
    half = z * np.sqrt(p * (1 - p) / trials + z**2 / (4 * trials**2)) / denom
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))


def rate_cells(records: pd.DataFrame, row: str, column: str, total_label: str = "Total",
               row_order: list[str] | None = None, column_order: list[str] | None = None,
               success: str = "success") -> pd.DataFrame:
    """Long table of (row, column, successes, trials, rate, ci_low, ci_high) incl. a total row;
    `success` names the boolean column counted (e.g. `disturb_success`: the second protocol)."""
    rows = row_order or sorted(records[row].unique())
    cols = column_order or sorted(records[column].unique())
    out = []
    for col in cols:
        sub = records[records[column] == col]
        for r in [*rows, total_label]:
            cell = sub if r == total_label else sub[sub[row] == r]
            k, n = int(cell[success].sum()), len(cell)
            lo, hi = wilson_interval(k, n)
            out.append({row: r, column: col, "successes": k, "trials": n,
                        "rate": k / n if n else float("nan"), "ci_low": lo, "ci_high": hi})
    return pd.DataFrame(out)


def _fmt(cell: pd.Series) -> str:
    if cell.trials == 0:
        return "–"
    return (f"{100 * cell.rate:.1f}% ({cell.successes}/{cell.trials}; "
            f"{100 * cell.ci_low:.1f}–{100 * cell.ci_high:.1f})")


def markdown_grid(cells: pd.DataFrame, row: str, column: str, rename: dict[str, str] | None = None
                  ) -> str:
    """A Markdown table: rows × columns of 'rate% (k/n; CI)'."""
    rename = rename or {}
    rows = list(dict.fromkeys(cells[row]))
    cols = list(dict.fromkeys(cells[column]))
    head = "| " + " | ".join([row, *(rename.get(c, c) for c in cols)]) + " |"
    lines = [head, "|" + "---|" * (len(cols) + 1)]
    for r in rows:
        vals = [_fmt(cells[(cells[row] == r) & (cells[column] == c)].iloc[0]) for c in cols]
        lines.append("| " + " | ".join([rename.get(r, r), *vals]) + " |")
    return "\n".join(lines)


PROTOCOLS = {"success": "lift and hold (firm)", "disturb_success": "lift, hold and 6 pushes"}


def paired_difference(records: pd.DataFrame, method: str, reference: str,
                      success: str = "success", pair: str | list[str] = "object_id",
                      cluster: str | None = None) -> dict[str, float]:
    """Success rate of `method` minus `reference` over the objects (or scenes: the `pair`
    columns) both were tried on, with a 95% interval of the mean per-pair difference.

    Both methods face the same objects at the same yaws, so their outcomes are paired: an
    object that no method holds costs both. The difference of two Wilson intervals ignores
    that and is about twice as wide. With `cluster` (a column of `pair`), pairs of one
    cluster (the yaws of one YCB object) are not taken as independent: the standard error is
    the cluster-robust one, from each cluster's summed deviations."""
    keys = [pair] if isinstance(pair, str) else list(pair)
    a, b = (records[records["method"] == m].set_index(keys)[success].astype(float)
            for m in (method, reference))
    if not (a.index.is_unique and b.index.is_unique):
        raise ValueError(f"paired_difference: more than one trial per {', '.join(keys)} and "
                         "method")
    d = (a - b.reindex(a.index)).dropna()
    n = len(d)
    if n < 2:
        return {"diff": float(d.mean()) if n else float("nan"), "low": float("nan"),
                "high": float("nan"), "pairs": n}
    mean = float(d.mean())
    if cluster is None:
        se = float(d.std(ddof=1)) / np.sqrt(n)
    else:
        sums = (d - mean).groupby(level=cluster).sum()
        g = len(sums)
        se = float(np.sqrt(g / max(g - 1, 1) * (sums**2).sum())) / n
    return {"diff": mean, "low": mean - Z95 * se, "high": mean + Z95 * se, "pairs": n}


def firmness(records: pd.DataFrame, column: str) -> pd.DataFrame:
    """Medians over the successful trials per value of `column`: how firmly they hold."""
    ok = records[records["success"]]
    table = ok.groupby(column)[["lift_height", "slip", "hold_slip", "final_speed",
                                "disturb_shift", "disturb_turn"]].median()
    return pd.DataFrame({
        "successes": ok.groupby(column).size(),
        "rise (cm)": 100 * table["lift_height"], "slip in lift (mm)": 1000 * table["slip"],
        "slip in hold (mm)": 1000 * table["hold_slip"],
        "end speed (mm/s)": 1000 * table["final_speed"],
        "push shift (mm)": 1000 * table["disturb_shift"],
        "push turn (deg)": table["disturb_turn"],
    }).round(1)


def reason_counts(records: pd.DataFrame, column: str) -> pd.DataFrame:
    """Failure reasons (and successes) counted per value of `column`."""
    outcome = records["reason"].where(~records["success"], "success")
    return pd.crosstab(outcome, records[column])


def rows_in_order(parts: list[pd.DataFrame],
                  key_of: Callable[[pd.DataFrame], tuple[np.ndarray, ...]]) -> pd.DataFrame:
    """The rows of `parts` as one table sorted by `key_of(rows)`, a tuple of integer keys,
    first key first (a stable sort, ties kept in their order); a `trial` column renumbered as
    one call simulating the whole table numbers its trials (graspwgan.reports.baselines)."""
    rows = pd.concat([p for p in parts if len(p)], ignore_index=True)
    order = np.lexsort(tuple(reversed(key_of(rows))))
    rows = rows.iloc[order].reset_index(drop=True)
    if "trial" in rows:
        rows["trial"] = np.arange(len(rows), dtype=rows["trial"].dtype)
    return rows
