"""Success–coverage: what covers what, and the curve's figures on hand-made cases."""

from __future__ import annotations

import numpy as np
import pytest

from graspwgan.core.grasp import GRASP_TYPES, make_grasp
from graspwgan.core.proximity import covers
from graspwgan.core.rotations import quat_mul
from graspwgan.reports.coverage import (
    ObjectSets,
    coverage_metrics,
    pooled_auc,
    single_grasp_coverage,
)

POINTS = np.array([[0.0, -0.08, 0.1]] * 3 + [[-0.04, -0.047, 0.06]])  # palm frame, per type
TOP = np.array([0.0, 1.0, 0.0, 0.0])  # palm turned so its approach axis points down
PINCH, POWER = GRASP_TYPES.index("three_finger_precision"), GRASP_TYPES.index("power")


def grasp(x: float, kind: int, quat: np.ndarray = TOP) -> np.ndarray:
    return make_grasp(np.array([x, 0.0, 0.2]), quat, kind)


def turned_about_x(degrees: float) -> np.ndarray:
    """TOP turned about the palm's own x axis."""
    half = np.radians(degrees) / 2
    return quat_mul(TOP, np.array([np.cos(half), np.sin(half), 0.0, 0.0]))


def test_a_grasp_covers_its_neighbours_of_the_same_type_only():
    ref = np.stack([grasp(0.0, PINCH)])
    samples = np.stack([grasp(0.01, PINCH), grasp(0.03, PINCH), grasp(0.0, POWER)])
    got = covers(samples, ref, POINTS, radius=0.02, angle_deg=30)[:, 0]
    assert got.tolist() == [True, False, False]
    turned = np.stack([grasp(0.0, PINCH, turned_about_x(a)) for a in (20, 45)])
    at_palm = np.zeros((4, 3))  # the grasp point at the palm origin: only the angle differs
    assert covers(turned, ref, at_palm, 0.02, 30)[:, 0].tolist() == [True, False]
    assert not covers(turned[:1], ref, POINTS, 0.02, 30).any()  # 20° moves the point 4 cm


def test_the_curve_ranks_by_the_critic_within_each_object():
    refs = np.stack([grasp(0.0, PINCH), grasp(0.0, POWER)])
    samples = np.stack([grasp(0.005, PINCH), grasp(0.005, POWER)])
    obj = ObjectSets(refs, np.array([True, True]), samples, np.array([True, False]),
                     scores=np.array([2.0, 1.0]))
    out = coverage_metrics([obj], POINTS, 0.02, 30, at=(1,))
    assert out["coverage_at_1"] == 0.5 and out["precision_at_1"] == 1.0
    assert out["coverage_at_2"] == 0.5 and out["precision_at_2"] == 0.5
    assert out["auc"] == pytest.approx(0.5)
    assert out["reference_types_per_object"] == 2 and out["successful_types_per_object"] == 1
    assert out["types_per_object_where_reference_has_2"] == 2
    assert out["type_entropy_bits"] == pytest.approx(1.0)
    flipped = ObjectSets(refs, obj.reference_ok, samples, obj.samples_ok, np.array([1.0, 2.0]))
    low = coverage_metrics([flipped], POINTS, 0.02, 30, at=(1,))
    assert low["precision_at_1"] == 0.0 and low["coverage_at_1"] == 0.0
    assert low["auc"] == pytest.approx(0.5 * 0.5)  # the coverage arrives at precision 0.5


def test_a_failed_reference_grasp_is_not_counted_and_one_grasp_covers_only_when_it_held():
    refs = np.stack([grasp(0.0, PINCH), grasp(0.1, PINCH)])
    obj = ObjectSets(refs, np.array([True, False]), refs[:1], np.array([True]), np.zeros(1))
    assert coverage_metrics([obj], POINTS, 0.02, 30)["coverage_at_1"] == 1.0
    one = refs[:1]
    assert single_grasp_coverage([obj], one, np.array([True]), POINTS, 0.02, 30) == 1.0
    assert single_grasp_coverage([obj], one, np.array([False]), POINTS, 0.02, 30) == 0.0
    nan = np.full((1, 11), np.nan)
    assert single_grasp_coverage([obj], nan, np.array([True]), POINTS, 0.02, 30) == 0.0


def _graspable_and_hopeless(hopeless_score: float) -> list[ObjectSets]:
    """One object whose single sample holds and covers its one good grasp; one that nothing
    holds (no good reference grasp, its sample fails), scored `hopeless_score`."""
    ref = np.stack([grasp(0.0, PINCH)])
    good = ObjectSets(ref, np.array([True]), ref.copy(), np.array([True]), np.array([0.9]))
    none = ObjectSets(ref, np.array([False]), ref.copy(), np.array([False]),
                      np.array([hopeless_score]))
    return [good, none]


def test_the_pooled_curve_lets_a_calibrated_score_put_a_hopeless_object_last():
    low = _graspable_and_hopeless(0.1)
    assert coverage_metrics(low, POINTS, 0.02, 30)["auc"] == pytest.approx(0.5)  # top k of each
    assert pooled_auc(low, POINTS, 0.02, 30) == pytest.approx(1.0)
    high = _graspable_and_hopeless(0.95)  # scored above the good one: first, and it fails
    assert pooled_auc(high, POINTS, 0.02, 30) == pytest.approx(0.5)
    assert coverage_metrics(high, POINTS, 0.02, 30)["pooled_auc"] == pytest.approx(0.5)


def test_tied_scores_are_one_step_whatever_their_order():
    tied = _graspable_and_hopeless(0.9)
    swapped = tied[::-1]
    assert pooled_auc(tied, POINTS, 0.02, 30) == pytest.approx(0.5)
    assert pooled_auc(swapped, POINTS, 0.02, 30) == pytest.approx(0.5)
