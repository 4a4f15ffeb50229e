"""GPD-style grasp candidates (after ten Pas, Gualtieri, Saenko & Platt, IJRR 2017), in numpy.

The discriminative baseline samples candidates this way and ranks them (the ranker is
separate). Steps, as in GPD's candidate generation:

1. Point cloud: depth views of the object (the params camera plus `extra_views` copies of it
   turned about the vertical axis through its look-at point), ray cast on the simulator's own
   scene, back-projected, table points removed, voxel-downsampled.
2. Local frames: surface normal from PCA of the k nearest points (oriented towards the camera
   that saw the point) and the principal curvature axis from the neighbours' normals (the
   direction along which the normals do not change: a cylinder's axis).
3. Hand search at each sampled point: the hand axis is the curvature axis; the approach
   direction is the inward normal turned about that axis by `n_rotations` angles in
   [-90°, 90°]; for each, slide the hand along its closing axis (`n_offsets`) and along its
   approach (`n_depths`). A placement is kept when neither finger nor the hand's base contains a
   cloud point, no part of it is below the table, and the closing region between the fingers
   holds at least `min_points` points. Of the free placements, the deepest approach, then the
   middle offset is taken (GPD's choice).
4. Antipodal score: the points at the two jaws' sides of the closing region (within
   `contact_band` of the extreme points along the closing axis) must have normals inside the
   friction cone (half-angle atan(`friction`)) of the closing axis, pointing at the jaw. Each
   point scores its margin (cos angle − cos half-angle) / (1 − cos half-angle), clipped to
   [0, 1]: 1 on the axis, 0 at the cone's edge or outside; a jaw's score is the mean over its
   points and score = sqrt(jaw 1 × jaw 2), in [0, 1] (0: not antipodal).

Hand frame of a candidate (columns of `rotation`): x = approach (towards the object),
y = closing axis (from jaw 1 to jaw 2), z = hand axis. `position` is the grasp centre: midway
between the jaw contacts, at their depth.

Shadow conversion (`to_shadow_grasps`): one fixed transform to an all_finger_precision grasp.
The Shadow pinch closes along the thumb–fingers line, which lies in the palm's x–z plane at an
angle β from palm +x and meets at palm-frame point m; both depend on the aperture and are read
from the hand model by `graspwgan.baselines.planner.grip_profile` (the same measurement the
planner uses).
The palm is placed so that palm −Y (out of the palm) is the approach direction, the pinch line
is the closing axis, and m(w) lies on the grasp centre, for w = width + `pinch_pad`; of the two
signs of the closing axis the one that points the forearm (palm −Z) most upward is used.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from graspwgan.baselines.planner import grip_profile
from graspwgan.core.grasp import GRASP_TYPES, make_grasp
from graspwgan.core.params import CameraConfig, GpdConfig
from graspwgan.core.rotations import mat_to_quat, quat_conj, quat_to_mat, rot_z, rotate_vec
from graspwgan.scene.depth import DepthRenderer, ray_directions
from graspwgan.scene.spec import SceneObject
from graspwgan.sim.hand import free_hand

SHADOW_TYPE = GRASP_TYPES.index("all_finger_precision")




@dataclass(frozen=True)
class GpdCandidates:
    """Parallel-jaw candidates, best score first (N may be 0)."""

    position: np.ndarray  # (N, 3) grasp centre, world
    rotation: np.ndarray  # (N, 3, 3) columns: approach, closing axis, hand axis
    width: np.ndarray  # (N,) object width between the jaw contacts
    score: np.ndarray  # (N,) antipodal score in [0, 1]
    contacts: np.ndarray  # (N, 2, 3) mean contact point at jaw 1 and jaw 2

    def __len__(self) -> int:
        return len(self.score)

    def take(self, index: np.ndarray) -> GpdCandidates:
        """The candidates selected by a boolean mask or index array."""
        return GpdCandidates(self.position[index], self.rotation[index], self.width[index],
                             self.score[index], self.contacts[index])


# -- point cloud ---------------------------------------------------------------------------

def view_cameras(cam: CameraConfig, cfg: GpdConfig) -> list[CameraConfig]:
    """The params camera at cloud resolution, and `extra_views` copies turned about z."""
    base = dataclasses.replace(cam, width=cfg.cloud_resolution, height=cfg.cloud_resolution)
    look = np.asarray(cam.lookat, dtype=np.float64)
    out = []
    for k in range(cfg.extra_views + 1):
        rel = rot_z(2 * np.pi * k / (cfg.extra_views + 1)) @ (np.asarray(cam.pos) - look)
        out.append(dataclasses.replace(base, pos=tuple((look + rel).tolist())))
    return out


def point_cloud(obj: SceneObject, cam: CameraConfig, cfg: GpdConfig
                ) -> tuple[np.ndarray, np.ndarray]:
    """Object points (N, 3) from all views, and for each the position of the camera that saw
    it (to orient normals). Table points and misses are dropped; voxel-downsampled."""
    points, eyes = [], []
    for view in view_cameras(cam, cfg):
        depth = DepthRenderer(view).render_rotations(obj, np.array([0.0]))[0].ravel()
        pts = np.asarray(view.pos) + depth[:, None] * ray_directions(view)
        keep = (depth < view.far - 1e-6) & (pts[:, 2] > cfg.table_margin)
        points.append(pts[keep])
        eyes.append(np.broadcast_to(np.asarray(view.pos, dtype=np.float64), pts[keep].shape))
    pts, eye = np.concatenate(points), np.concatenate(eyes)
    _, first = np.unique(np.floor(pts / cfg.voxel_size).astype(np.int64), axis=0,
                         return_index=True)
    return pts[np.sort(first)], eye[np.sort(first)]


def normals_and_axes(points: np.ndarray, eyes: np.ndarray, cfg: GpdConfig
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Outward unit normals (PCA of k neighbours) and principal curvature axes per point."""
    tree = cKDTree(points)
    k = min(cfg.normal_neighbors, len(points))
    _, idx = tree.query(points, k=k)
    nb = points[idx] - points[idx].mean(axis=1, keepdims=True)
    _, vecs = np.linalg.eigh(np.einsum("nki,nkj->nij", nb, nb))
    normals = vecs[:, :, 0]
    flip = np.einsum("ni,ni->n", normals, eyes - points) < 0
    normals[flip] *= -1
    k = min(cfg.curvature_neighbors, len(points))
    _, idx = tree.query(points, k=k)
    nn = normals[idx]
    _, vecs = np.linalg.eigh(np.einsum("nki,nkj->nij", nn, nn))
    axes = vecs[:, :, 0]  # the direction the normals vary least along
    axes -= np.einsum("ni,ni->n", axes, normals)[:, None] * normals
    axes /= np.linalg.norm(axes, axis=1, keepdims=True) + 1e-12
    return normals, axes


