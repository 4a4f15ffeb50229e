"""The object's heading read off its depth image: an optional frame for the GAN's grasps.

A conditional WGAN trained on yaw-rotated copies of each object has to learn that a box's
grasps turn with the box. Ours did not: it placed grasps within ~1 cm, but the angle between
its pinch line and the box's sides was uniform (docs/gan.md). With
`train.<dataset>.frame: footprint` the networks never see that coupling: each image's heading
is measured geometrically, and the grasps the networks see and produce are turned by it about
the world z axis. In that frame a box's grasps no longer depend on its yaw. Alone it did not
help (docs/gan.md, runs V-Z): the generator's headings stayed uniform in the new frame too.
With the twin labels (`symmetry: half_turn`) and the generator's distance terms
(graspwgan.gan.trainer) it is the primitives' default: GAN 78.7% -> 93.0% (runs BA-BQ).

The heading is that of the long side of the object's footprint: the minimum-area rectangle
around the back-projected object points (table points dropped), seen from above. For a box
the hull edges lie on the box's edges, so this is exact up to the pixel sampling. Of the 50
default test boxes, 39 are within 0.1°, 48 within 5°, the other two 7° and 15° off (the latter
3.8 x 3.4 cm); a 9 x 5 cm box over a full turn: median 0°, at most 5° (tests/test_heading.py).
About 0.06 ms a distinct image on one core, all images at once (graspwgan.gan.hulls). For
round footprints it is arbitrary but harmless: their grasps are symmetric about z. It is
defined modulo π, so an asymmetric object's grasps jump by a half turn in this frame where
its heading wraps: YCB objects stay in the world frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import torch
from scipy.spatial import ConvexHull, QhullError

from graspwgan.core.params import CameraConfig
from graspwgan.gan.hulls import convex_hulls, pad_by_group, surely_inside_octagon
from graspwgan.scene.depth import object_mask, object_points, ray_directions

FRAMES = ("world", "footprint")
FEW_IMAGES = 16  # below this many distinct images, Qhull image by image is faster
TIE = 1e-12  # relative: areas (or sides) this close may rank either way by rounding


@dataclass(frozen=True)
class HeadingFrame:
    """How headings are read: `world` (always 0, the paper's frame) or `footprint`."""

    kind: str
    table_margin: float        # m; back-projected points below this height are the table
    camera: CameraConfig | None  # needed for `footprint`: the image's back-projection

    def __post_init__(self) -> None:
        if self.kind not in FRAMES:
            raise ValueError(f"frame: {self.kind!r} is not one of {', '.join(FRAMES)}")
        if self.kind == "footprint" and self.camera is None:
            raise ValueError("frame 'footprint' needs the camera that rendered the images")

    def headings(self, depth_images: np.ndarray) -> np.ndarray:
        """Heading (rad, float32) of each image (B, 32, 32) or (B, 1024), in metres."""
        if self.kind == "world":
            return np.zeros(len(depth_images), dtype=np.float32)
        assert self.camera is not None
        return footprint_headings(depth_images, self.camera, self.table_margin)


def footprint_headings(depth_images: np.ndarray, cam: CameraConfig,
                       table_margin: float) -> np.ndarray:
    """`footprint_heading` of each image, all images at once.

    Each distinct image is read once: a shard repeats its images (an image per label, and a
    round object's rotations look alike: 878 distinct in the 8,608 rows of the default
    primitives shard). The hulls and rectangles of all distinct images are then found
    together, in numpy: a Qhull call per image cost ~0.5 ms, ten times the generator's own
    time for ten grasps of the image (docs/benchmarks.md)."""
    if len(depth_images) == 0:
        return np.zeros(0, dtype=np.float32)
    images = np.ascontiguousarray(depth_images).reshape(len(depth_images), -1)
    ids: dict[bytes, int] = {}  # an image's bytes -> its number, in order of first sight
    inverse = np.fromiter((ids.setdefault(row.tobytes(), len(ids)) for row in images),
                          dtype=np.int64, count=len(images))
    first = np.unique(inverse, return_index=True)[1]
    return _long_side_angles(images[first], cam, table_margin).astype(np.float32)[inverse]


def footprint_heading(depth: np.ndarray, cam: CameraConfig, table_margin: float) -> float:
    """Angle in [0, π) of the long side of the object's footprint; 0 without a footprint."""
    return float(footprint_headings(np.asarray(depth)[None], cam, table_margin)[0])


def _long_side_angles(depth: np.ndarray, cam: CameraConfig, table_margin: float
                      ) -> np.ndarray:
    """Long-side direction in [0, π) of the minimum-area rectangle around each image's
    object points (`object_points`, seen from above); 0 where they span no area.

    Rotating calipers: one side of that rectangle lies on a hull edge, so only the hull
    edges' directions are tried. Where two rectangles are as small (a mirror-symmetric
    footprint) or the smallest is a square, the choice between them rests on rounding and on
    the order of the hull's vertices; those images (5 % of the default primitives shard's,
    15 % of rendered test primitives') take their edges in the order of the per-image Qhull
    path (`_tied_angles`), so that every heading is the one earlier runs trained on."""
    if len(depth) < FEW_IMAGES:
        return _qhull_angles(depth, cam, table_margin)
    dirs, origin = ray_directions(cam), np.asarray(cam.pos, dtype=np.float64)
    metres = np.asarray(depth, dtype=np.float64)
    keep = object_mask(metres, cam, table_margin)
    # The pixels that show the object in some image (a third of them for rendered test
    # primitives, all for random images) are read once, in float32, to drop most of the
    # points; the hull is then found exactly, in float64, from the rest.
    seen = np.flatnonzero(keep.any(axis=0))
    pixels = slice(None) if len(seen) == keep.shape[1] else seen
    near, kept = np.asarray(depth[:, pixels], dtype=np.float32), keep[:, pixels]
    x = np.float32(origin[0]) + dirs[pixels, 0].astype(np.float32) * near
    y = np.float32(origin[1]) + dirs[pixels, 1].astype(np.float32) * near
    reach = float(np.abs(origin).max()) + float(np.float32(metres.max(initial=0.0)))  # |rays|: 1
    image, column = np.divmod(np.flatnonzero(kept & ~surely_inside_octagon(x, y, kept, reach)),
                              kept.shape[1])
    pixel = seen[column]
    along_ray = metres.reshape(-1)[image * metres.shape[1] + pixel]
    vertices, hull_image = convex_hulls(  # exactly object_points' x, y
        origin[0] + dirs[pixel, 0] * along_ray, origin[1] + dirs[pixel, 1] * along_ray, image,
        len(depth))
    angles, tied = _min_area_angles_by_size(vertices, hull_image, len(depth))
    if tied:
        images, exact = _tied_angles(depth, cam, table_margin, vertices, hull_image, tied)
        angles[images] = exact
    return angles


def _tied_angles(depth: np.ndarray, cam: CameraConfig, table_margin: float,
                 vertices: np.ndarray, hull_image: np.ndarray,
                 tied: dict[int, tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """The tied images (`_min_area_angles_by_size`) and their angles as the per-image Qhull
    path picks them.

    Each rectangle's area comes out the same, bit for bit, whichever vertex a hull starts
    from. So where one rectangle is the smallest, it is the pick; only where two or more are
    exactly as small (two thirds of the tied images: round footprints) does the order of the
    hull's edges decide, and Qhull gives only that order here (a Qhull call is ~0.1 ms; the
    rest of the per-image path as much again). Where Qhull's hull is not ours turned (it never
    was on the images checked), the angle is read off Qhull's hull, as the per-image path does."""
    images = np.array(sorted(tied), dtype=np.int64)
    angles, ordered = np.empty(len(images)), np.zeros(len(images), dtype=bool)
    for n, image in enumerate(images):
        area, angle = tied[int(image)]
        smallest = np.flatnonzero(area == area.min())
        angles[n], ordered[n] = angle[smallest[0]], len(smallest) > 1
    size = np.bincount(hull_image, minlength=len(depth))
    offset = np.cumsum(size) - size
    cycles = _qhull_cycles(depth[images[ordered]], cam, table_margin)
    for n, cycle in zip(np.flatnonzero(ordered), cycles, strict=True):
        image = images[n]
        area, angle = tied[int(image)]
        turned = _turn_to(vertices[offset[image]:offset[image] + size[image]], cycle)
        if turned is not None:
            angles[n] = angle[turned[np.argmin(area[turned])]]
        else:
            angles[n] = _hull_angle(cycle)
    return images, angles


def _turn_to(ours: np.ndarray, cycle: np.ndarray) -> np.ndarray | None:
    """The indices that turn hull `ours` (n, 2) into `cycle`, the same vertices from another
    start; None if `cycle` is not that."""
    if len(cycle) != len(ours) or len(ours) == 0:
        return None
    start = np.flatnonzero((ours[:, 0] == cycle[0, 0]) & (ours[:, 1] == cycle[0, 1]))
    if len(start) != 1:
        return None
    turned = (np.arange(len(ours)) + start[0]) % len(ours)
    return turned if np.array_equal(ours[turned], cycle) else None


def _qhull_cycles(depth: np.ndarray, cam: CameraConfig, table_margin: float
                  ) -> list[np.ndarray]:
    """`_qhull_cycle` of each image's object points."""
    points, kept = object_points(depth, cam, table_margin)
    return [_qhull_cycle(p[k, :2]) for p, k in zip(points, kept, strict=True)]


def _qhull_cycle(xy: np.ndarray) -> np.ndarray:
    """The hull vertices (n, 2) of points (N, 2) in Qhull's counter-clockwise order; none
    (0, 2) where they span no area."""
    if len(xy) < 3:
        return np.zeros((0, 2))
    try:
        return xy[ConvexHull(xy).vertices]
    except QhullError:  # collinear or coincident points
        return np.zeros((0, 2))


def _qhull_angles(depth: np.ndarray, cam: CameraConfig, table_margin: float) -> np.ndarray:
    """`_long_side_angles` image by image, each hull by Qhull."""
    return np.array([_hull_angle(c) for c in _qhull_cycles(depth, cam, table_margin)])


def _hull_angle(hull: np.ndarray) -> float:
    """`_long_side_angles` of one hull (n, 2) in Qhull's vertex order; 0 without one."""
    if len(hull) == 0:
        return 0.0
    edges = np.roll(hull, -1, axis=0) - hull
    candidates = np.arctan2(edges[:, 1], edges[:, 0]) % (np.pi / 2)
    c, s = np.cos(candidates), np.sin(candidates)
    along = hull @ np.stack([c, s])       # (hull points, candidates)
    across = hull @ np.stack([-s, c])
    length, width = np.ptp(along, axis=0), np.ptp(across, axis=0)
    best = int(np.argmin(length * width))
    angle = candidates[best] + (np.pi / 2 if width[best] > length[best] else 0.0)
    return float(angle % np.pi)


def _min_area_angles_by_size(vertices: np.ndarray, hull_image: np.ndarray, n_images: int
                             ) -> tuple[np.ndarray, dict[int, tuple[np.ndarray, np.ndarray]]]:
    """`_min_area_angles` of every image's hull (`convex_hulls`' output), the hulls padded in
    classes of similar vertex count (steps of √2) rather than all to the largest: the angles,
    and for each near-tie image its rectangles' areas and angles, edge by edge.

    The work is hulls × vertices²: a rendered sphere or lying cylinder has up to ~160 hull
    vertices where a box has 6–8, and padding all of 1,024 rendered test primitives to the
    largest was 13 times the work of each to its own size (2.1 M vertex pairs against 27.5 M)."""
    size = np.bincount(hull_image, minlength=n_images)
    size_class = np.ceil(2 * np.log2(np.maximum(size, 2))).astype(np.int64)
    angles = np.zeros(n_images)
    tied: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    rank = np.empty(n_images, dtype=np.int64)
    for c in np.unique(size_class):
        members = np.flatnonzero(size_class == c)
        rank[members] = np.arange(len(members))
        picked = size_class[hull_image] == c
        rects = _min_area_angles(*pad_by_group(vertices[picked], rank[hull_image[picked]],
                                               len(members)))
        angles[members] = rects.best
        for k in np.flatnonzero(rects.tie):
            n = size[members[k]]
            tied[int(members[k])] = rects.area[k, :n], rects.angle[k, :n]
    return angles, tied


class _Rectangles(NamedTuple):
    """The rectangles around hulls padded to H vertices (`_min_area_angles`)."""

    area: np.ndarray   # (B, H): on each hull edge's direction; inf past a hull's size
    angle: np.ndarray  # (B, H): its long side's angle in [0, π)
    best: np.ndarray   # (B,): the angle of the smallest, the first from edge 0; 0 without area
    tie: np.ndarray    # (B,): a near-tie (`TIE`): two rectangles as small, or a square


def _min_area_angles(hull: np.ndarray, size: np.ndarray) -> _Rectangles:
    """The rectangle on each hull edge's direction, the smallest's long-side angle, and
    whether the choice is a near-tie."""
    j = np.arange(hull.shape[1])[None]
    following = np.where(j + 1 < size[:, None], j + 1, 0)
    edges = np.take_along_axis(hull, following[..., None], axis=1) - hull
    candidates = np.arctan2(edges[..., 1], edges[..., 0]) % (np.pi / 2)    # (B, H)
    c, s = np.cos(candidates), np.sin(candidates)
    along = hull @ np.stack([c, s], axis=1)                               # (B, points, cands)
    across = hull @ np.stack([-s, c], axis=1)
    length, width = np.ptp(along, axis=1), np.ptp(across, axis=1)
    area = np.where(j < size[:, None], length * width, np.inf)
    angle = (candidates + np.where(width > length, np.pi / 2, 0.0)) % np.pi
    best = area.argmin(axis=1)[:, None]
    near = area <= area.min(axis=1, keepdims=True) * (1 + TIE)
    other = near & (candidates != np.take_along_axis(candidates, best, 1))
    length = np.take_along_axis(length, best, 1)[:, 0]
    width = np.take_along_axis(width, best, 1)[:, 0]
    tie = other.any(axis=1) | (np.abs(width - length) <= TIE * length)
    valid = size >= 3
    return _Rectangles(area, angle, np.where(valid, np.take_along_axis(angle, best, 1)[:, 0], 0.0),
                       valid & tie)


def turn_about_z(grasps: torch.Tensor, angle: torch.Tensor) -> torch.Tensor:
    """Grasps (N, 11) turned by `angle` (N,) about the world z axis through the origin.

    The same motion as the rotation augmentation applies to object and grasp together. The
    quaternion keeps qw >= 0, the form the networks use.
    """
    half = angle.to(grasps.dtype).unsqueeze(1) / 2
    cz, sz = torch.cos(half), torch.sin(half)
    c, s = torch.cos(2 * half), torch.sin(2 * half)
    x, y = grasps[:, 0:1], grasps[:, 1:2]
    position = torch.cat([c * x - s * y, s * x + c * y, grasps[:, 2:3]], dim=1)
    w, qx, qy, qz = grasps[:, 3:4], grasps[:, 4:5], grasps[:, 5:6], grasps[:, 6:7]
    quat = torch.cat([cz * w - sz * qz, cz * qx - sz * qy, cz * qy + sz * qx, cz * qz + sz * w],
                     dim=1)
    quat = torch.where(quat[:, :1] < 0, -quat, quat)
    return torch.cat([position, quat, grasps[:, 7:]], dim=1)


def half_turn_representative(grasps: torch.Tensor) -> torch.Tensor:
    """Each grasp, or its twin turned by π about the z axis: the one whose palm z axis has
    y >= 0 (train.<dataset>.symmetry: half_turn).

    On an object that looks the same after a half turn about its vertical axis, a grasp and
    its twin are the same grasp. The planner ranks such twins equally, so its top 2 for a box
    are often one grasp at two headings: two modes 180° apart, which the generator did not
    learn (its headings spread uniformly). One representative per pair leaves one mode: boxes
    alone went from 14% to 65% in the footprint frame, though all shapes together did worse
    (docs/gan.md). The palm z axis is horizontal in every planner grasp (and in the footprint
    frame of a box, never along x), so the choice is well defined there.
    """
    w, x, y, z = grasps[:, 3], grasps[:, 4], grasps[:, 5], grasps[:, 6]
    palm_z_y = 2.0 * (y * z - w * x)  # row 1, column 2 of the rotation matrix
    twin = turn_about_z(grasps, torch.full_like(w, torch.pi))
    return torch.where((palm_z_y < 0).unsqueeze(1), twin, grasps)
