"""Grasps for a user's own object from a trained model, in a few lines of Python.

    from graspwgan.api import Grasper

    grasper = Grasper.load("models/ycb")
    obj = grasper.prepare("mug.stl", units="mm")
    best = grasper.grasps(obj, n=5)
    outcomes = grasper.simulate(obj, best)

`prepare` runs what `prep_ycb` runs on a YCB mesh (unit check, cleaning, convex decomposition,
a rest pose found by dropping it on the table in MuJoCo), so the object the model sees and the
one the hand grasps are the same geometry as in training. `grasps` renders the params camera's
32×32 depth image, samples `candidates` grasps from z ~ U[-1,1]^n and returns the `n` the
critic scores highest (one-hot types, ready to simulate). Sensor data works too:
`image_from_cloud` / `image_from_depth` (graspwgan.api.views) turn a point cloud or a real
camera's depth image into the params camera's image for `grasps_for_image`. Nothing here is
a DVC stage: the package is the user's entry point, above every stage's packages.
"""

from __future__ import annotations

import dataclasses
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import trimesh

from graspwgan.api.seen import seen_solid
from graspwgan.api.views import cloud_to_image, depth_to_cloud
from graspwgan.core.errors import InputFileError, UsageError
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index
from graspwgan.core.params import Params
from graspwgan.gan.networks import Critic
from graspwgan.gan.sampling import (
    critic_scores,
    load_critic,
    load_generator,
    sample_grasps,
    types_to_one_hot,
)
from graspwgan.objects.ycb import mesh_object
from graspwgan.scene.depth import DepthRenderer
from graspwgan.scene.spec import SceneObject
from graspwgan.sim.engine import evaluate_trials
from graspwgan.sim.trial import TrialOutcome

UNITS = {"m": 1.0, "mm": 0.001, "cm": 0.01}


@dataclass(frozen=True)
class Grasp:
    """One grasp: the 11-D vector (world frame, one-hot type), its type and critic score."""

    vector: np.ndarray
    grasp_type: str
    score: float

    def as_dict(self) -> dict:
        return {"grasp": [round(float(v), 6) for v in self.vector],
                "grasp_type": self.grasp_type, "score": round(self.score, 4)}

    def moved(self, shift: np.ndarray) -> Grasp:
        """The same grasp with its palm position moved by `shift` (metres)."""
        vector = np.array(self.vector, dtype=np.float64)
        vector[:3] += shift
        return dataclasses.replace(self, vector=vector)


def outcome_of(record: dict) -> TrialOutcome:
    """A trial record (a row of the engine's table) as plain-Python TrialOutcome."""
    values = {k: record[k] for k in TrialOutcome.__dataclass_fields__}
    values = {k: v.item() if isinstance(v, np.generic) else v for k, v in values.items()}
    if not isinstance(values["reason"], str):
        values["reason"] = None  # pandas holds a success's missing reason as NaN or None
    return TrialOutcome(**values)