# -- hand search ---------------------------------------------------------------------------

def _frames(normal: np.ndarray, axis: np.ndarray, cfg: GpdConfig) -> np.ndarray:
    """Hand rotations (S*R, 3, 3) at one point: the hand axis is the curvature axis spun about
    the normal by `n_spins` angles in [0°, 180°) (on flat or round patches the curvature axis
    is ill-defined, so one axis would fix the closing direction by chance); the approach is the
    inward normal turned about the hand axis by `n_rotations` angles evenly spaced in
    (−90°, 90°) (an odd count includes the straight-in approach)."""
    binormal0 = np.cross(axis, normal)
    spins = np.arange(cfg.n_spins) * np.pi / cfg.n_spins
    r = cfg.n_rotations
    angles = np.linspace(-np.pi / 2, np.pi / 2, r + 2)[1:-1] if r > 1 else np.zeros(1)
    out = []
    for phi in spins:
        ax = np.cos(phi) * axis + np.sin(phi) * binormal0
        binormal = np.cross(ax, normal)
        approach = -(np.cos(angles)[:, None] * normal + np.sin(angles)[:, None] * binormal)
        closing = np.cross(ax, approach)
        out.append(np.stack([approach, closing, np.broadcast_to(ax, approach.shape)], axis=-1))
    return np.concatenate(out)


