"""The evaluations' trials that no trained generator changes, made while the GAN trains.

Table 1's Baseline and Baseline with fitting, the coverage study's reference sets (every planner
candidate of the coverage subset, simulated) and the YCB report's sample-and-rank and fitted
planner (graspwgan.reports.ycb_baselines) depend on the test objects, their seeded yaws and the
baselines' settings alone. Stages baselines_primitives and baselines_ycb simulate them, so
that on 2 cores they run beside the training instead of after it (`graspwgan repro`);
evaluate_primitives and evaluate_ycb then simulate the GAN's grasps only and join the two in
the order one call would have made, with the same `trial` numbers: the records are those of
simulating everything at once, since every trial is a pure function of its object, grasp, yaw
and settings (graspwgan.sim.engine).

Nothing here imports a network of the GAN, so changing the GAN's code reruns neither stage.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from graspwgan.baselines.fitted_planner import fitted_plans
from graspwgan.baselines.planner import candidate_grasps
from graspwgan.core.atomic import atomic_dir
from graspwgan.core.errors import InputFileError
from graspwgan.core.grasp import GRASP_DIM, rotate_grasps_about_z
from graspwgan.core.params import CameraConfig, FitConfig, Params
from graspwgan.core.pool import map_in_processes
from graspwgan.core.progress import track
from graspwgan.scene.depth import object_yaws, render_at_yaws
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import simulate_table

PRIMITIVE_BASELINES = ("baseline", "baseline_fitting")
TRIALS, REFERENCES = "trials.parquet", "references.parquet"


@dataclass(frozen=True)
class PrimitiveBaselines:
    """Table 1's baseline trials and the coverage subset's simulated reference sets."""

    trials: pd.DataFrame      # a baseline and a baseline_fitting row per test object, simulated
    references: pd.DataFrame  # every planner candidate of the coverage subset, simulated
    source: str = "the baselines simulated here"  # the folder they were read from, for errors


def planner_top_grasp(obj: PrimitiveObject, planner_cfg) -> np.ndarray:
    """The planner's best grasp of `obj` at rest with yaw 0; NaN when it has none (e.g. a
    fitted shape wider than the hand opens), which the simulator records as `invalid_grasp`."""
    candidates = candidate_grasps(obj, planner_cfg)
    return candidates[0].grasp if candidates else np.full(GRASP_DIM, np.nan)


def fitted_grasp(depth: np.ndarray, obj: PrimitiveObject, cam: CameraConfig, fit_cfg: FitConfig,
                 planner_cfg) -> tuple[np.ndarray, str]:
    """Planner grasp on the superquadric fitted to `depth`, in the world; and the fitted shape.

    No fit or no plan yields a NaN grasp, which the simulator records as `invalid_grasp`.
    """
    grasps, shape = fitted_plans(depth, obj.object_id, obj.mass, obj.friction, cam, fit_cfg,
                                 planner_cfg, 1)
    return (grasps[0] if len(grasps) else np.full(GRASP_DIM, np.nan)), shape


def plan_and_fit(job: tuple) -> tuple[np.ndarray, np.ndarray, str]:
    """(planner's grasp turned by the object's yaw, planner's grasp on the fitted superquadric,
    fitted shape) of one (object, yaw, depth image, camera, fitting, planner) job: module level
    so that worker processes can run it."""
    obj, yaw, depth, cam, fit_cfg, planner_cfg = job
    base = rotate_grasps_about_z(planner_top_grasp(obj, planner_cfg), float(yaw))[0]
    fit, fitted_shape = fitted_grasp(depth, obj, cam, fit_cfg, planner_cfg)
    return base, fit, fitted_shape


def baseline_rows(objects: Sequence[PrimitiveObject], yaws: np.ndarray, images: np.ndarray,
                  cam: CameraConfig, fit_cfg: FitConfig, planner_cfg, progress: bool = True,
                  workers: int = 1) -> pd.DataFrame:
    """A baseline and a baseline_fitting row per object: the grasp to simulate and the shape it
    was planned on. Planning and fitting run on `workers` processes (each object's result
    depends on that object alone: the same rows for any count)."""
    jobs = [(o, y, d, cam, fit_cfg, planner_cfg)
            for o, y, d in zip(objects, yaws, images, strict=True)]
    plans = map_in_processes(plan_and_fit, jobs, workers)
    rows = []
    each = zip(objects, yaws, plans, strict=True)
    for obj, yaw, (base, fit, fitted_shape) in track(each, "plan + fit", total=len(objects),
                                                     enabled=progress):
        for method, grasp, shape_est in (("baseline", base, obj.shape),
                                         ("baseline_fitting", fit, fitted_shape)):
            rows.append({"object_id": obj.object_id, "shape": obj.shape, "yaw": float(yaw),
                         "method": method, "grasp": grasp, "estimated_shape": shape_est})
    return pd.DataFrame(rows, columns=["object_id", "shape", "yaw", "method", "grasp",
                                       "estimated_shape"])


def coverage_subset(n_objects: int, n: int) -> np.ndarray:
    """`n` test objects spread evenly over the split (which is ordered by shape)."""
    return np.unique(np.linspace(0, n_objects - 1, min(n, n_objects)).round().astype(int))


def reference_grasps(obj: PrimitiveObject, yaw: float, planner_cfg) -> np.ndarray:
    """Every planner candidate of `obj` turned by `yaw`, (R, 11): its reference set."""
    grasps = [c.grasp for c in candidate_grasps(obj, planner_cfg)]
    if not grasps:
        return np.zeros((0, GRASP_DIM))
    return rotate_grasps_about_z(np.stack(grasps), yaw)


def reference_rows(objects: Sequence[PrimitiveObject], yaws: np.ndarray, params: Params
                   ) -> pd.DataFrame:
    """A row per reference grasp of the coverage subset, in the subset's order."""
    idx = coverage_subset(len(objects), params.evaluate_primitives.coverage_objects)
    rows = [{"object_id": objects[i].object_id, "yaw": float(yaws[i]), "grasp": g}
            for i in idx for g in reference_grasps(objects[i], float(yaws[i]), params.planner)]
    return pd.DataFrame(rows, columns=["object_id", "yaw", "grasp"])