class Grasper:
    """A trained generator and critic with the params they were trained under."""

    def __init__(self, generator, critic: Critic, params: Params, work_dir: Path,
                 half_turn: bool = False) -> None:
        self.generator, self.critic, self.params = generator, critic, params
        self.work_dir = work_dir
        self.half_turn = half_turn  # the critic saw half-turn representatives (symmetry)

    @classmethod
    def load(cls, model_dir: str | Path = "models/ycb", params: str | Path = "params.yaml",
             work_dir: str | Path | None = None) -> Grasper:
        """`work_dir` keeps prepared objects (convex parts, rest pose); default: a temp dir."""
        loaded = Params.load(params)
        generator, _ = load_generator(model_dir, sampling=loaded.sampling)
        work = Path(work_dir) if work_dir else Path(tempfile.mkdtemp(prefix="graspwgan-"))
        train = loaded.train.get(Path(model_dir).name)  # models/<dataset>, as the stage writes
        half_turn = train is not None and train.symmetry == "half_turn"
        return cls(generator, load_critic(model_dir), loaded, work, half_turn)

    def prepare(self, mesh: str | Path, units: Literal["m", "cm", "mm"] = "m",
                scale: float | None = None, mass: float | None = None) -> SceneObject:
        """Your mesh file (.obj, .stl, .ply) as a simulated object resting on the table; its
        size must then be within prep_ycb's unit bounds and the hand's grasp widths. `mass` in
        kg; default: prep_ycb.density x the mesh volume."""
        path = Path(mesh)
        if not path.is_file():
            raise UsageError(f"--mesh {path}: no such file")
        if units not in UNITS:
            raise UsageError(f"units {units!r}: use one of {sorted(UNITS)}")
        factor = scale if scale is not None else UNITS[units]
        if not factor > 0:
            raise UsageError(f"scale {factor}: must be positive")
        loaded = trimesh.load(path, force="mesh")
        if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
            raise InputFileError(f"{path}: no triangles in this mesh file")
        loaded.apply_scale(factor)
        cfg = self.params.prep_ycb
        largest = float(np.max(loaded.extents))
        if not cfg.min_extent <= largest <= cfg.max_extent:
            raise UsageError(f"--mesh {path}: {largest:.4g} m across at scale {factor:g}, "
                             f"outside [{cfg.min_extent}, {cfg.max_extent}] m: give its unit "
                             "(--units mm|cm|m) or --scale")
        cfg = dataclasses.replace(self.params.prep_ycb, cache_dir=str(self.work_dir / "coacd"))
        obj = mesh_object(loaded, path.stem, self.work_dir / "objects", cfg)
        if mass is None:
            return obj
        if not mass > 0:
            raise UsageError(f"mass {mass}: must be positive (kg)")
        return dataclasses.replace(obj, mass=float(mass))

    def seen_object(self, points: np.ndarray, name: str = "seen_object", what: str = "cloud"
                    ) -> tuple[SceneObject, np.ndarray]:
        """The object a cloud shows, as a simulated object (graspwgan.api.seen: the hull of
        the visible points and their footprint, prepared like a mesh), and the shift from its
        frame to the table frame: simulate grasp `g` of the cloud as `g.moved(-shift)`."""
        solid, shift = seen_solid(points, what)
        obj = mesh_object(solid, name, self.work_dir / "objects",
                          dataclasses.replace(self.params.prep_ycb,
                                              cache_dir=str(self.work_dir / "coacd")))
        return obj, shift

    def depth_image(self, obj: SceneObject, yaw: float = 0.0) -> np.ndarray:
        return DepthRenderer(self.params.camera).render_rotations(obj, np.array([yaw]))[0]

    def grasps(self, obj: SceneObject, n: int = 5, candidates: int = 32, seed: int = 0,
               yaw: float = 0.0) -> list[Grasp]:
        """The critic's best `n` of `candidates` generated grasps of `obj`, best first."""
        return self.grasps_for_image(self.depth_image(obj, yaw), n, candidates, seed)

    def image_from_cloud(self, points: np.ndarray) -> np.ndarray:
        """World points (table top at z = 0) as the params camera's depth image."""
        return cloud_to_image(points, self.params.camera, require_view=True)

    def image_from_depth(self, depth: np.ndarray, intrinsics: tuple[float, float, float, float],
                         pose: tuple[float, ...], units: str = "m") -> np.ndarray:
        """A real camera's z-depth image (intrinsics fx, fy, cx, cy; pose x,y,z,qw,qx,qy,qz
        in the table frame) as the params camera's depth image."""
        return self.image_from_cloud(depth_to_cloud(depth, intrinsics, pose, units))

    def grasps_for_image(self, image: np.ndarray, n: int = 5, candidates: int = 32,
                         seed: int = 0) -> list[Grasp]:
        """The critic's best `n` of `candidates` grasps for one params-camera depth image."""
        if not 1 <= n <= candidates:
            raise UsageError(f"n = {n}: must be between 1 and candidates ({candidates})")
        sampled = types_to_one_hot(sample_grasps(self.generator, image[None], candidates,
                                                 seed))[0]
        scores = self.scores(image, sampled)
        order = np.argsort(-scores, kind="stable")[:n]
        return [Grasp(sampled[i], GRASP_TYPES[int(grasp_type_index(sampled[i]))],
                      float(scores[i])) for i in order]

    def scores(self, image: np.ndarray, grasps: np.ndarray) -> np.ndarray:
        """The critic's score of each world-frame grasp for one depth image (higher: more
        like the training labels), in the frame the networks were trained in."""
        return critic_scores(self.critic, self.generator, image, grasps, self.half_turn)

    def simulate(self, obj: SceneObject, grasps: list[Grasp], yaw: float = 0.0
                 ) -> list[TrialOutcome]:
        """Each grasp through the params trial (both protocols), in order."""
        sim = dataclasses.replace(self.params.simulation, workers=1)
        records = evaluate_trials([obj] * len(grasps), np.stack([g.vector for g in grasps]),
                                  np.full(len(grasps), yaw), sim, self.params.hand)
        return [outcome_of(r) for r in records.to_dict("records")]

    def render(self, obj: SceneObject, grasp: Grasp, path: str | Path, yaw: float = 0.0
               ) -> list[Path]:
        """Pictures of the grasp's trial (needs MUJOCO_GL=egl or osmesa, see render_trial)."""
        from graspwgan.reports.render import render_trial

        return render_trial(obj, grasp.vector, self.params.hand, self.params.simulation, path,
                            yaw)
