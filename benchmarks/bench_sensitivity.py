"""How much Table 1 depends on the physics: its three methods across friction x mass.

Reruns the planner, the planner on a fitted superquadric and the GAN (models/primitives) on a
seeded subset of test primitives (drawn like the pipeline's test split, seeded yaws, the
stage's own code) for hand friction {0.7, 1.0} x object mass {x1, x2}, with the params judge,
and reports both protocols with 95% intervals and whether the methods' order holds in every
cell. The same grasps are simulated in every cell (they do not depend on mass or friction), so
the cells differ only by the physics. Writes reports/sensitivity.md and
reports/metrics/sensitivity.json. Needs a trained model (`make repro`).

    python benchmarks/bench_sensitivity.py [--objects 150] [--workers 2]
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import pandas as pd
import typer
from bench_evaluate import seeded_test_primitives  # benchmarks/ is the script's path

from graspwgan.core.params import Params
from graspwgan.gan.sampling import load_generator
from graspwgan.reports.table1 import (
    METHOD_NAMES,
    gan_grasps,
    method_grasps,
)
from graspwgan.reports.tables import PROTOCOLS, rate_cells
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.sim.engine import simulate_table

REPO = Path(__file__).resolve().parents[1]
FRICTIONS = (0.7, 1.0)
MASS_FACTORS = (1.0, 2.0)
GRID_METHODS = ["baseline", "baseline_fitting", "gan"]  # the three methods the grid reruns


def cell_rates(records: pd.DataFrame) -> pd.DataFrame:
    """Total success per method and protocol, with counts and Wilson intervals."""
    records = records.assign(all="total")
    return pd.concat([rate_cells(records, "all", "method", column_order=GRID_METHODS,
                                 success=col).assign(protocol=col)
                      for col in PROTOCOLS], ignore_index=True).query("all == 'Total'")


def run_grid(params: Params, objects: list, trials: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for friction in FRICTIONS:
        for factor in MASS_FACTORS:
            hand = dataclasses.replace(params.hand, friction=friction)
            heavy = [dataclasses.replace(o, mass=o.mass * factor) for o in objects]
            start = time.perf_counter()
            rec = simulate_table(trials, heavy, params.simulation, hand)
            seconds = time.perf_counter() - start
            cells = cell_rates(rec).assign(friction=friction, mass_factor=factor)
            rows.append(cells)
            print(f"friction {friction}, mass x{factor}: {len(rec)} trials in {seconds:.0f} s")
    return pd.concat(rows, ignore_index=True)


def ordering(grid: pd.DataFrame, protocol: str) -> tuple[list[list[str]], bool]:
    """The methods sorted by success in each grid cell; whether every cell agrees."""
    orders = []
    for _, cell in grid[grid.protocol == protocol].groupby(["friction", "mass_factor"]):
        orders.append(list(cell.sort_values("rate", ascending=False)["method"]))
    return orders, all(o == orders[0] for o in orders)


def report(grid: pd.DataFrame, n_objects: int) -> str:
    lines = ["# Sensitivity of Table 1 to friction and mass", "",
             f"{n_objects} seeded test primitives, one grasp per method per object (the same "
             "grasps in every cell), the params judge. Cells: success (successes/trials; 95% "
             "Wilson interval). Command: `python benchmarks/bench_sensitivity.py`.", ""]
    for protocol, title in PROTOCOLS.items():
        lines += [f"## Protocol: {title}", "",
                  "| hand friction | mass | " + " | ".join(METHOD_NAMES[m] for m in GRID_METHODS)
                  + " |", "|---" * (len(GRID_METHODS) + 2) + "|"]
        mine = grid[grid.protocol == protocol]
        for (friction, factor), cell in mine.groupby(["friction", "mass_factor"]):
            by = cell.set_index("method")
            vals = [f"{100 * by.loc[m, 'rate']:.1f}% ({by.loc[m, 'successes']}/"
                    f"{by.loc[m, 'trials']}; {100 * by.loc[m, 'ci_low']:.0f}–"
                    f"{100 * by.loc[m, 'ci_high']:.0f})" for m in GRID_METHODS]
            lines.append(f"| {friction} | ×{factor:g} | " + " | ".join(vals) + " |")
        orders, holds = ordering(grid, protocol)
        lines += ["", "Method order (best first) in each cell: "
                  + "; ".join(" > ".join(METHOD_NAMES[m] for m in o) for o in orders)
                  + f". **The order {'holds' if holds else 'does not hold'}** across the "
                  "grid (point estimates; see the intervals for how close they are).", ""]
    return "\n".join(lines)


def main(objects: int = 150, workers: int = 2,
         out: Path = REPO / "reports" / "sensitivity.md") -> None:
    params = Params.load(REPO / "params.yaml")
    params = dataclasses.replace(
        params, simulation=dataclasses.replace(params.simulation, workers=workers))
    test = seeded_test_primitives(params, objects)
    cfg = params.evaluate_primitives
    yaws = object_yaws(len(test), cfg.seed)
    images = render_at_yaws(test, yaws, params.camera)
    generator, _ = load_generator(REPO / "models" / "primitives", sampling=params.sampling)
    gan = gan_grasps(generator, images, 1, cfg.seed)[:, 0]
    trials = method_grasps(test, yaws, images, {"gan": gan}, params.camera, params.fitting,
                           params.planner, progress=False)
    grid = run_grid(params, test, trials)
    out.write_text(report(grid, len(test)) + "\n")
    metrics = {f"friction_{f}_mass_x{m:g}": {
        p: {r.method: round(float(r.rate), 4) for r in cell.itertuples()}
        for p, cell in grid[(grid.friction == f) & (grid.mass_factor == m)].groupby("protocol")}
        for f in FRICTIONS for m in MASS_FACTORS}
    for protocol in PROTOCOLS:
        metrics[f"order_holds_{protocol}"] = ordering(grid, protocol)[1]
    json_path = out.parent / "metrics" / "sensitivity.json"
    json_path.write_text(json.dumps(metrics, indent=2) + "\n")
    print(f"sensitivity: {len(test)} objects x {len(FRICTIONS) * len(MASS_FACTORS)} physics "
          f"cells → {out}")


if __name__ == "__main__":
    typer.run(main)
