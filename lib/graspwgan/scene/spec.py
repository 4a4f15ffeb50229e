"""The MuJoCo scene shared by depth rendering and grasp simulation: a table and one object.

World frame: z up, the table top is the plane z = 0, the object rests on it centred at
x = y = 0. Depth images are ray cast against exactly this geometry, so what the network sees
and what the hand touches are one model. The simulator adds the hand to the same spec.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from graspwgan.core.rotations import quat_about_z

SHAPES: tuple[str, ...] = ("box", "cylinder", "sphere")
MESH_SHAPE = "mesh"
TABLE_GEOM = "table"
OBJECT_BODY = "object"
OBJECT_GEOM = "object"


@dataclass(frozen=True)
class PrimitiveObject:
    """A box, upright cylinder or sphere. `size` is the full extent along x, y, z in metres."""

    object_id: str
    shape: str
    size: tuple[float, float, float]
    mass: float
    friction: float

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f"object {self.object_id}: unknown shape {self.shape!r}")
        if len(self.size) != 3 or not all(np.isfinite(s) and s > 0 for s in self.size):
            raise ValueError(f"object {self.object_id}: size must be 3 positive numbers")
        if not (np.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"object {self.object_id}: mass must be positive")

    @property
    def rest_height(self) -> float:
        """Height of the object's centre when it rests on the table."""
        return self.size[2] / 2

    def geom_size(self) -> list[float]:
        """MuJoCo geom size: half-extents for a box, (radius, half-height) for a cylinder."""
        sx, sy, sz = self.size
        if self.shape == "box":
            return [sx / 2, sy / 2, sz / 2]
        if self.shape == "cylinder":
            return [sx / 2, sz / 2, 0.0]
        return [sx / 2, 0.0, 0.0]


@dataclass(frozen=True)
class MeshObject:
    """A rigid mesh object (e.g. YCB) collided through its convex decomposition.

    `parts` are files (STL/OBJ) of the convex parts, in the object frame *as it rests*: the
    part file vertices plus `offset` give body-frame coordinates whose bounding box is centred
    at the origin, so the body at (0, 0, rest_height) sits on z = 0 centred at x = y = 0.
    `size` is the full bounding-box extent (x, y, z) of the parts as the object rests.
    `part_volumes` (same order as `parts`) split `mass` over the parts by volume.
    Hashable (tuples only), so compiled scenes can be cached per object.
    """

    object_id: str
    size: tuple[float, float, float]
    mass: float
    friction: float
    parts: tuple[str, ...]
    part_volumes: tuple[float, ...]
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shape: str = MESH_SHAPE

    def __post_init__(self) -> None:
        if self.shape != MESH_SHAPE:
            raise ValueError(f"object {self.object_id}: a MeshObject has shape 'mesh'")
        if len(self.size) != 3 or not all(np.isfinite(s) and s > 0 for s in self.size):
            raise ValueError(f"object {self.object_id}: size must be 3 positive numbers")
        if not (np.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"object {self.object_id}: mass must be positive")
        if not self.parts:
            raise ValueError(f"object {self.object_id}: no convex parts")
        if len(self.part_volumes) != len(self.parts) or min(self.part_volumes) <= 0:
            raise ValueError(f"object {self.object_id}: need one positive volume per part")

    @property
    def rest_height(self) -> float:
        """Height of the body origin (the bounding-box centre) when it rests on the table."""
        return self.size[2] / 2

    def part_masses(self) -> list[float]:
        """`mass` distributed over the parts in proportion to their volumes."""
        total = float(sum(self.part_volumes))
        return [self.mass * v / total for v in self.part_volumes]


SceneObject = PrimitiveObject | MeshObject

_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}


def build_scene_spec(obj: SceneObject, yaw: float = 0.0, free: bool = True) -> mujoco.MjSpec:
    """A spec holding the table plane and `obj` at rest, rotated by `yaw` about world z.

    With `free`, the object gets a free joint so it can be lifted; depth rendering uses
    `free=False` because a static scene needs no dynamics.
    """
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(
        name=TABLE_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.0, 1.0, 0.01],
        friction=[obj.friction, 0.005, 0.0001], rgba=[0.6, 0.55, 0.5, 1.0],
    )
    body = spec.worldbody.add_body(
        name=OBJECT_BODY, pos=[0.0, 0.0, obj.rest_height], quat=quat_about_z(yaw).tolist(),
    )
    if free:
        body.add_freejoint(name="object_free")
    if isinstance(obj, MeshObject):
        _add_mesh_parts(spec, body, obj)
        return spec
    body.add_geom(
        name=OBJECT_GEOM, type=_GEOM_TYPES[obj.shape], size=obj.geom_size(), mass=obj.mass,
        friction=[obj.friction, 0.005, 0.0001], rgba=[0.2, 0.5, 0.8, 1.0],
    )
    return spec


def _add_mesh_parts(spec: mujoco.MjSpec, body: mujoco.MjsBody, obj: MeshObject) -> None:
    """One mesh geom per convex part: MuJoCo collides a mesh geom by its convex hull, so a
    concave object needs its decomposition. The first geom is named `OBJECT_GEOM`."""
    for i, (path, mass) in enumerate(zip(obj.parts, obj.part_masses(), strict=True)):
        name = OBJECT_GEOM if i == 0 else f"{OBJECT_GEOM}_part{i}"
        spec.add_mesh(name=f"{OBJECT_GEOM}_mesh{i}", file=str(path))
        body.add_geom(
            name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{OBJECT_GEOM}_mesh{i}",
            pos=list(obj.offset), mass=mass, friction=[obj.friction, 0.005, 0.0001],
            rgba=[0.2, 0.5, 0.8, 1.0],
        )
