"""What a trial worker runs: a chunk of trials to plain records.

Kept apart from the engine so that a worker process (local pool or Ray) imports only the
simulator and numpy: not pandas, torch or the stage that started it (`graspwgan.sim.pool`).
"""

from __future__ import annotations

import multiprocessing as mp
import os

import numpy as np

from graspwgan.core.grasp import GRASP_DIM, TYPE
from graspwgan.core.params import HandConfig, SimulationConfig
from graspwgan.scene.spec import SceneObject
from graspwgan.sim.trial import TrialOutcome, failed, grasp_type_name, run_trial

Task = tuple[int, SceneObject, np.ndarray, float]

# Tests set this to make workers die: "once:<path>" (the first worker to see the path missing
# creates it and dies: the retry path, exactly once) or "always" (every chunk's worker dies).
CRASH_ENV = "GRASPWGAN_TEST_CRASH"

NO_GRASP = "none"  # the grasp_type of a method's "no grasp" (a NaN stand-in), never a type


def type_label(grasp: np.ndarray) -> str:
    """The grasp type's name; `NO_GRASP` when the type part is not finite (the NaN grasp a
    method stands in when it proposes nothing), so such a trial never counts for a type
    (argmax of NaNs would call it two_finger_precision); "invalid" for a malformed vector."""
    g = np.asarray(grasp, dtype=np.float64).ravel()
    if g.shape != (GRASP_DIM,):
        return "invalid"
    if not np.all(np.isfinite(g[TYPE])):
        return NO_GRASP
    return grasp_type_name(g)


def _record(index: int, obj: SceneObject, grasp: np.ndarray, out: TrialOutcome) -> dict:
    return {"trial": index, "object_id": obj.object_id, "shape": obj.shape,
            "grasp_type": type_label(grasp), **out.as_dict()}


def _crash_if_asked() -> None:
    how = os.environ.get(CRASH_ENV, "")
    if not how or mp.parent_process() is None:
        return
    if how == "always":
        os._exit(17)
    marker = how.removeprefix("once:")
    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(17)


def run_chunk(tasks: list[Task], hand_cfg: HandConfig, cfg: SimulationConfig) -> list[dict]:
    """One record per task (index, object, grasp, yaw), in task order."""
    _crash_if_asked()
    return [_record(i, obj, g, run_trial(obj, g, hand_cfg, cfg, yaw)) for i, obj, g, yaw in tasks]


def died(chunk: list[Task], why: str) -> list[dict]:
    """The records of a chunk whose worker kept dying: `worker_died` with the reason."""
    return [_record(i, obj, g, failed("worker_died", why)) for i, obj, g, _ in chunk]
