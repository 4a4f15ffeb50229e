"""Stage sample_ycb's library: simulated GPD-style candidates and depth images per YCB object.

For every object (train and test) the GPD-style sampler
(`graspwgan.baselines.gpd.shadow_candidates`) proposes Shadow all-finger-precision grasps; up
to `candidates_per_object` of them, a seeded uniform subset of all the sampler offers (so the
ranker learns on the same distribution it ranks at evaluation time, not only on the sampler's
top scores), are simulated for their success label. Seeds are per object (`object_rng`), so the
result does not depend on the order of objects or on the worker count.

The objects' depth images are rendered at `image_rotations` yaws 2πk/n, k = 0 first (the yaw
the candidates were sampled at). Turning an object and its grasps together about world z is an
exact symmetry of the trial (gravity and the table plane are invariant), so the ranker trains
on every (candidate, yaw) pair with the grasp rotated and the image re-rendered.
"""

from __future__ import annotations

import dataclasses
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from graspwgan.baselines.gpd import shadow_candidates
from graspwgan.core.atomic import atomic_file
from graspwgan.core.grasp import rotate_grasps_about_z
from graspwgan.core.params import CameraConfig, GpdConfig, Params, SampleYcbConfig
from graspwgan.core.progress import track
from graspwgan.core.rotations import rot_z
from graspwgan.scene.depth import DepthRenderer
from graspwgan.scene.spec import MeshObject
from graspwgan.sim.engine import evaluate_trials

CANDIDATE_COLUMNS = ["object_id", "split", "candidate", "grasp", "gpd_score", "width",
                     "success", "reason"]




def object_rng(seed: int, object_id: str, stream: int = 0) -> np.random.Generator:
    """A generator that depends only on (seed, object, stream), never on processing order."""
    return np.random.default_rng([seed, zlib.crc32(object_id.encode()), stream])


def image_angles(n: int) -> np.ndarray:
    """Yaws 2πk/n, k = 0..n-1: the first is 0, the yaw candidates are sampled at."""
    return 2 * np.pi * np.arange(n) / n


def camera_turned(cam: CameraConfig, yaw: float) -> CameraConfig:
    """`cam` turned by `yaw` about world z (through the origin)."""
    rz = rot_z(yaw)
    return dataclasses.replace(cam, pos=tuple((rz @ np.asarray(cam.pos)).tolist()),
                               lookat=tuple((rz @ np.asarray(cam.lookat)).tolist()))


def candidates_at_yaw(obj: MeshObject, yaw: float, cam: CameraConfig, gpd_cfg: GpdConfig,
                      rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """GPD Shadow grasps (N, 11), scores and widths for `obj` turned by `yaw`, as seen by `cam`.

    The sampler only sees an object at yaw 0; the object turned by θ seen from `cam` is the
    object at yaw 0 seen from `cam` turned by −θ, with everything then turned back by θ."""
    cands, grasps = shadow_candidates(obj, camera_turned(cam, -yaw), gpd_cfg, rng)
    return rotate_grasps_about_z(grasps, yaw), cands.score, cands.width


def pick_subset(n_available: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """Sorted indices of a uniform subset of at most `n` of `n_available` candidates."""
    if n_available <= n:
        return np.arange(n_available)
    return np.sort(rng.choice(n_available, size=n, replace=False))


def object_candidates(obj: MeshObject, split: str, cam: CameraConfig, gpd_cfg: GpdConfig,
                      cfg: SampleYcbConfig) -> pd.DataFrame:
    """The (unsimulated) candidate rows of one object at yaw 0."""
    rng = object_rng(cfg.seed, obj.object_id)
    grasps, score, width = candidates_at_yaw(obj, 0.0, cam, gpd_cfg, rng)
    keep = pick_subset(len(grasps), cfg.candidates_per_object, rng)
    return pd.DataFrame({
        "object_id": obj.object_id, "split": split, "candidate": keep.astype(np.int32),
        "grasp": list(grasps[keep]), "gpd_score": score[keep], "width": width[keep],
    })


def sample_ycb(objects: list[MeshObject], splits: list[str], params: Params,
               progress: bool = True) -> tuple[pd.DataFrame, np.ndarray]:
    """Simulated candidates of every object (table `CANDIDATE_COLUMNS`) and the depth images
    (objects, image_rotations, H, W) at `image_angles` (params sections: sample_ycb, camera,
    gpd, simulation, hand)."""
    cfg, cam, gpd_cfg = params.sample_ycb, params.camera, params.gpd
    frames, images = [], []
    renderer = DepthRenderer(cam)
    angles = image_angles(cfg.image_rotations)
    pairs = list(zip(objects, splits, strict=True))
    for obj, split in track(pairs, "sample_ycb candidates", total=len(pairs), enabled=progress):
        frames.append(object_candidates(obj, split, cam, gpd_cfg, cfg))
        images.append(renderer.render_rotations(obj, angles))
    table = with_outcomes(pd.concat(frames, ignore_index=True), objects, params.simulation,
                          params.hand, progress)
    return table[CANDIDATE_COLUMNS], np.stack(images)


def with_outcomes(table: pd.DataFrame, objects: list[MeshObject], sim_cfg, hand_cfg,
                  progress: bool = True) -> pd.DataFrame:
    """`table` (object_id, grasp at yaw 0) with each row's simulated `success` and `reason`,
    its grasps as lists for Parquet."""
    by_id = {o.object_id: o for o in objects}
    sim = evaluate_trials([by_id[i] for i in table["object_id"]], np.stack(table["grasp"]),
                          None, sim_cfg, hand_cfg, progress=progress)
    table["success"] = sim["success"].to_numpy(bool)
    table["reason"] = sim["reason"].to_numpy(object)
    table["grasp"] = table["grasp"].map(lambda g: np.asarray(g, np.float64).tolist())
    return table


@dataclass(frozen=True)
class YcbImages:
    """Depth images of the YCB objects: `depth[i, k]` is object `object_ids[i]` at `angles[k]`."""

    object_ids: list[str]
    angles: np.ndarray
    depth: np.ndarray

    def of(self, object_id: str) -> np.ndarray:
        """(rotations, H, W) images of one object."""
        try:
            return self.depth[self.object_ids.index(object_id)]
        except ValueError:
            raise KeyError(f"no depth images for object {object_id!r}") from None


def write_images(images: YcbImages, path: str | Path) -> None:
    """One .npz (not a file per image: DVC is slow with many small files), atomically."""
    with atomic_file(path) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, object_id=np.array(images.object_ids), angle=images.angles,
                            depth=images.depth.astype(np.float32))


def read_images(path: str | Path) -> YcbImages:
    """The images written by `write_images`, with an error naming a missing file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"YCB depth images not found at {path}: run sample_ycb")
    with np.load(path) as data:
        return YcbImages([str(s) for s in data["object_id"]], data["angle"], data["depth"])


def rotated_examples(candidates: pd.DataFrame, images: YcbImages
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(depth (M, H*W), grasp (M, 11), label (M,)) for every candidate at every image yaw."""
    depth, grasps, labels = [], [], []
    for object_id, group in candidates.groupby("object_id", sort=True):
        base = np.stack(group["grasp"].map(np.asarray).to_numpy())
        imgs = images.of(str(object_id))
        for k, angle in enumerate(images.angles):
            grasps.append(rotate_grasps_about_z(base, float(angle)))
            depth.append(np.repeat(imgs[k].reshape(1, -1), len(base), axis=0))
            labels.append(group["success"].to_numpy(bool))
    return np.concatenate(depth), np.concatenate(grasps), np.concatenate(labels)
