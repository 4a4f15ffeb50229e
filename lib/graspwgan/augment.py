"""Rotation augmentation: each object-grasp pair at N yaws about world z, depth re-rendered.

Rotating the object by θ maps a grasp (p, q) to (Rz(θ) p, qz(θ) ⊗ q). The depth image is
re-rendered for the rotated object, never rotated as an image: the camera is not overhead.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from graspwgan.config import bounded
from graspwgan.depth import CameraConfig, DepthRenderer
from graspwgan.grasp import grasp_type_index, rotate_grasps_about_z
from graspwgan.progress import track
from graspwgan.scene import PrimitiveObject
from graspwgan.shards import ShardRows


@dataclass(frozen=True)
class AugmentConfig:
    rotations: int = field(metadata=bounded(ge=1, le=32767))
    rows_per_shard: int = field(metadata=bounded(ge=1))


def rotation_angles(n: int) -> np.ndarray:
    """N yaws spaced uniformly over [-π, π)."""
    return -np.pi + 2 * np.pi * np.arange(n) / n


def labels_by_object(labels: pd.DataFrame) -> dict[str, tuple[np.ndarray, str]]:
    """Grasps (K, 11) and labeller name of each object in a labels table, by object id."""
    out: dict[str, tuple[np.ndarray, str]] = {}
    for object_id, group in labels.sort_values(["object_id", "rank"]).groupby("object_id"):
        grasps = np.stack([np.asarray(g, dtype=np.float64) for g in group["grasp"]])
        out[str(object_id)] = (grasps, str(group["source"].iloc[0]))
    return out


def augment_objects(objects: list[PrimitiveObject], labels: pd.DataFrame, cam: CameraConfig,
                    cfg: AugmentConfig, dataset: str, progress: bool = True) -> ShardRows:
    """Shard rows for every labelled object × rotation × grasp, in object order."""
    by_object = labels_by_object(labels)
    labelled = [o for o in objects if o.object_id in by_object]
    yaws = rotation_angles(cfg.rotations)
    renderer = DepthRenderer(cam)
    ids, rots, angles, depths, grasps, sources = [], [], [], [], [], []
    for obj in track(labelled, f"augment {dataset}", total=len(labelled), enabled=progress):
        images = renderer.render_rotations(obj, yaws).reshape(len(yaws), -1)
        base, source = by_object[obj.object_id]
        for r, yaw in enumerate(yaws):
            rotated = rotate_grasps_about_z(base, float(yaw))
            k = len(rotated)
            ids += [obj.object_id] * k
            sources += [source] * k
            rots.append(np.full(k, r, dtype=np.int16))
            angles.append(np.full(k, yaw, dtype=np.float32))
            depths.append(np.repeat(images[r : r + 1], k, axis=0))
            grasps.append(rotated.astype(np.float32))
    if not ids:
        raise ValueError(f"no labelled objects to augment for dataset {dataset!r}")
    grasp_arr = np.concatenate(grasps)
    return ShardRows(
        object_id=ids, dataset=[dataset] * len(ids), rotation=np.concatenate(rots),
        angle=np.concatenate(angles), depth=np.concatenate(depths), grasp=grasp_arr,
        grasp_type=grasp_type_index(grasp_arr).astype(np.int8), source=sources,
    )
