"""A reference set for the trial judge: grasps that must hold and grasps that must fail.

Good grasps: the planner's best grasp of each grasp type on six canonical primitives (boxes,
upright cylinders and spheres of 4-7 cm, at the params density). Must-fail grasps, designed from
each good grasp so that no grip is possible: the hand 15 cm back along the palm normal (too
far), 5 cm back (a near miss: the fingers close just above the surface), the fingers closing
on air 12 cm to the side, the palm turned away (the back of the hand to the object), the hand
15 cm short along the fingers; and a 6 cm box's grasps on a 20 cm box, wider than the hand
opens. A judge that passes a must-fail grasp is wrong, whatever its success rate.

Measured with the firm judge and the params physics (this file's tests; the figures are in
docs/simulation.md), under Shadow Robot's simulated PID controllers (`hand.servos: shadow`, the
default; the planner placing its grasps for their grip): 0 of 103 must-fail grasps succeed, the
precision grasps on the three small objects (4 cm box, 4 cm cylinder, 5 cm sphere) hold but
one, and 18 of 20 good grasps hold (the two-finger pinches on the 6 cm cylinder and the 5 cm
sphere slip; without MuJoCo's noslip post-solver, `hand.noslip_iterations: 0`, 19 of 20: the
sphere's held). Under the hand model's own servos (kp = 1 N·m/rad, `params-model-servos.yaml`)
16 of 20 hold: the larger objects' pinches sag more than 2 cm in the compliant fingers; still no
must-fail grasp succeeds.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

from graspwgan.baselines.planner import candidate_grasps
from graspwgan.core.params import Params
from graspwgan.core.rotations import quat_canonical, quat_mul, quat_to_mat
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials
from graspwgan.sim.trial import run_trial
from tests.conftest import PARAMS

SIZES = [("box", (0.05, 0.06, 0.08)), ("box", (0.04, 0.04, 0.04)),
         ("cylinder", (0.06, 0.06, 0.12)), ("cylinder", (0.04, 0.04, 0.08)),
         ("sphere", (0.07, 0.07, 0.07)), ("sphere", (0.05, 0.05, 0.05))]
SMALL = {"box-0.04-0.04", "cylinder-0.04-0.08", "sphere-0.05-0.05"}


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


def must_fail_variants(obj: PrimitiveObject, grasp: np.ndarray) -> list[tuple]:
    return [(obj, moved(grasp, [0, 0.15, 0]), "15 cm back"),
            (obj, moved(grasp, [0, 0.05, 0]), "5 cm back"),
            (obj, moved(grasp, [0.12, 0, 0]), "closing on air"),
            (obj, turned_about_palm_z(grasp, np.pi), "palm turned away"),
            (obj, moved(grasp, [0, 0, -0.15]), "15 cm short")]


@functools.cache
def judge(servos: str) -> dict[str, list[tuple[str, str, bool, str]]]:
    """The good and must-fail grasps judged with the params physics and `servos` (the planner
    placing its grasps for the grip of those servos)."""
    params = Params.load(PARAMS).with_servos(servos)
    density = params.prep_primitives.density
    good, bad = [], []
    for shape, size in SIZES:
        obj = primitive(shape, size, density)
        best: dict[str, np.ndarray] = {}
        for cand in candidate_grasps(obj, params.planner):
            best.setdefault(cand.label.split(":")[0], cand.grasp)
        for kind, grasp in best.items():
            good.append((obj, grasp, kind))
            bad += must_fail_variants(obj, grasp)
    wide = primitive("box", (0.20, 0.20, 0.06), density)
    for cand in candidate_grasps(primitive("box", (0.06, 0.06, 0.06), density),
                                 params.planner)[:3]:
        bad.append((wide, cand.grasp, "too wide"))
    rows = good + bad
    sim = evaluate_trials([o for o, _, _ in rows], np.stack([g for _, g, _ in rows]), None,
                          params.simulation, params.hand)
    out = [(o.object_id, k, bool(s), str(r)) for (o, _, k), s, r
           in zip(rows, sim["success"], sim["reason"], strict=True)]
    return {"good": out[:len(good)], "bad": out[len(good):]}


@pytest.fixture(scope="module")
def judged() -> dict[str, list[tuple[str, str, bool, str]]]:
    return judge(Params.load(PARAMS).hand.servos)


@pytest.fixture(scope="module")
def judged_model() -> dict[str, list[tuple[str, str, bool, str]]]:
    return judge("model")


def test_no_must_fail_grasp_succeeds(judged):
    assert len(judged["bad"]) == 103
    assert [(o, k, r) for o, k, s, r in judged["bad"] if s] == []


def test_precision_grasps_on_small_objects_hold(judged):
    """All but one: with the noslip post-solver (`hand.noslip_iterations`) the 5 cm sphere's
    pinch settles 5.2 mm early in the hold (bound 5) and then all but stops (0.7 mm/s); without
    it that pinch held. Any other change, either way, fails here."""
    small = [(o, k, s, r) for o, k, s, r in judged["good"] if o in SMALL and k != "power"]
    assert len(small) == 9
    assert [(o, k, r) for o, k, s, r in small if not s] == [
        ("sphere-0.05-0.05", "two_finger_precision", "slipped")]


def test_good_reference_grasps_hold(judged):
    """Shadow's own PID controllers (graspwgan.sim.servos): the integral term winds up against
    the load, so the larger objects' pinches do not sag out of the 2 cm bound."""
    good = judged["good"]
    assert sum(s for _, _, s, _ in good) >= 0.9 * len(good), [g for g in good if not g[2]]


