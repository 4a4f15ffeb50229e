"""A reference set for the trial judge: grasps that must lift and grasps that must fail.

Good grasps: the planner's best grasp of each grasp type on six canonical primitives (boxes,
upright cylinders and spheres of 4-7 cm). Must-fail grasps: each good grasp moved or turned
so that no grip is possible (the hand 15 cm back along the palm normal, the fingers closing on
air 12 cm to the side, the palm turned away, the hand 15 cm short along the fingers), and a
6 cm box's grasps on a 20 cm box, wider than the hand opens. A judge that lifts a must-fail
grasp is wrong, whatever its success rate; the precision types must lift.

Measured with the current lift judge (this file's three tests): 0 of 95 must-fail grasps
succeed; 17 of 17 precision grasps lift; power grasps lift 3 of 6 (the top power grasps of
both boxes and of the 6 cm cylinder stay on the table: the finger servos are too weak for a
wrap, the open point of the firm-grasp judge issue).
"""

from __future__ import annotations

import numpy as np
import pytest

from graspwgan.baselines.planner import candidate_grasps
from graspwgan.core.params import Params
from graspwgan.core.rotations import quat_canonical, quat_mul, quat_to_mat
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials
from tests.conftest import PARAMS

SIZES = [("box", (0.05, 0.06, 0.08)), ("box", (0.04, 0.04, 0.04)),
         ("cylinder", (0.06, 0.06, 0.12)), ("cylinder", (0.04, 0.04, 0.08)),
         ("sphere", (0.07, 0.07, 0.07)), ("sphere", (0.05, 0.05, 0.05))]


def primitive(shape: str, size: tuple[float, float, float], density: float) -> PrimitiveObject:
    sx, sy, sz = size
    volume = {"box": sx * sy * sz, "cylinder": np.pi * sx * sx / 4 * sz,
              "sphere": np.pi * sx**3 / 6}[shape]
    return PrimitiveObject(f"{shape}-{sx}-{sz}", shape, size, density * volume, 1.0)


def moved(grasp: np.ndarray, offset_in_palm: list[float]) -> np.ndarray:
    out = grasp.copy()
    out[:3] = grasp[:3] + quat_to_mat(grasp[3:7]) @ np.asarray(offset_in_palm)
    return out


def turned_about_palm_z(grasp: np.ndarray, angle: float) -> np.ndarray:
    out = grasp.copy()
    out[3:7] = quat_canonical(quat_mul(grasp[3:7], [np.cos(angle / 2), 0, 0, np.sin(angle / 2)]))
    return out


@pytest.fixture(scope="module")
def judged() -> dict[str, list[tuple[str, bool]]]:
    params = Params.load(PARAMS)
    density = params.prep_primitives.density
    good, bad = [], []
    for shape, size in SIZES:
        obj = primitive(shape, size, density)
        best: dict[str, np.ndarray] = {}
        for cand in candidate_grasps(obj, params.planner):
            best.setdefault(cand.label.split(":")[0], cand.grasp)
        for kind, grasp in best.items():
            good.append((obj, grasp, kind))
            bad += [(obj, moved(grasp, [0, 0.15, 0]), "15 cm back"),
                    (obj, moved(grasp, [0.12, 0, 0]), "closing on air"),
                    (obj, turned_about_palm_z(grasp, np.pi), "palm turned away"),
                    (obj, moved(grasp, [0, 0, -0.15]), "15 cm short")]
    wide = primitive("box", (0.20, 0.20, 0.06), density)
    for cand in candidate_grasps(primitive("box", (0.06, 0.06, 0.06), density),
                                 params.planner)[:3]:
        bad.append((wide, cand.grasp, "too wide"))
    rows = good + bad
    sim = evaluate_trials([o for o, _, _ in rows], np.stack([g for _, g, _ in rows]), None,
                          params.simulation, params.hand)
    ok = sim["success"].tolist()
    return {"good": [(k, s) for (_, _, k), s in zip(good, ok[:len(good)], strict=True)],
            "bad": [(k, s) for (_, _, k), s in zip(bad, ok[len(good):], strict=True)]}


def test_no_must_fail_grasp_succeeds(judged):
    assert len(judged["bad"]) == 95
    assert [k for k, s in judged["bad"] if s] == []


def test_precision_reference_grasps_lift(judged):
    precision = [s for k, s in judged["good"] if k != "power"]
    assert len(precision) == 17 and all(precision)


@pytest.mark.xfail(strict=True, reason="finger servos too weak for a power wrap (firm-grasp "
                                        "judge issue); measured 3 of 6")
def test_power_reference_grasps_lift(judged):
    power = [s for k, s in judged["good"] if k == "power"]
    assert len(power) == 6 and sum(power) >= 5
