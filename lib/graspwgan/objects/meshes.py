"""Mesh objects for simulation: load and clean, decompose into convex parts, find a rest pose.

Why each step exists:

- Cleaning: scanned meshes (YCB google_16k) have vertices split at UV seams, a few NaN
  normals and small holes. We keep only positions and faces (normals are recomputed, so NaN
  normals in the file are ignored), weld vertices, drop degenerate and duplicate faces and fix
  the winding. A bounding box outside [`min_extent`, `max_extent`] is a unit error (mm files
  read as metres, or the reverse) and is rejected rather than silently rescaled.
- Convex decomposition (CoACD): MuJoCo collides a mesh geom by its convex hull, so a mug or a
  banana needs several convex parts. CoACD is slow (seconds per mesh), so results are cached
  by the mesh's content hash and the decomposition parameters. If CoACD fails, the convex hull
  is used and a warning says so.
- Rest pose: candidate orientations from trimesh's quasi-static `compute_stable_poses` are
  dropped onto the table in MuJoCo; the most probable one that stays put (tilts less than
  `max_tilt_deg` while settling) is kept, in its settled pose, re-centred at x = y = 0.
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import asdict, dataclass
from pathlib import Path

import mujoco
import numpy as np
import trimesh

from graspwgan.core.atomic import atomic_file
from graspwgan.core.errors import MeshError
from graspwgan.core.params import DecompositionConfig, RestConfig

log = logging.getLogger(__name__)








@dataclass(frozen=True)
class ConvexParts:
    """Convex parts of one mesh (all in the same frame)."""

    vertices: tuple[np.ndarray, ...]
    faces: tuple[np.ndarray, ...]
    fallback: bool  # True when CoACD failed and the convex hull stands in

    def meshes(self) -> list[trimesh.Trimesh]:
        return [trimesh.Trimesh(v, f, process=False) for v, f in zip(self.vertices, self.faces,
                                                                     strict=True)]

    def transformed(self, rot: np.ndarray, shift: np.ndarray) -> ConvexParts:
        verts = tuple(v @ rot.T + shift for v in self.vertices)
        return ConvexParts(verts, self.faces, self.fallback)

    def bounds(self) -> np.ndarray:
        allv = np.concatenate(self.vertices)
        return np.stack([allv.min(axis=0), allv.max(axis=0)])

    def volumes(self) -> list[float]:
        return [max(float(trimesh.convex.convex_hull(v).volume), 1e-12) for v in self.vertices]


# -- loading and cleaning ------------------------------------------------------------------

def load_mesh(path: str | Path, min_extent: float = 0.005, max_extent: float = 1.0,
              scale: float = 1.0) -> trimesh.Trimesh:
    """A cleaned triangle mesh from an STL/OBJ/PLY file, its coordinates x `scale` (metres per
    file unit); `MeshError` naming the file if not."""
    path = Path(path)
    if not path.is_file():
        raise MeshError(f"mesh file {path} does not exist")
    if path.stat().st_size == 0:
        raise MeshError(f"mesh file {path} is empty")
    check_complete(path)
    try:
        # process=False: take the file as it is; we weld and clean below. A plain load (not
        # force="mesh") avoids trimesh's texture copy, which needs Pillow.
        loaded = trimesh.load(str(path), process=False)
    except Exception as exc:  # trimesh raises many types for corrupt files
        raise MeshError(f"mesh file {path} cannot be read: {exc}") from exc
    vertices, faces = _triangles(loaded, path)
    mesh = clean_mesh(vertices, faces, path)
    if scale != 1.0:
        mesh.apply_scale(scale)
    check_units(mesh, path, min_extent, max_extent)
    return mesh


def check_complete(path: Path) -> None:
    """MeshError when a text mesh file ends mid-record: a copy or download cut short still
    parses, as a part of the object, so it would be kept as if it were whole. Text OBJ files
    end with a newline; text STL files with `endsolid`."""
    with open(path, "rb") as fh:
        fh.seek(max(0, path.stat().st_size - 256))
        tail = fh.read()
        fh.seek(0)
        head = fh.read(80)
    suffix = path.suffix.lower()
    if suffix == ".obj" and not tail.endswith(b"\n"):
        raise MeshError(f"mesh file {path} ends mid-line: it is truncated (an OBJ ends with a "
                        "newline)")
    if suffix == ".stl" and head.lstrip().startswith(b"solid") and b"facet" in head + tail \
            and b"endsolid" not in tail:
        raise MeshError(f"mesh file {path} is a text STL without `endsolid`: it is truncated")


def _triangles(loaded: object, path: Path) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(loaded, trimesh.Scene):
        geoms = [g for g in loaded.geometry.values() if isinstance(g, trimesh.Trimesh)]
        loaded = trimesh.util.concatenate(geoms) if geoms else None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise MeshError(f"mesh file {path} holds no triangles (corrupt or not a mesh)")
    return np.asarray(loaded.vertices, dtype=np.float64), np.asarray(loaded.faces)


def clean_mesh(vertices: np.ndarray, faces: np.ndarray, name: str | Path = "mesh"
               ) -> trimesh.Trimesh:
    """Weld, drop degenerate/duplicate faces and unreferenced vertices, fix winding.

    Only positions and faces are used, so normals stored in the file (NaN in some YCB OBJs)
    never enter."""
    if not np.all(np.isfinite(vertices)):
        raise MeshError(f"mesh {name} has non-finite vertex positions")
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.update_faces(mesh.unique_faces())
    mesh.remove_unreferenced_vertices()
    if len(mesh.faces) < 4:
        raise MeshError(f"mesh {name} has fewer than 4 usable faces after cleaning")
    trimesh.repair.fix_normals(mesh)  # consistent winding, outward when watertight
    return mesh


def check_units(mesh: trimesh.Trimesh, name: str | Path, min_extent: float,
                max_extent: float) -> None:
    """Reject a mesh whose size says its units are not metres."""
    largest = float(np.max(mesh.extents))
    if largest > max_extent or largest < min_extent:
        raise MeshError(
            f"mesh {name} is {largest:.4g} m across as read: outside [{min_extent}, {max_extent}] "
            "m, so its units are probably not metres (prep_ycb.scale: 0.001 reads millimetres)"
        )


def mesh_volume(mesh: trimesh.Trimesh) -> float:
    """Volume of a watertight mesh; of its convex hull otherwise (scans with holes)."""
    if mesh.is_watertight and mesh.is_volume:
        return float(abs(mesh.volume))
    return float(mesh.convex_hull.volume)


def content_hash(mesh: trimesh.Trimesh) -> str:
    """Hash of the cleaned geometry (positions rounded to 0.1 µm), for caching."""
    h = hashlib.sha256()
    h.update(np.round(mesh.vertices, 7).astype(np.float64).tobytes())
    h.update(np.asarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()


# -- convex decomposition ------------------------------------------------------------------

def decompose(mesh: trimesh.Trimesh, cfg: DecompositionConfig, cache_dir: str | Path | None,
              name: str = "mesh") -> ConvexParts:
    """Convex parts of `mesh` by CoACD, cached by content hash + parameters."""
    key = hashlib.sha256((content_hash(mesh) + json.dumps(asdict(cfg), sort_keys=True))
                         .encode()).hexdigest()[:24]
    cache = Path(cache_dir) / f"{key}.npz" if cache_dir is not None else None
    if cache is not None and cache.is_file():
        return _read_parts(cache)
    parts = _run_coacd(mesh, cfg, name)
    if cache is not None:
        _write_parts(parts, cache)
    return parts


def _run_coacd(mesh: trimesh.Trimesh, cfg: DecompositionConfig, name: str) -> ConvexParts:
    try:
        import coacd

        coacd.set_log_level("error")
        result = coacd.run_coacd(
            coacd.Mesh(mesh.vertices, mesh.faces), threshold=cfg.threshold,
            max_convex_hull=cfg.max_parts, resolution=cfg.resolution,
            mcts_iterations=cfg.mcts_iterations, mcts_max_depth=cfg.mcts_max_depth,
            mcts_nodes=cfg.mcts_nodes, max_ch_vertex=cfg.max_hull_vertices,
            seed=cfg.seed,
        )
        parts = [(np.asarray(v, dtype=np.float64), np.asarray(f)) for v, f in result]
        parts = [(v, f) for v, f in parts if len(f) >= 4 and np.all(np.isfinite(v))]
        if not parts:
            raise RuntimeError("CoACD returned no usable part")
    except Exception as exc:  # noqa: BLE001 - any failure falls back to the hull, logged
        log.warning("mesh %s: convex decomposition failed (%s); using its convex hull", name, exc)
        hull = mesh.convex_hull
        return ConvexParts((np.asarray(hull.vertices),), (np.asarray(hull.faces),), True)
    return ConvexParts(tuple(v for v, _ in parts), tuple(f for _, f in parts), False)


def _write_parts(parts: ConvexParts, path: Path) -> None:
    arrays = {f"v{i}": v for i, v in enumerate(parts.vertices)}
    arrays |= {f"f{i}": f for i, f in enumerate(parts.faces)}
    with atomic_file(path, now=True) as tmp:  # a cache: kept even if the stage fails later
        with open(tmp, "wb") as fh:
            np.savez(fh, fallback=np.array(parts.fallback), **arrays)


def _read_parts(path: Path) -> ConvexParts:
    with np.load(path) as z:
        n = sum(1 for k in z.files if k.startswith("v"))
        return ConvexParts(tuple(z[f"v{i}"] for i in range(n)),
                           tuple(z[f"f{i}"] for i in range(n)), bool(z["fallback"]))


# -- rest pose -----------------------------------------------------------------------------

def candidate_orientations(mesh: trimesh.Trimesh, n: int) -> list[np.ndarray]:
    """Rotations (3x3) of the `n` most probable quasi-static stable poses, identity first if
    trimesh finds none."""
    try:
        transforms, probs = trimesh.poses.compute_stable_poses(mesh.convex_hull, n_samples=1)
        order = np.argsort(-np.asarray(probs))[:n]
        rots = [np.asarray(transforms[i])[:3, :3] for i in order]
    except Exception as exc:  # noqa: BLE001 - degenerate hulls: fall back to the file's pose
        log.warning("stable poses failed (%s); trying the file's orientation", exc)
        rots = []
    return rots or [np.eye(3)]


def _drop_spec(parts: ConvexParts, friction: float, timestep: float) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.option.timestep = timestep
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.0, 1.0, 0.01],
                            friction=[friction, 0.005, 0.0001])
    body = spec.worldbody.add_body(name="object")
    body.add_freejoint()
    for i, (v, f) in enumerate(zip(parts.vertices, parts.faces, strict=True)):
        spec.add_mesh(name=f"part{i}", uservert=v.ravel().tolist(),
                      userface=np.asarray(f).ravel().tolist())
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"part{i}", density=500.0,
                      friction=[friction, 0.005, 0.0001])
    return spec


def drop(parts: ConvexParts, rot: np.ndarray, cfg: RestConfig, friction: float
         ) -> tuple[np.ndarray, np.ndarray, float]:
    """Drop the parts in orientation `rot` onto the table; (settled rotation, translation,
    tilt in degrees while settling) of the body, which started at the world origin."""
    lowest = float((np.concatenate(parts.vertices) @ rot.T)[:, 2].min())
    start = parts.transformed(rot, np.array([0.0, 0.0, cfg.drop_height - lowest]))
    model = _drop_spec(start, friction, cfg.timestep).compile()
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=max(1, int(cfg.settle_time / cfg.timestep)))
    quat = data.qpos[3:7].copy()
    settled = np.zeros(9)
    mujoco.mju_quat2Mat(settled, quat)
    tilt = float(np.degrees(2 * np.arccos(np.clip(abs(quat[0]), 0.0, 1.0))))
    if not np.all(np.isfinite(data.qpos)):
        return np.eye(3), np.zeros(3), float("inf")
    r = settled.reshape(3, 3)
    return r @ rot, r @ np.array([0.0, 0.0, cfg.drop_height - lowest]) + data.qpos[:3], tilt


def rest_pose(mesh: trimesh.Trimesh, parts: ConvexParts, cfg: RestConfig, friction: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """(rotation, translation) of the rest pose: the most probable candidate that stays put,
    else the one that tilted least; the result puts the parts' bbox centre at the origin."""
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    rots = candidate_orientations(mesh, cfg.candidates)
    if cfg.file_pose_first:
        rots = [np.eye(3), *rots]
    for rot in rots:
        r, t, tilt = drop(parts, rot, cfg, friction)
        if tilt <= cfg.max_tilt_deg:
            best = (tilt, r, t)
            break
        if best is None or tilt < best[0]:
            best = (tilt, r, t)
    assert best is not None
    _, r, t = best
    yaw = _footprint_yaw(parts.transformed(r, t))
    r, t = yaw @ r, yaw @ t
    centre = parts.transformed(r, t).bounds().mean(axis=0)
    return r, t - centre


def _footprint_yaw(parts: ConvexParts) -> np.ndarray:
    """Rotation about z giving the footprint its smallest bounding rectangle (searched in
    0.5° steps), longer side along x: the object's `size` is then tight for a screwdriver
    lying diagonally, and stable for boxes."""
    xy = np.concatenate(parts.vertices)[:, :2]
    angles = np.deg2rad(np.arange(0.0, 90.0, 0.5))
    c, s_ = np.cos(angles), np.sin(angles)
    x = np.outer(c, xy[:, 0]) - np.outer(s_, xy[:, 1])
    y = np.outer(s_, xy[:, 0]) + np.outer(c, xy[:, 1])
    ext_x, ext_y = np.ptp(x, axis=1), np.ptp(y, axis=1)
    i = int(np.argmin(ext_x * ext_y))
    theta = angles[i] + (np.pi / 2 if ext_y[i] > ext_x[i] else 0.0)
    ct, st = np.cos(theta), np.sin(theta)
    return np.array([[ct, -st, 0.0], [st, ct, 0.0], [0.0, 0.0, 1.0]])
