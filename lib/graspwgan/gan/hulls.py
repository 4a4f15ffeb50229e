"""Convex hulls of many small 2-D point sets at once, in numpy.

The footprint heading (graspwgan.gan.heading) needs the hull of each depth image's object
points. One Qhull call per image cost ~0.3 ms, most of it call overhead, and a batch of
generated grasps reads a thousand distinct images. Here a float32 pass over every point drops
those surely inside each set's octagon of extreme points, and QuickHull then runs for all sets
together on the rest, exactly, in float64: its vertices are Qhull's, from another start.
"""

from __future__ import annotations

from typing import NamedTuple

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
    diag, anti = x + y, y - x
    corner = np.stack([(x - away).argmax(1), (diag - away).argmax(1), (y - away).argmax(1),
                       (anti - away).argmax(1), (x + away).argmin(1), (diag + away).argmin(1),
                       (y + away).argmin(1), (anti + away).argmin(1)], 1)
    cx, cy = x[rows, corner], y[rows, corner]                      # (B, 8), counter-clockwise
    u, v = np.roll(cx, -1, axis=1) - cx, np.roll(cy, -1, axis=1) - cy
    margin = 1e-5 * max(1.0, reach) * (np.abs(u) + np.abs(v))  # float32: ~1e-7 relative
    # u × (p − c) > margin as u × p > margin + u × c: two products a point instead of four;
    # either form rounds by ~1e-7 relative, well inside the margin. A corner found twice
    # (u = 0) tests nothing.
    threshold = np.where(margin > 0, margin + (u * cy - v * cx), -np.inf).astype(np.float32)
    inside = keep & (margin > 0).any(axis=1, keepdims=True)
    for k in range(8):
        if margin[:, k].any():
            inside &= u[:, k:k + 1] * y - v[:, k:k + 1] * x > threshold[:, k:k + 1]
    return inside


class _Segments(NamedTuple):
    """Hull edges found so far, p → q, and the set of each; coordinates as separate arrays
    (gathers and arithmetic on 1-D arrays are about twice as fast as on rows of (K, 2))."""

    group: np.ndarray
    px: np.ndarray
    py: np.ndarray
    qx: np.ndarray
    qy: np.ndarray


def convex_hulls(x: np.ndarray, y: np.ndarray, group: np.ndarray, n_groups: int
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Counter-clockwise hull vertices of many point sets at once: points (x, y), the set of
    each (`group`, ints below n_groups) → vertices (V, 2) and their set, in set order, each hull
    from its leftmost (then lowest) point. Collinear and repeated points are no vertices, as
    in Qhull.

    QuickHull stepped for all sets together: each hull edge found so far keeps the points
    outside it, splits at the farthest of them, and drops those inside the new triangle."""
    if len(x) == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    x, y = np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64)
    left, right = _extreme(x, y, group, n_groups, 1.0), _extreme(x, y, group, n_groups, -1.0)
    present = np.flatnonzero(left >= 0)
    p_index = np.stack([left[present], right[present]], 1).ravel()  # lower chain, then upper
    q_index = np.stack([right[present], left[present]], 1).ravel()
    segs = _Segments(np.repeat(present, 2), x[p_index], y[p_index], x[q_index], y[q_index])
    rank = np.full(n_groups, -1)
    rank[present] = np.arange(len(present))
    lower = 2 * rank[group]
    px, py = segs.px[lower], segs.py[lower]
    side = (segs.qx[lower] - px) * (y - py) - (segs.qy[lower] - py) * (x - px)
    outside = side != 0
    x, y, seg = x[outside], y[outside], lower[outside] + (side[outside] > 0)
    while len(x):
        segs, x, y, seg = _split(segs, x, y, seg)
    return np.stack([segs.px, segs.py], 1), segs.group


def _extreme(x: np.ndarray, y: np.ndarray, group: np.ndarray, n_groups: int, sign: float
             ) -> np.ndarray:
    """Index of each set's leftmost point, lowest among ties (sign 1), or of its rightmost,
    highest among ties (sign -1); -1 for a set without points."""
    key_x, key_y = sign * x, sign * y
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


def _split(segs: _Segments, x: np.ndarray, y: np.ndarray, seg: np.ndarray
           ) -> tuple[_Segments, np.ndarray, np.ndarray, np.ndarray]:
    """One QuickHull step: every edge with points (x, y) outside it (`seg`: which edge)
    becomes two, through the farthest; the points outside the two new edges go with them, the
    rest are dropped. Each side test is u × v = ux·vy − uy·vx, in that order, in float64."""
    px, py, qx, qy = segs.px[seg], segs.py[seg], segs.qx[seg], segs.qy[seg]
    dx, dy = x - px, y - py
    distance = -((qx - px) * dy - (qy - py) * dx)
    farthest = np.full(len(segs.px), -np.inf)
    np.maximum.at(farthest, seg, distance)
    at_max = np.flatnonzero(distance == farthest[seg])
    hit, first = np.unique(seg[at_max], return_index=True)
    apex_x, apex_y = np.zeros(len(segs.px)), np.zeros(len(segs.px))
    apex_x[hit], apex_y[hit] = x[at_max[first]], y[at_max[first]]
    splits = np.isfinite(farthest)
    start = np.cumsum(1 + splits) - (1 + splits)
    second = start[splits] + 1
    new = _Segments(*(np.empty(int(start[-1] + 1 + splits[-1]), dtype=a.dtype) for a in segs))
    for column, old, apex in ((new.group, segs.group, segs.group), (new.px, segs.px, apex_x),
                              (new.py, segs.py, apex_y)):
        column[start], column[second] = old, apex[splits]
    for column, old, apex in ((new.qx, segs.qx, apex_x), (new.qy, segs.qy, apex_y)):
        column[start], column[second] = np.where(splits, apex, old), old[splits]
    ax, ay = apex_x[seg], apex_y[seg]
    first_half = (ax - px) * dy - (ay - py) * dx < 0
    second_half = ~first_half & ((qx - ax) * (y - ay) - (qy - ay) * (x - ax) < 0)
    kept = first_half | second_half
    return new, x[kept], y[kept], start[seg[kept]] + second_half[kept]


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
