"""Rotation augmentation: each object-grasp pair at N yaws about world z, depth re-rendered.

Rotating the object by θ maps a grasp (p, q) to (Rz(θ) p, qz(θ) ⊗ q). The depth image is
re-rendered for the rotated object, never rotated as an image: the camera is not overhead.

The N yaws of an object are evenly spaced, 2π/N apart; with `phase: random` the whole set is
turned by a seeded per-object offset in [0, 2π/N). With the same N yaws for every object
(`phase: zero`) the training set holds boxes at 16 headings only, 22.5° apart (8 distinct
under the box's half-turn symmetry), while a test box may sit 11° from all of them. (Within
3 minutes of training the random phase made no measurable difference to the GAN, whose box
grasps ignore the yaw altogether: docs/gan.md.)
"""

from __future__ import annotations

import zlib

import numpy as np
import pandas as pd

from graspwgan.core.grasp import grasp_type_index, rotate_grasps_about_z
from graspwgan.core.params import AugmentConfig, CameraConfig
from graspwgan.core.progress import track
from graspwgan.data.shards import ShardRows, pushes_codes
from graspwgan.scene.depth import DepthRenderer
from graspwgan.scene.spec import PrimitiveObject


def rotation_angles(n: int, offset: float = 0.0) -> np.ndarray:
    """N yaws spaced uniformly over [-π, π), all turned by `offset` (wrapped into [-π, π))."""
    return (np.arange(n) * (2 * np.pi / n) + offset) % (2 * np.pi) - np.pi


def object_phase(object_id: str, n: int, cfg: AugmentConfig) -> float:
    """The offset of an object's yaw set: seeded by (seed, object id), so independent of the
    order and number of objects; 0 with `phase: zero`."""
    if cfg.phase == "zero":
        return 0.0
    rng = np.random.default_rng([cfg.seed, zlib.crc32(object_id.encode())])
    return float(rng.uniform(0.0, 2 * np.pi / n))


def labels_by_object(labels: pd.DataFrame) -> dict[str, tuple[np.ndarray, str, np.ndarray]]:
    """Grasps (K, 11), labeller name and pushes outcomes (K,) (`pushes_codes`) of each object
    in a labels table, by object id."""
    out: dict[str, tuple[np.ndarray, str, np.ndarray]] = {}
    for object_id, group in labels.sort_values(["object_id", "rank"]).groupby("object_id"):
        grasps = np.stack([np.asarray(g, dtype=np.float64) for g in group["grasp"]])
        pushes = pushes_codes(group["pushes"] if "pushes" in group else [None] * len(group))
        out[str(object_id)] = (grasps, str(group["source"].iloc[0]), pushes)
    return out


def augment_objects(objects: list[PrimitiveObject], labels: pd.DataFrame, cam: CameraConfig,
                    cfg: AugmentConfig, dataset: str, progress: bool = True) -> ShardRows:
    """Shard rows for every labelled object × rotation × grasp, in object order."""
    by_object = labels_by_object(labels)
    labelled = [o for o in objects if o.object_id in by_object]
    renderer = DepthRenderer(cam)
    ids, rots, angles, depths, grasps, sources, pushes = [], [], [], [], [], [], []
    for obj in track(labelled, f"augment {dataset}", total=len(labelled), enabled=progress):
        yaws = rotation_angles(cfg.rotations, object_phase(obj.object_id, cfg.rotations, cfg))
        images = renderer.render_rotations(obj, yaws).reshape(len(yaws), -1)
        base, source, base_pushes = by_object[obj.object_id]
        for r, yaw in enumerate(yaws):
            rotated = rotate_grasps_about_z(base, float(yaw))
            k = len(rotated)
            ids += [obj.object_id] * k
            sources += [source] * k
            rots.append(np.full(k, r, dtype=np.int16))
            angles.append(np.full(k, yaw, dtype=np.float32))
            depths.append(np.repeat(images[r : r + 1], k, axis=0))
            grasps.append(rotated.astype(np.float32))
            pushes.append(base_pushes)
    if not ids:
        raise ValueError(f"no labelled objects to augment for dataset {dataset!r}")
    grasp_arr = np.concatenate(grasps)
    return ShardRows(
        object_id=ids, dataset=[dataset] * len(ids), rotation=np.concatenate(rots),
        angle=np.concatenate(angles), depth=np.concatenate(depths), grasp=grasp_arr,
        grasp_type=grasp_type_index(grasp_arr).astype(np.int8), source=sources,
        pushes=np.concatenate(pushes),
    )
