"""Evaluation figures from the trial records: success against object width per method (both
protocols, with 95% Wilson intervals), failure reasons per method, and the grasp-type
confusion between the planner's top grasp (the label recipe) and the GAN's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from graspwgan.core.grasp import GRASP_TYPES
from graspwgan.plots.canvas import pyplot, save_figure
from graspwgan.reports.tables import PROTOCOLS, wilson_interval
from graspwgan.sim.trial import REASONS
from graspwgan.sim.worker import NO_GRASP

FAILURE_COLOURS = ("tab:orange", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray",
                   "tab:olive", "tab:cyan", "tab:blue")
# One colour per outcome in every figure: firm in green, pushed out pale green, then REASONS.
OUTCOME_COLOURS = {"success": "tab:green", "pushed out": "#a6d96a",
                   **dict(zip(REASONS, FAILURE_COLOURS, strict=True))}


def object_width(objects: pd.DataFrame) -> pd.Series:
    """The smaller horizontal side of each object (m), by object id: what the hand spans."""
    return objects.set_index("object_id")[["size_x", "size_y"]].min(axis=1)


def _bins(width: pd.Series, n_bins: int) -> np.ndarray:
    edges = np.unique(np.quantile(width, np.linspace(0, 1, n_bins + 1)))
    return edges if len(edges) > 2 else np.array([width.min(), width.max() + 1e-9])


def success_by_width(records: pd.DataFrame, objects: pd.DataFrame, names: dict[str, str],
                     path: str | Path, title: str, n_bins: int = 5) -> Path:
    """Success rate per object-width bin (equal counts), one line per method, with 95% Wilson
    intervals; a panel per protocol."""
    widths = object_width(objects)
    df = records.assign(width=records["object_id"].map(widths))
    edges = _bins(df["width"], n_bins)
    df["bin"] = np.clip(np.searchsorted(edges, df["width"], side="right") - 1, 0, len(edges) - 2)
    centres = 100 * (edges[:-1] + edges[1:]) / 2
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, (column, label) in zip(axes, PROTOCOLS.items(), strict=True):
        for k, method in enumerate(m for m in names if m in set(df["method"])):
            rows = df[df["method"] == method]
            counts = rows.groupby("bin")[column].agg(["sum", "count"]).reindex(
                range(len(centres)), fill_value=0)
            rate = counts["sum"] / counts["count"].where(counts["count"] > 0)
            ci = np.array([wilson_interval(int(s), int(n)) for s, n in counts.to_numpy()])
            x = centres + (k - 1) * 0.15  # side by side, so the intervals do not hide each other
            # at a rate of 0 or 1 the interval's end differs from it by rounding only
            yerr = np.clip([100 * (rate - ci[:, 0]), 100 * (ci[:, 1] - rate)], 0, None)
            ax.errorbar(x, 100 * rate, yerr=yerr, marker="o", ms=4, capsize=3, lw=1.2,
                        label=names[method])
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("object width, smaller horizontal side (cm)", fontsize=8)
        ax.set_ylim(-2, 102)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("success (%), 95% CI", fontsize=8)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{title}: success against object width ({len(df)} trials, "
                 f"{len(edges) - 1} bins of equal count)", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def reason_table(records: pd.DataFrame, names: dict[str, str]) -> pd.DataFrame:
    """Trials per (method, outcome): `success`, each failure reason, and `pushed out` for a
    firm grasp that fails the pushes."""
    outcome = records["reason"].fillna("success").astype(str)
    outcome = outcome.where(~(records["success"] & ~records["disturb_success"]), "pushed out")
    table = pd.crosstab(records["method"], outcome)
    order = ["success", "pushed out", *sorted(set(table.columns) - {"success", "pushed out"})]
    table = table.reindex(columns=[c for c in order if c in table.columns])
    return table.reindex([m for m in names if m in table.index])


def failure_reasons(records: pd.DataFrame, names: dict[str, str], path: str | Path,
                    title: str) -> Path:
    """Stacked horizontal bars: each method's trials split by outcome."""
    table = reason_table(records, names)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 0.6 * len(table) + 1.6))
    left = np.zeros(len(table))
    for outcome in table.columns:
        values = table[outcome].to_numpy()
        colour = OUTCOME_COLOURS.get(outcome, "black")
        ax.barh([names[m] for m in table.index], values, left=left, color=colour, label=outcome)
        left += values
    ax.invert_yaxis()
    ax.set_xlabel("trials", fontsize=8)
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.25 - 0.05))
    ax.set_title(f"{title}: outcome of every trial", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def type_confusion(records: pd.DataFrame, path: str | Path, label_method: str = "baseline",
                   generated_method: str = "gan", title: str = "Table 1") -> Path:
    """Counts of (the planner's top grasp type, the GAN's grasp type) over the test objects:
    the planner's top grasp is what the labels are made of, so the diagonal is the GAN doing
    what it was taught and the off-diagonal is where it picks another type."""
    by = records.pivot_table(index="object_id", columns="method", values="grasp_type",
                             aggfunc="first")
    pairs = by[[label_method, generated_method]].dropna()
    labels = [*GRASP_TYPES, NO_GRASP]
    matrix = pd.crosstab(pairs[label_method], pairs[generated_method]).reindex(
        index=labels, columns=labels, fill_value=0)
    shown = [*GRASP_TYPES] + ([NO_GRASP] if matrix.loc[NO_GRASP].sum()
                              + matrix[NO_GRASP].sum() > 0 else [])
    matrix = matrix.loc[shown, shown]  # every type, so an unused one shows as an empty line
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(1.3 * len(matrix.columns) + 2.5, 1.0 * len(matrix) + 1.8))
    ax.imshow(matrix.to_numpy(), cmap="Blues")
    for (i, j), v in np.ndenumerate(matrix.to_numpy()):
        ax.text(j, i, str(v), ha="center", va="center", fontsize=9,
                color="white" if v > matrix.to_numpy().max() / 2 else "black")
    ax.set_xticks(range(len(matrix.columns)), [c.replace("_", "\n") for c in matrix.columns],
                  fontsize=7)
    ax.set_yticks(range(len(matrix.index)), [r.replace("_", " ") for r in matrix.index],
                  fontsize=7)
    ax.set_xlabel(f"{generated_method} grasp type", fontsize=8)
    ax.set_ylabel(f"{label_method} (label recipe) grasp type", fontsize=8)
    ax.set_title(f"{title}: grasp type per test object ({len(pairs)} objects)", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