def test_model_servos_pass_no_must_fail_grasp(judged_model):
    assert [(o, k, r) for o, k, s, r in judged_model["bad"] if s] == []


@pytest.mark.xfail(strict=True, reason="the model's servos: 16 of 20 good grasps hold "
                                        "(compliant fingers: pinches on the 6-7 cm objects "
                                        "sag more than 2 cm); goal >= 90 %")
def test_model_servos_hold_the_good_reference_grasps(judged_model):
    assert sum(s for _, _, s, _ in judged_model["good"]) >= 0.9 * len(judged_model["good"])


def test_side_power_wraps_hold_bottles_under_both_protocols():
    """The planner's side wrap round 5 and 6 cm cylinders (10 cm tall) lifts, holds and
    survives the pushes; its top wraps curled into a fist beside the object. Margins
    (measured, also with the palm moved ±3 mm): the object rises 8.9-9.1 cm (bound 8), slips
    1.3-1.5 mm in the hold (bound 5), the pushes shift it 1.6-2.0 mm (bound 20)."""
    params = Params.load(PARAMS)
    bottles = [primitive("cylinder", (d, d, 0.10), params.prep_primitives.density)
               for d in (0.05, 0.06)]
    grasps = [next(c.grasp for c in candidate_grasps(b, params.planner)
                   if c.label.startswith("power:side")) for b in bottles]
    sim = evaluate_trials(bottles, np.stack(grasps), None, params.simulation, params.hand)
    assert sim["success"].all() and sim["disturb_success"].all(), sim[["reason", "disturb_fail"]]


@pytest.mark.parametrize("diameter, height", [(0.05, 0.12), (0.06, 0.16), (0.07, 0.14)])
def test_side_power_wrap_of_a_5_to_7_cm_cylinder_holds_without_creep(diameter, height):
    """The planner's side wrap of a 5-7 cm cylinder holds firmly and through the pushes. Soft
    contacts let the object creep out at ~5 mm/s without the noslip post-solver
    (`hand.noslip_iterations: 0`: the 6 and 7 cm ones then slip over the hold)."""
    params = Params.load(PARAMS)
    obj = primitive("cylinder", (diameter, diameter, height), params.prep_primitives.density)
    wrap = next(c.grasp for c in candidate_grasps(obj, params.planner)
                if c.label.startswith("power"))
    held = run_trial(obj, wrap, params.hand, params.simulation)
    soft = dataclasses.replace(params.hand, noslip_iterations=0)
    creeping = run_trial(obj, wrap, soft, params.simulation)
    assert held.success and held.disturb_success, held
    assert held.hold_slip < 0.6 * creeping.hold_slip
