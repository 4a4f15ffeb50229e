"""Success tables: Wilson intervals and the paired difference between two methods."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from graspwgan.reports.tables import paired_difference, wilson_interval


def _records(first: np.ndarray, second: np.ndarray) -> pd.DataFrame:
    ids = [f"o{i}" for i in range(len(first))]
    return pd.DataFrame({"object_id": ids * 2, "method": ["a"] * len(ids) + ["b"] * len(ids),
                         "success": np.concatenate([first, second])})


def test_a_paired_difference_is_narrower_than_two_wilson_intervals_on_shared_objects() -> None:
    """Both methods hold the same easy objects and fail the same hard ones; `a` holds 10 more
    of 400. Unpaired, the intervals overlap widely; paired, the difference is clear."""
    rng = np.random.default_rng(0)
    easy = rng.uniform(size=400) < 0.5
    first, second = easy.copy(), easy.copy()
    second[np.flatnonzero(easy)[:10]] = False
    d = paired_difference(_records(first, second), "a", "b")
    assert d["pairs"] == 400 and d["diff"] == pytest.approx(10 / 400)
    assert 0 < d["low"] < d["diff"] < d["high"]
    lo_a, hi_a = wilson_interval(int(first.sum()), 400)
    lo_b, hi_b = wilson_interval(int(second.sum()), 400)
    assert lo_a < hi_b  # unpaired: indistinguishable
    assert d["high"] - d["low"] < 0.5 * ((hi_a - lo_a) + (hi_b - lo_b))


def test_paired_difference_needs_one_trial_per_object_and_method() -> None:
    records = _records(np.ones(3, bool), np.zeros(3, bool))
    with pytest.raises(ValueError, match="more than one trial per object_id"):
        paired_difference(pd.concat([records, records]), "a", "b")


def test_clustered_pairs_widen_the_interval_when_a_cluster_repeats_one_outcome() -> None:
    """Ten objects, eight yaws each: `a` beats `b` on every yaw of two objects. As 80
    independent scenes that looks certain; as ten objects it is two of ten."""
    first = np.zeros(80, bool)
    first[:16] = True
    records = _records(first, np.zeros(80, bool))
    records["object"] = [int(o[1:]) // 8 for o in records["object_id"]]
    plain = paired_difference(records, "a", "b", pair=["object", "object_id"])
    clustered = paired_difference(records, "a", "b", pair=["object", "object_id"],
                                  cluster="object")
    assert plain["diff"] == clustered["diff"] == pytest.approx(0.2)
    assert clustered["high"] - clustered["low"] > 2 * (plain["high"] - plain["low"])