def primitive_baselines(objects: Sequence[PrimitiveObject], params: Params,
                        progress: bool = True) -> PrimitiveBaselines:
    """Simulate the baselines of Table 1 on the test objects at evaluate_primitives' yaws, and
    the coverage subset's reference sets (params sections: evaluate_primitives' seed and
    coverage_objects, camera, fitting, planner, simulation, hand)."""
    yaws = object_yaws(len(objects), params.evaluate_primitives.seed)
    images = render_at_yaws(objects, yaws, params.camera)
    rows = baseline_rows(objects, yaws, images, params.camera, params.fitting, params.planner,
                         progress, params.simulation.workers)
    trials = simulate_table(rows, objects, params.simulation, params.hand, progress)
    references = reference_rows(objects, yaws, params)
    if len(references):
        references = simulate_table(references, objects, params.simulation, params.hand,
                                    progress)
    return PrimitiveBaselines(trials, references)


def check_primitive_baselines(baselines: PrimitiveBaselines, objects: Sequence[PrimitiveObject],
                              yaws: np.ndarray, params: Params) -> None:
    """Refuse baselines made for other test objects, yaws, coverage subset or planner than this
    evaluation's (e.g. evaluate_primitives.seed changed, baselines_primitives not rerun)."""
    want = pd.DataFrame({"object_id": [o.object_id for o in objects],
                         "yaw": np.asarray(yaws, dtype=np.float64)})
    for method in PRIMITIVE_BASELINES:
        got = baselines.trials.loc[baselines.trials["method"] == method, ["object_id", "yaw"]]
        if not got.reset_index(drop=True).equals(want):
            raise stale_baselines(baselines.source, f"its {method} trials are of other test "
                                  "objects or yaws", "baselines_primitives")
    expected = reference_rows(objects, yaws, params)
    got = baselines.references
    same = (len(got) == len(expected)
            and list(got["object_id"]) == list(expected["object_id"])
            and (not len(got) or np.array_equal(np.stack(got["grasp"].to_numpy()),
                                                np.stack(expected["grasp"].to_numpy()))))
    if not same:
        raise stale_baselines(baselines.source, "its reference sets are not the planner's "
                              "candidates of this evaluation's coverage subset",
                              "baselines_primitives")


def save_primitive_baselines(baselines: PrimitiveBaselines, folder: str | Path) -> None:
    """`folder`/trials.parquet and references.parquet, written as one output."""
    with atomic_dir(folder) as tmp:
        trials_with_lists(baselines.trials).to_parquet(tmp / TRIALS, index=False)
        trials_with_lists(baselines.references).to_parquet(tmp / REFERENCES, index=False)


def load_primitive_baselines(folder: str | Path) -> PrimitiveBaselines:
    """What `save_primitive_baselines` wrote, with an error naming the stage that makes it."""
    trials, references = read_tables(folder, (TRIALS, REFERENCES), "baselines_primitives")
    return PrimitiveBaselines(trials, references, str(folder))


# -- shared with graspwgan.reports.ycb_baselines ---------------------------------------------------

def trials_with_lists(table: pd.DataFrame) -> pd.DataFrame:
    """`table` with each grasp as a list of floats: how every trials file stores them."""
    return table.assign(grasp=table["grasp"].map(lambda g: np.asarray(g).tolist()))


def read_tables(folder: str | Path, names: tuple[str, ...], stage: str) -> list[pd.DataFrame]:
    """The tables `names` of a baselines folder, with an error naming the stage that makes it."""
    folder = Path(folder)
    missing = [n for n in names if not (folder / n).is_file()]
    if missing:
        raise FileNotFoundError(f"baseline trials not found at {folder / missing[0]}: run "
                                f"stage {stage} (dvc repro {stage})")
    return [pd.read_parquet(folder / n) for n in names]


def stale_baselines(where: str, what: str, stage: str) -> InputFileError:
    """The one-line error for baselines made for another evaluation than this one."""
    return InputFileError(f"{where}: {what}; rerun stage {stage} (dvc repro {stage})")
