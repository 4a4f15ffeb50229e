"""Convex hulls of many point sets at once: Qhull's vertices, in its counter-clockwise order."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from graspwgan.gan.hulls import convex_hulls, pad_by_group, surely_inside_octagon


def _point_sets(rng: np.random.Generator) -> list[np.ndarray]:
    """Gaussian clouds, grid points (collinear runs, duplicates), a thin sliver, and sets of
    0-2 points."""
    sets = [rng.normal(size=(n, 2)) * rng.uniform(0.01, 1) for n in rng.integers(3, 300, 40)]
    grid = rng.integers(0, 6, size=(80, 2)).astype(float) * 0.01
    sliver = np.c_[np.linspace(0, 1, 50), 1e-3 * rng.uniform(size=50)]
    return [*sets, grid, np.vstack([grid, grid]), sliver, np.zeros((0, 2)), np.ones((1, 2)),
            np.array([[0.0, 0.0], [1.0, 1.0]])]


def _qhull_cycle(points: np.ndarray) -> list[tuple[float, float]]:
    if len(np.unique(points, axis=0)) < 3:
        return []
    return [tuple(p) for p in points[ConvexHull(points).vertices]]


def test_hulls_are_qhulls_vertices_in_its_cyclic_order() -> None:
    sets = _point_sets(np.random.default_rng(3))
    xy = np.vstack(sets)
    group = np.repeat(np.arange(len(sets)), [len(s) for s in sets])
    vertices, hull_group = convex_hulls(xy[:, 0], xy[:, 1], group, len(sets))
    padded, size = pad_by_group(vertices, hull_group, len(sets))
    for k, points in enumerate(sets):
        ours = [tuple(p) for p in vertices[hull_group == k]]
        assert [tuple(p) for p in padded[k, : size[k]]] == ours
        expected = _qhull_cycle(points)
        if not expected:
            assert len(ours) <= 2, k  # a point or a segment: no area
            continue
        start = expected.index(ours[0])
        assert ours == expected[start:] + expected[:start], k


def test_the_octagon_filter_never_drops_a_hull_vertex() -> None:
    rng = np.random.default_rng(4)
    x, y = rng.normal(size=(2, 64, 500)).astype(np.float32) * 0.2
    keep = rng.uniform(size=(64, 500)) < 0.7
    inside = surely_inside_octagon(x, y, keep, reach=1.0)
    assert inside.sum() > 0.5 * keep.sum()  # it does drop most points
    for b in range(64):
        points = np.c_[x[b], y[b]][keep[b]].astype(np.float64)
        vertices = np.flatnonzero(keep[b])[ConvexHull(points).vertices]
        assert not inside[b, vertices].any()
    assert not (inside & ~keep).any()