def _intervals(cfg: GpdConfig, y0: np.ndarray, x0: np.ndarray
               ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per hand part: x-intervals (D, 2) over base depths x0 and y-intervals (O, 2) over
    closing offsets y0, in the hand frame (all parts span |z| <= hand_height / 2)."""
    hod, fw, d = cfg.outer_diameter / 2, cfg.finger_width, cfg.hand_depth
    fingers_x = np.stack([x0, x0 + d], -1)
    return {
        "finger1": (fingers_x, np.stack([y0 - hod, y0 - hod + fw], -1)),
        "finger2": (fingers_x, np.stack([y0 + hod - fw, y0 + hod], -1)),
        "base": (np.stack([x0 - cfg.base_depth, x0], -1), np.stack([y0 - hod, y0 + hod], -1)),
        "closing": (fingers_x, np.stack([y0 - hod + fw, y0 + hod - fw], -1)),
    }


def _counts(local: np.ndarray, xs: np.ndarray, ys: np.ndarray, half_h: float) -> np.ndarray:
    """(R, O, D) cloud points inside each box: box membership factorises into x (depends on
    depth), y (on offset) and z, so the count is a batched matrix product."""
    x, y, z = local[..., 0], local[..., 1], local[..., 2]
    in_z = np.abs(z) <= half_h
    in_x = ((x[:, None, :] >= xs[None, :, :1]) & (x[:, None, :] <= xs[None, :, 1:])
            & in_z[:, None, :])  # (R, D, K)
    in_y = (y[:, None, :] >= ys[None, :, :1]) & (y[:, None, :] <= ys[None, :, 1:])  # (R, O, K)
    return np.matmul(in_y.astype(np.float32), in_x.astype(np.float32).transpose(0, 2, 1))


def _above_table(rots: np.ndarray, origin: np.ndarray,
                 parts: dict[str, tuple[np.ndarray, np.ndarray]], cfg: GpdConfig
                 ) -> np.ndarray:
    """(R, O, D) whether every corner of the fingers and base is above the table plane."""
    half_h = cfg.hand_height / 2
    ok = None
    for name in ("finger1", "finger2", "base"):
        xs, ys = parts[name]
        rz = rots[:, 2, :]  # world z of the hand axes
        low = (np.minimum(rz[:, None, None, 0] * xs[None, None, :, 0],
                          rz[:, None, None, 0] * xs[None, None, :, 1])
               + np.minimum(rz[:, None, 1, None] * ys[None, :, 0, None],
                            rz[:, None, 1, None] * ys[None, :, 1, None])
               - np.abs(rz[:, None, None, 2]) * half_h)
        above = origin[2] + low > cfg.table_clearance
        ok = above if ok is None else ok & above
    return ok


def search_point(p: np.ndarray, normal: np.ndarray, axis: np.ndarray, cloud: np.ndarray,
                 cloud_normals: np.ndarray, cfg: GpdConfig) -> list[tuple]:
    """Free hand placements at one sample point: (rotation, centre, width, score, contacts)."""
    rots = _frames(normal, axis, cfg)
    local = np.einsum("rji,kj->rki", rots, cloud - p)  # (R, K, 3) in each hand frame
    half_w = cfg.aperture / 2
    y0 = np.linspace(-half_w, half_w, cfg.n_offsets) if cfg.n_offsets > 1 else np.zeros(1)
    x0 = np.linspace(-cfg.hand_depth, cfg.hand_depth, cfg.n_depths)
    parts = _intervals(cfg, y0, x0)
    half_h = cfg.hand_height / 2
    n = {name: _counts(local, xs, ys, half_h) for name, (xs, ys) in parts.items()}
    collide = (n["finger1"] + n["finger2"] + n["base"]) > 0
    free = ~collide & (n["closing"] >= cfg.min_points) & _above_table(rots, p, parts, cfg)
    out = []
    for r in np.flatnonzero(free.any(axis=(1, 2))):
        depth = np.flatnonzero(free[r].any(axis=0)).max()  # deepest approach
        offsets = np.flatnonzero(free[r, :, depth])
        o = offsets[len(offsets) // 2]  # the middle of the free offsets
        (x_lo, x_hi), (y_lo, y_hi) = parts["closing"][0][depth], parts["closing"][1][o]
        q = local[r]
        inside = ((q[:, 0] >= x_lo) & (q[:, 0] <= x_hi) & (q[:, 1] >= y_lo) & (q[:, 1] <= y_hi)
                  & (np.abs(q[:, 2]) <= half_h))
        out.append(_antipodal(p, rots[r], q[inside], cloud_normals[inside], cfg))
    return out


def _antipodal(p: np.ndarray, rot: np.ndarray, pts: np.ndarray, normals: np.ndarray,
               cfg: GpdConfig) -> tuple:
    """Score one placement from the closing-region points (hand frame) and their normals."""
    n_local = normals @ rot  # world normals into the hand frame
    cos_cone = np.cos(np.arctan(cfg.friction))
    y = pts[:, 1]
    side1, side2 = y <= y.min() + cfg.contact_band, y >= y.max() - cfg.contact_band
    # graded cone margin: 1 when a normal is on the closing axis, 0 at the cone's edge or out
    ok1 = np.mean(np.clip((-n_local[side1, 1] - cos_cone) / (1 - cos_cone), 0, 1))  # jaw 1: −y
    ok2 = np.mean(np.clip((n_local[side2, 1] - cos_cone) / (1 - cos_cone), 0, 1))
    c1, c2 = pts[side1].mean(axis=0), pts[side2].mean(axis=0)
    centre_local = np.array([(c1[0] + c2[0]) / 2, (y.min() + y.max()) / 2, pts[:, 2].mean()])
    centre = p + rot @ centre_local
    contacts = np.stack([p + rot @ c1, p + rot @ c2])
    return rot, centre, float(y.max() - y.min()), float(np.sqrt(ok1 * ok2)), contacts


def sample_candidates(obj: SceneObject, cam_cfg: CameraConfig, gpd_cfg: GpdConfig,
                      rng: np.random.Generator) -> GpdCandidates:
    """GPD-style parallel-jaw candidates on `obj` at rest (yaw 0), best score first."""
    cloud, eyes = point_cloud(obj, cam_cfg, gpd_cfg)
    if len(cloud) < gpd_cfg.min_points:
        return _empty()
    normals, axes = normals_and_axes(cloud, eyes, gpd_cfg)
    picks = rng.choice(len(cloud), size=min(gpd_cfg.n_samples, len(cloud)), replace=False)
    tree = cKDTree(cloud)
    reach = float(np.linalg.norm([gpd_cfg.outer_diameter / 2, 2 * gpd_cfg.hand_depth
                                  + gpd_cfg.base_depth, gpd_cfg.hand_height / 2]))
    found = []
    for i in picks:
        near = np.asarray(tree.query_ball_point(cloud[i], reach), dtype=np.int64)
        found += search_point(cloud[i], normals[i], axes[i], cloud[near], normals[near], gpd_cfg)
    found = [f for f in found if f[3] >= gpd_cfg.min_score]
    if not found:
        return _empty()
    found.sort(key=lambda f: -f[3])
    found = found[: gpd_cfg.max_candidates]
    return GpdCandidates(
        position=np.array([f[1] for f in found]), rotation=np.array([f[0] for f in found]),
        width=np.array([f[2] for f in found]), score=np.array([f[3] for f in found]),
        contacts=np.array([f[4] for f in found]),
    )


def _empty() -> GpdCandidates:
    return GpdCandidates(np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros(0), np.zeros(0),
                         np.zeros((0, 2, 3)))


# -- Shadow conversion ---------------------------------------------------------------------

def palm_rotation(approach: np.ndarray, closing: np.ndarray, beta: float) -> np.ndarray:
    """Palm rotation with palm −Y = `approach` and the palm x–z direction at angle `beta`
    (from +x towards +z) along `closing`."""
    y = -approach / np.linalg.norm(approach)
    x0 = closing - (closing @ y) * y
    x0 /= np.linalg.norm(x0)
    z0 = np.cross(x0, y)
    x = np.cos(beta) * x0 - np.sin(beta) * z0
    z = np.sin(beta) * x0 + np.cos(beta) * z0
    return np.column_stack([x, y, z])


def to_shadow_grasps(cands: GpdCandidates, gpd_cfg: GpdConfig) -> np.ndarray:
    """Each candidate as an all_finger_precision Shadow grasp, (N, 11) (see module docstring).

    Widths beyond the hand's widest pre-grasp opening use that opening (the fingers still
    close from it), so every candidate maps to a grasp."""
    profile = grip_profile(SHADOW_TYPE, gpd_cfg.profile_timestep, gpd_cfg.profile_time,
                           gpd_cfg.profile_servos)
    widest = float(profile.aperture[0])
    out = np.zeros((len(cands), len(GRASP_TYPES) + 7))
    for i in range(len(cands)):
        mid, beta = profile.at_width(min(cands.width[i] + gpd_cfg.pinch_pad, widest))
        approach, closing = cands.rotation[i][:, 0], cands.rotation[i][:, 1]
        options = [palm_rotation(approach, s * closing, beta) for s in (1.0, -1.0)]
        rot = max(options, key=lambda r: -r[2, 2])  # forearm (palm −Z) most upward
        out[i] = make_grasp(cands.position[i] - rot @ mid, mat_to_quat(rot), SHADOW_TYPE)
    return out


@functools.cache
def hand_points_in_palm(grasp_type: int = SHADOW_TYPE) -> np.ndarray:
    """Corners (P, 3) of the bounding boxes of the Shadow hand's collision geoms in the palm
    frame, in the pre-grasp posture of `grasp_type`: a conservative outline of the real hand
    (the parallel-jaw model knows nothing of the thumb, the other fingers or the forearm)."""
    m, d, ix = free_hand(grasp_type)
    geoms = ix.hand_geoms[(m.geom_contype[ix.hand_geoms] | m.geom_conaffinity[ix.hand_geoms]) > 0]
    signs = np.stack(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij"), -1).reshape(-1, 3)
    corners = []
    for g in geoms:
        centre, half = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
        local = centre + signs * half
        world = d.geom_xpos[g] + local @ d.geom_xmat[g].reshape(3, 3).T
        corners.append(world)
    rel = np.concatenate(corners) - d.xpos[ix.palm_body]
    return rotate_vec(quat_conj(d.xquat[ix.palm_body]), rel)


def hand_lowest_point(grasps: np.ndarray) -> np.ndarray:
    """Height (N,) of the lowest hand-geom box corner for each Shadow grasp in its pre-grasp
    posture; below `gpd.shadow_table_clearance` the hand would start inside the table, so a
    sampler can drop the grasp before simulating it."""
    if len(grasps) == 0:
        return np.zeros(0)
    pts = hand_points_in_palm(int(np.argmax(grasps[0, 7:])))
    rot = quat_to_mat(grasps[:, 3:7])
    z = grasps[:, 2:3] + np.einsum("nj,pj->np", rot[:, 2, :], pts)
    return z.min(axis=1)


def shadow_candidates(obj: SceneObject, cam_cfg: CameraConfig, gpd_cfg: GpdConfig,
                      rng: np.random.Generator) -> tuple[GpdCandidates, np.ndarray]:
    """GPD candidates and their Shadow grasps (aligned, best score first), without those whose
    Shadow hand would start below the table (`hand_lowest_point`). What a sample-and-rank
    sampler simulates or ranks."""
    cands = sample_candidates(obj, cam_cfg, gpd_cfg, rng)
    grasps = to_shadow_grasps(cands, gpd_cfg)
    keep = hand_lowest_point(grasps) >= gpd_cfg.shadow_table_clearance
    return cands.take(keep), grasps[keep]
