"""One grasp trial: place, close, lift, hold; judged by whether the object came along.

Protocol (every duration and threshold is in params.yaml `simulation`):

1. The hand is placed directly at the grasp pose (palm frame, see `graspwgan.sim.hand`) in its
   pre-grasp posture; there is no approach motion, so a pose that overlaps the table or the
   object is caught by the start check: after the first forward pass, any hand contact deeper
   than `start_penetration` is `start_collision` and is not simulated (MuJoCo would shove the
   bodies apart and could turn an impossible pose into a "success").
2. Settle, then the finger targets jump to the grasp posture for `close_time` (the weak servos
   themselves limit the closing speed).
3. The mocap target rises by `lift_height` over `lift_time`, then holds for `hold_time`.

Success: at the end the object has risen by at least `success_lift` and touches the hand.
Otherwise `dropped` if it ever rose that far, else `not_lifted`. Non-finite state or MuJoCo
warnings (e.g. a bad contact configuration) give `unstable`.

Stepping is in chunks of `chunk_steps` (`mj_step` with nstep), Python only between chunks. A
failing trial ends early once its outcome is fixed: the object is out of the hand (no hand
contact), at rest on the table, the fingers have finished closing, and the whole hand is above
the object's top. From then on the hand only rises, so nothing can change the verdict; success
and reason equal those of the full-length trial (checked by tests), while lift height, slip and
sim time are reported at the moment the trial stopped.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from graspwgan.core.grasp import GRASP_TYPES, POS, QUAT, grasp_type_index, validation_error
from graspwgan.core.params import HandConfig, SimulationConfig
from graspwgan.core.rotations import quat_conj, rotate_vec
from graspwgan.scene.spec import SceneObject
from graspwgan.sim.hand import HandIndex, compile_hand_scene, mount_pose_for_palm, set_posture_qpos
from graspwgan.sim.postures import postures

REASONS = ("start_collision", "not_lifted", "dropped", "unstable", "invalid_grasp")


@dataclass(frozen=True)
class TrialOutcome:
    """The record of one trial; `reason` is None on success."""

    success: bool
    reason: str | None
    detail: str
    lift_height: float
    slip: float
    sim_time: float

    def as_dict(self) -> dict:
        return asdict(self)


def _fail(reason: str, detail: str) -> TrialOutcome:
    return TrialOutcome(False, reason, detail, 0.0, 0.0, 0.0)


def check_grasp(grasp: np.ndarray, cfg: SimulationConfig) -> str | None:
    """Why a grasp cannot be simulated (contract violation or far outside the workspace)."""
    error = validation_error(grasp, cfg.quat_tol)
    if error is not None:
        return error
    t = np.asarray(grasp)[7:]
    if not np.isclose(t.max(), 1.0) or np.count_nonzero(t > 1e-6) != 1:
        return f"grasp type part {t.round(3).tolist()} is not one-hot"
    dist = float(np.linalg.norm(np.asarray(grasp)[POS]))
    if dist > cfg.workspace_radius:
        return (f"palm is {dist:.2f} m from the object, beyond the "
                f"{cfg.workspace_radius} m workspace")
    return None


@functools.lru_cache(maxsize=8)
def compiled_model(obj: SceneObject, yaw: float, hand_cfg: HandConfig) -> mujoco.MjModel:
    return compile_hand_scene(obj, hand_cfg, yaw)


def run_trial(obj: SceneObject, grasp: np.ndarray, hand_cfg: HandConfig,
              cfg: SimulationConfig, yaw: float = 0.0) -> TrialOutcome:
    """Simulate one grasp of `obj` (rotated by `yaw`); never raises for a bad grasp."""
    grasp = np.asarray(grasp, dtype=np.float64)
    error = check_grasp(grasp, cfg)
    if error is not None:
        return _fail("invalid_grasp", error)
    model = compiled_model(obj, float(yaw), hand_cfg)
    try:
        return Trial(model, grasp, cfg).run()
    except mujoco.FatalError as exc:
        return _fail("unstable", f"MuJoCo error: {exc}")


class Trial:
    """State of one running trial (a class only to share the model addresses between phases)."""

    def __init__(self, model: mujoco.MjModel, grasp: np.ndarray, cfg: SimulationConfig):
        self.m, self.cfg = model, cfg
        self.d = mujoco.MjData(model)
        self.ix = HandIndex.of(model)
        self.pre, self.closed = postures(int(grasp_type_index(grasp)))
        self.mount_pos, self.mount_quat = mount_pose_for_palm(self.ix, grasp[POS], grasp[QUAT])
        self.z0 = 0.0
        self.max_rise = 0.0
        self.step_time = 0.0
        self.grip = np.zeros(3)  # object position in the palm frame once the fingers closed
        self.stopped_early = False
        self.on_moment: Callable[[str, mujoco.MjData], None] | None = None  # render hook

    def _moment(self, name: str) -> None:
        if self.on_moment is not None:
            self.on_moment(name, self.d)

    # -- setup -----------------------------------------------------------------------------
    def _place(self) -> None:
        m, d, ix = self.m, self.d, self.ix
        d.qpos[ix.hand_qpos:ix.hand_qpos + 3] = self.mount_pos
        d.qpos[ix.hand_qpos + 3:ix.hand_qpos + 7] = self.mount_quat
        d.mocap_pos[ix.mocap_id] = self.mount_pos
        d.mocap_quat[ix.mocap_id] = self.mount_quat
        set_posture_qpos(m, d, self.pre)
        d.ctrl[:] = self.pre
        mujoco.mj_forward(m, d)
        self.z0 = float(d.xpos[ix.object_body, 2])

    def _start_penetration(self) -> float:
        """Deepest penetration of any contact that involves a hand geom."""
        con = self.d.contact[: self.d.ncon]
        if len(con.dist) == 0:
            return 0.0
        hand = np.isin(con.geom1, self.ix.hand_geoms) | np.isin(con.geom2, self.ix.hand_geoms)
        return float(max(0.0, -con.dist[hand].min())) if hand.any() else 0.0

    # -- stepping --------------------------------------------------------------------------
    def _steps(self, seconds: float) -> int:
        return int(round(seconds / self.m.opt.timestep))

    def _advance(self, nstep: int) -> str | None:
        mujoco.mj_step(self.m, self.d, nstep=nstep)
        self.step_time = self.d.time
        if not (np.all(np.isfinite(self.d.qpos)) and np.all(np.isfinite(self.d.qvel))):
            return "non-finite state"
        warned = [mujoco.mjtWarning(i).name for i, w in enumerate(self.d.warning) if w.number]
        if warned:
            return "MuJoCo warning " + ", ".join(warned)
        self.max_rise = max(self.max_rise, self._rise())
        return None

    def _rise(self) -> float:
        return float(self.d.xpos[self.ix.object_body, 2] - self.z0)

    def _hand_contact(self) -> bool:
        con = self.d.contact[: self.d.ncon]
        obj = self.ix.object_geoms
        g1_obj, g2_obj = np.isin(con.geom1, obj), np.isin(con.geom2, obj)
        other = np.where(g1_obj, con.geom2, np.where(g2_obj, con.geom1, -1))
        return bool(np.isin(other, self.ix.hand_geoms).any())

    def _object_in_palm(self) -> np.ndarray:
        d, ix = self.d, self.ix
        rel = d.xpos[ix.object_body] - d.xpos[ix.palm_body]
        return rotate_vec(quat_conj(d.xquat[ix.palm_body]), rel)

    def _decided_failure(self) -> bool:
        """The object is out of the hand for good (see the module docstring)."""
        if self._hand_contact():
            return False
        d, m, ix = self.d, self.m, self.ix
        speed = np.linalg.norm(d.cvel[ix.object_body])
        if speed > self.cfg.rest_speed:
            return False
        geoms = ix.hand_geoms[m.geom_contype[ix.hand_geoms] | m.geom_conaffinity[ix.hand_geoms]
                              > 0]
        hand_bottom = float(np.min(_aabb_z(m, d, geoms)[0]))
        obj_top = float(np.max(_aabb_z(m, d, ix.object_geoms)[1]))
        return hand_bottom > obj_top + self.cfg.clearance

    # -- phases ----------------------------------------------------------------------------
    def run(self) -> TrialOutcome:
        self._place()
        depth = self._start_penetration()
        if depth > self.cfg.start_penetration:
            return _fail("start_collision", f"hand starts {depth * 1000:.1f} mm inside the "
                         "table or the object")
        error = self._run_phases()
        if error is not None:
            return TrialOutcome(False, "unstable", error, self._rise(), 0.0, self.step_time)
        return self._verdict()

    def _run_phases(self) -> str | None:
        cfg, chunk = self.cfg, self.cfg.chunk_steps
        self._moment("start (pre-grasp)")
        error = self._advance(max(1, self._steps(cfg.settle_time)))
        if error:
            return error
        self.d.ctrl[:] = self.closed
        for _ in range(max(1, self._steps(cfg.close_time) // chunk)):
            if error := self._advance(chunk):
                return error
        self._moment("closed")
        self.grip = self._object_in_palm()
        lift_chunks = max(1, self._steps(cfg.lift_time) // chunk)
        hold_chunks = self._steps(cfg.hold_time) // chunk
        for i in range(lift_chunks + hold_chunks):
            frac = min(1.0, (i + 1) / lift_chunks)
            self.d.mocap_pos[self.ix.mocap_id] = self.mount_pos + [0, 0, cfg.lift_height * frac]
            if error := self._advance(chunk):
                return error
            if i + 1 == lift_chunks:
                self._moment("lifted")
            if cfg.early_stop and self._decided_failure():
                self.stopped_early = True
                break
        self._moment("end")
        return None

    def _verdict(self) -> TrialOutcome:
        rise = self._rise()
        slip = float(np.linalg.norm(self._object_in_palm() - self.grip))
        held = rise >= self.cfg.success_lift and self._hand_contact() and not self.stopped_early
        if held:
            return TrialOutcome(True, None, "lifted and held", rise, slip, self.step_time)
        if self.max_rise >= self.cfg.success_lift:
            return TrialOutcome(False, "dropped", f"rose {self.max_rise * 100:.1f} cm, then fell",
                                rise, slip, self.step_time)
        return TrialOutcome(False, "not_lifted", f"rose at most {self.max_rise * 100:.1f} cm",
                            rise, slip, self.step_time)


def _aabb_z(m: mujoco.MjModel, d: mujoco.MjData, geoms: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """World-z interval of each geom's bounding box (tighter than its bounding sphere)."""
    box = m.geom_aabb[geoms]
    rows_z = d.geom_xmat[geoms].reshape(-1, 3, 3)[:, 2, :]
    centre = d.geom_xpos[geoms, 2] + np.einsum("ij,ij->i", rows_z, box[:, :3])
    half = np.einsum("ij,ij->i", np.abs(rows_z), box[:, 3:])
    return centre - half, centre + half


def grasp_type_name(grasp: np.ndarray) -> str:
    return GRASP_TYPES[int(grasp_type_index(grasp))]
