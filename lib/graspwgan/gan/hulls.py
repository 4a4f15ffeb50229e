"""Convex hulls of many small 2-D point sets at once, in numpy.

The footprint heading (graspwgan.gan.heading) needs the hull of each depth image's object
points. One Qhull call per image cost ~0.3 ms, most of it call overhead, and a batch of
generated grasps reads a thousand distinct images. Here a float32 pass over every point drops
those surely inside each set's octagon of extreme points, and QuickHull then runs for all sets
together on the rest, exactly, in float64: its vertices are Qhull's, from another start.
"""

from __future__ import annotations

import numpy as np


def surely_inside_octagon(x: np.ndarray, y: np.ndarray, keep: np.ndarray,
                          reach: float) -> np.ndarray:
    """The kept points (B, N) that lie inside the octagon of their set's extreme points along
    x, y and the diagonals, by more than float32 rounding of coordinates up to `reach`: no
    hull vertices (Akl-Toussaint). x, y may be float32 copies of the exact coordinates.

    It drops two thirds of the points of random depth images and a quarter of an object's
    (a 32 x 32 image holds ~60 object points, most of them on its outline)."""
    away = (~keep) * np.float32(1e30)  # np.where on a scattered mask is ten times slower
    rows = np.arange(len(x))[:, None]
    corner = np.stack([(x - away).argmax(1), (x + y - away).argmax(1), (y - away).argmax(1),
                       (y - x - away).argmax(1), (x + away).argmin(1), (x + y + away).argmin(1),
                       (y + away).argmin(1), (y - x + away).argmin(1)], 1)
    cx, cy = x[rows, corner], y[rows, corner]                      # (B, 8), counter-clockwise
    u, v = np.roll(cx, -1, axis=1) - cx, np.roll(cy, -1, axis=1) - cy
    margin = 1e-5 * max(1.0, reach) * (np.abs(u) + np.abs(v))  # float32: ~1e-7 relative
    inside = np.ones(x.shape, dtype=bool)
    for k in range(8):
        if not margin[:, k].any():
            continue
        cross = u[:, k:k + 1] * (y - cy[:, k:k + 1]) - v[:, k:k + 1] * (x - cx[:, k:k + 1])
        inside &= (cross > margin[:, k:k + 1]) | (margin[:, k:k + 1] == 0)  # a corner twice
    return inside & keep & (margin > 0).any(axis=1, keepdims=True)


def convex_hulls(xy: np.ndarray, group: np.ndarray, n_groups: int
               ) -> tuple[np.ndarray, np.ndarray]:
    """Counter-clockwise hull vertices of many point sets at once: points (K, 2), the set of
    each (`group`, ints below n_groups) → vertices (V, 2) and their set, in set order, each hull
    from its leftmost (then lowest) point. Collinear and repeated points are no vertices, as
    in Qhull.

    QuickHull stepped for all sets together: each hull edge found so far keeps the points
    outside it, splits at the farthest of them, and drops those inside the new triangle."""
    if len(xy) == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    left, right = _extreme(xy, group, n_groups, 1.0), _extreme(xy, group, n_groups, -1.0)
    present = np.flatnonzero(left >= 0)
    seg_group = np.repeat(present, 2)                           # lower chain, then upper
    seg_p = xy[np.stack([left[present], right[present]], 1).ravel()]
    seg_q = xy[np.stack([right[present], left[present]], 1).ravel()]
    rank = np.full(n_groups, -1)
    rank[present] = np.arange(len(present))
    lower = 2 * rank[group]
    side = _cross(seg_q[lower] - seg_p[lower], xy - seg_p[lower])
    outside = side != 0
    point, seg = xy[outside], lower[outside] + (side[outside] > 0)
    while len(point):
        seg_group, seg_p, seg_q, point, seg = _split(seg_group, seg_p, seg_q, point, seg)
    return seg_p, seg_group


def _extreme(xy: np.ndarray, group: np.ndarray, n_groups: int, sign: float) -> np.ndarray:
    """Index of each set's leftmost point, lowest among ties (sign 1), or of its rightmost,
    highest among ties (sign -1); -1 for a set without points."""
    key_x, key_y = sign * xy[:, 0], sign * xy[:, 1]
    best_x = np.full(n_groups, np.inf)
    np.minimum.at(best_x, group, key_x)
    tied = key_x == best_x[group]
    best_y = np.full(n_groups, np.inf)
    np.minimum.at(best_y, group[tied], key_y[tied])
    chosen = np.flatnonzero(tied & (key_y == best_y[group]))
    groups, first = np.unique(group[chosen], return_index=True)  # the first of duplicates
    index = np.full(n_groups, -1)
    index[groups] = chosen[first]
    return index


def _split(seg_group: np.ndarray, seg_p: np.ndarray, seg_q: np.ndarray, point: np.ndarray,
           seg: np.ndarray) -> tuple[np.ndarray, ...]:
    """One QuickHull step: every edge with points outside it becomes two, through the
    farthest; the points outside the two new edges go with them, the rest are dropped."""
    distance = -_cross(seg_q[seg] - seg_p[seg], point - seg_p[seg])
    farthest = np.full(len(seg_p), -np.inf)
    np.maximum.at(farthest, seg, distance)
    at_max = np.flatnonzero(distance == farthest[seg])
    segs, first = np.unique(seg[at_max], return_index=True)
    apex = np.zeros_like(seg_p)
    apex[segs] = point[at_max[first]]
    splits = np.isfinite(farthest)
    start = np.cumsum(1 + splits) - (1 + splits)
    n_new = int(start[-1] + 1 + splits[-1])
    new_p, new_q = np.empty((n_new, 2)), np.empty((n_new, 2))
    new_p[start], new_q[start] = seg_p, np.where(splits[:, None], apex, seg_q)
    new_p[start[splits] + 1], new_q[start[splits] + 1] = apex[splits], seg_q[splits]
    new_group = np.empty(n_new, dtype=seg_group.dtype)
    new_group[start], new_group[start[splits] + 1] = seg_group, seg_group[splits]
    a = apex[seg]
    first_half = _cross(a - seg_p[seg], point - seg_p[seg]) < 0
    second_half = ~first_half & (_cross(seg_q[seg] - a, point - a) < 0)
    kept = first_half | second_half
    return (new_group, new_p, new_q, point[kept],
            start[seg[kept]] + second_half[kept])


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """z of u × v for rows of 2-vectors: > 0 where v turns left of u."""
    return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]


def pad_by_group(vertices: np.ndarray, group: np.ndarray, n_groups: int
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Hull vertices (V, 2) of `convex_hulls` as (n_groups, H, 2), each hull padded with its
    first vertex, and each hull's vertex count (n_groups,)."""
    size = np.bincount(group, minlength=n_groups)
    width = max(int(size.max(initial=0)), 1)
    offset = np.cumsum(size) - size
    slot = np.minimum(np.arange(width)[None], np.maximum(size[:, None] - 1, 0))
    slot = np.where(np.arange(width)[None] < size[:, None], slot, 0)
    padded = np.zeros((n_groups, width, 2))
    rows = size > 0
    padded[rows] = vertices[(offset[:, None] + slot)[rows]]
    return padded, size
