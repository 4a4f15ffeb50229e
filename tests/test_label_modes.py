"""Labels with modes: which of an object's held grasps are kept, and what the label sets hold."""

from __future__ import annotations

import numpy as np
import pandas as pd

from graspwgan.core.grasp import GRASP_TYPES, make_grasp
from graspwgan.core.params import PrimitiveLabelConfig
from graspwgan.core.proximity import grasp_points
from graspwgan.core.rotations import quat_about_z, quat_mul
from graspwgan.data.labels import (
    held_coverage,
    keep_modes,
    keep_top_k,
    label_set_stats,
    labels_table,
    passed,
    select_modes,
    with_pushes,
)

POINTS = np.array([[0.0, -0.08, 0.1]] * 3 + [[-0.04, -0.047, 0.06]])
TOP = np.array([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0])  # palm +Y up: approach axis (-Y) down
SIDE = np.array([1.0, 0.0, 0.0, 0.0])  # approach axis horizontal
THREE, ALL, POWER = (GRASP_TYPES.index(t) for t in
                     ("three_finger_precision", "all_finger_precision", "power"))


def top_pinch(kind: int, heading_deg: float = 0.0) -> np.ndarray:
    """A top grasp over the origin, turned about the vertical: the grasp point stays put."""
    turn = quat_about_z(np.radians(heading_deg))
    quat = quat_mul(turn, TOP)
    point = make_grasp(np.zeros(3), quat, kind)
    offset = grasp_points(point[None], POINTS)[0]
    return make_grasp(-offset + [0, 0, 0.05], quat, kind)


def test_a_new_type_comes_before_a_new_heading_and_duplicates_never():
    grasps = np.stack([
        top_pinch(THREE, 0), top_pinch(THREE, 5),   # 5°: the same grasp as rank 0
        top_pinch(THREE, 90),                        # another heading of it
        top_pinch(ALL, 0),                           # another type
        make_grasp([0.1, 0.0, 0.05], SIDE, POWER),   # another type and approach
    ])
    assert select_modes(grasps, 8, POINTS, 0.02, 30.0) == [0, 3, 4, 2]
    assert select_modes(grasps, 2, POINTS, 0.02, 30.0) == [0, 3]
    assert select_modes(grasps, 1, POINTS, 0.02, 30.0) == [0]


def test_a_new_place_of_a_kept_type_comes_before_its_new_heading():
    far = top_pinch(THREE, 0) + np.r_[0.05, 0, 0, np.zeros(8)]  # 5 cm away, same heading
    grasps = np.stack([top_pinch(THREE, 0), top_pinch(THREE, 90), far])
    assert select_modes(grasps, 8, POINTS, 0.02, 30.0) == [0, 2, 1]


def _table(per_object: dict[str, list[np.ndarray]]) -> pd.DataFrame:
    ids = list(per_object)
    grasps = [np.stack(g) for g in per_object.values()]
    return labels_table(ids, grasps, [np.arange(len(g), 0, -1.0) for g in grasps], "planner")


def test_label_sets_report_types_and_the_share_of_held_grasps_they_cover():
    cfg = PrimitiveLabelConfig(top_k=2, sim_filter=True, selection="modes", mode_radius=0.02,
                               mode_angle_deg=30.0, protocol="firm", robust_trials=0,
                               robust_position=0.0, robust_angle_deg=0.0,
                               robust_min_share=1.0, seed=0)
    held = _table({"a": [top_pinch(THREE, 0), top_pinch(THREE, 90), top_pinch(ALL, 0)],
                   "b": [top_pinch(THREE, 0)]})
    modes, ranked = keep_modes(held, cfg, POINTS), keep_top_k(held, 2)
    assert modes[modes.object_id == "a"]["grasp_type"].tolist() == [THREE, ALL]
    assert modes["rank"].tolist() == [0, 1, 0]
    by_modes = {**label_set_stats(modes), **held_coverage(modes, held, POINTS, 0.02, 30.0)}
    by_rank = {**label_set_stats(ranked), **held_coverage(ranked, held, POINTS, 0.02, 30.0)}
    assert by_modes["types_per_object"] == 1.5 and by_rank["types_per_object"] == 1.0
    assert by_modes["held_types_per_object"] == 1.5 and by_modes["objects_with_2_types"] == 1
    # the 90° heading is near the kept pinch (same point and approach axis): covered by both
    assert by_modes["coverage_of_held"] == 1.0 and by_rank["coverage_of_held"] == 0.75


def test_a_label_under_the_pushes_protocol_must_also_survive_the_pushes():
    trials = pd.DataFrame({"success": [True, True, False],
                           "disturb_success": [True, False, False]})
    assert passed(trials, "firm").tolist() == [True, True, False]
    assert passed(trials, "pushes").tolist() == [True, False, False]


def test_each_label_carries_whether_it_survived_the_pushes():
    """A label's pushes outcome comes from its own candidate's trial, through the mode choice,
    so that training can ask it of the labels that teach the type; unknown without pushes."""
    held = _table({"a": [top_pinch(THREE, 0), top_pinch(ALL, 0)], "b": [top_pinch(THREE, 0)]})
    held.index = [10, 11, 12]  # candidate indices, as simulate_all keeps them
    trials = pd.DataFrame({"candidate": [12, 10, 11], "disturb_success": [True, False, True]})
    marked = with_pushes(held, trials, disturbance=True)
    assert marked["pushes"].tolist() == [False, True, True]
    assert with_pushes(held, trials, disturbance=False)["pushes"].isna().all()
    cfg = PrimitiveLabelConfig(top_k=2, sim_filter=True, selection="modes", mode_radius=0.02,
                               mode_angle_deg=30.0, protocol="firm", robust_trials=0,
                               robust_position=0.0, robust_angle_deg=0.0,
                               robust_min_share=1.0, seed=0)
    labels = keep_modes(marked, cfg, POINTS)
    assert labels.set_index(["object_id", "grasp_type"])["pushes"].to_dict() == {
        ("a", THREE): False, ("a", ALL): True, ("b", THREE): True}
    assert label_set_stats(labels)["surviving_pushes"] == {
        "three_finger_precision": {"labels": 2, "survived": 1},
        "all_finger_precision": {"labels": 1, "survived": 1}}
