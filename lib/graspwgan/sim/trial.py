"""One grasp trial: approach, close, lift, hold, push; judged by whether the grasp is firm.

Protocol (every duration and threshold is in params.yaml `simulation`; reasons in
docs/simulation.md):

1. The hand starts `approach_distance` back along the palm normal (palm +Y) in its pre-grasp
   posture. After the first forward pass any hand contact deeper than `start_penetration` is
   `start_collision` (MuJoCo would shove the bodies apart and could turn an impossible pose
   into a "success"); the message names both geoms.
2. Settle, then the mocap target moves in to the grasp pose over `approach_time`. A hand
   contact deeper than `start_penetration` on the way, or the object pushed further than
   `approach_tolerance`, or a hand that stops further than that short of the pose (blocked), is
   `approach_collision`, naming both geoms of the deepest contact.
3. The finger targets jump to the grasp posture for `close_time` (the servos limit the speed).
4. The mocap target rises by `lift_height` over `lift_time`, then holds for `hold_time`. Approach
   and lift follow a minimum-jerk profile (`motion`; `linear` is the earlier velocity step).
5. Second protocol (`disturbance`), after a firm hold only: an external force of
   `disturb_force` x the object's weight pushes the object along +x, -x, +y, -y, +z, -z (world)
   in turn, `disturb_time` each. It passes if the object never moves more than
   `disturb_max_shift` nor turns more than `disturb_max_turn` from its held pose in the palm
   frame (after DexGraspBench and DexGrasp Anything).

Judge `firm` (the default): success when at the end of the hold the object has risen at least
`follow_fraction` x the palm's own rise (the arm's weld gives a few mm), moved less than
`max_hold_slip` in the palm frame during the hold, ends slower than `max_final_speed` relative
to the palm, and touches the hand on opposing sides (`graspwgan.sim.hand.opposed`). Failures:
`not_lifted` (never rose `success_lift`), `dropped` (rose, then out of the hand or back below
`success_lift`), `slipped` (held but lagging or creeping), `not_opposed` (held from one side
only). Judge `lift` is the earlier, lenient judge: rose `success_lift` and touches any hand
geom. Non-finite state or MuJoCo warnings give `unstable`.

Stepping is in chunks of `chunk_steps`: the inputs (finger targets, mocap pose, push) change
and the checks run only between chunks. Closing, lifting, holding and each push step whole
blocks of chunks in one C call and read every chunk end off sensors (`graspwgan.sim.blocks`),
which is the same trial bit for bit; where a block cannot stand in (a warning, a chunk where
the early stop below must look), it is undone and stepped chunk by chunk.

A failing trial ends early once its outcome is fixed: the object is out of the hand (no hand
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
from graspwgan.core.rotations import quat_conj, quat_mul, quat_to_mat
from graspwgan.scene.spec import SceneObject
from graspwgan.sim.blocks import ChunkEnds, Roller
from graspwgan.sim.hand import (
    HAND_PARTS,
    HandIndex,
    compile_hand_scene,
    mount_pose_for_palm,
    opposed,
    set_posture_qpos,
)
from graspwgan.sim.postures import postures
from graspwgan.sim.servos import servos_of

REASONS = ("start_collision", "approach_collision", "not_lifted", "dropped", "slipped",
           "not_opposed", "unstable", "invalid_grasp", "worker_died")
BLOCK_CHUNKS = 10  # chunks a lift-and-hold block steps at once: all the steps it wastes when the
                   # object leaves the hand in it and the block is replayed chunk by chunk
PUSH_DIRECTIONS = (("+x", (1, 0, 0)), ("-x", (-1, 0, 0)), ("+y", (0, 1, 0)),
                   ("-y", (0, -1, 0)), ("+z", (0, 0, 1)), ("-z", (0, 0, -1)))


@dataclass(frozen=True)
class TrialOutcome:
    """The record of one trial; `reason` is None on success. Distances in m, speeds in m/s,
    turns in degrees; `contacts` lists the hand parts touching the object at the end of the
    hold; the disturb_* fields are those of the second protocol (0 / "" when it did not run)."""

    success: bool
    reason: str | None
    detail: str
    lift_height: float
    slip: float
    sim_time: float
    hold_slip: float = 0.0
    final_speed: float = 0.0
    contacts: str = ""
    opposed: bool = False
    disturb_success: bool = False
    disturb_shift: float = 0.0
    disturb_turn: float = 0.0
    disturb_fail: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


def failed(reason: str, detail: str) -> TrialOutcome:
    """The record of a trial that never stepped (or whose worker died)."""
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


@functools.lru_cache(maxsize=8)
def model_index(model: mujoco.MjModel) -> tuple[HandIndex, np.ndarray, np.ndarray, np.ndarray]:
    """The model's addresses and geom masks (hand, object, colliding hand geoms), looked up
    once per compiled model rather than once per trial (the trials of an object share it)."""
    ix = HandIndex.of(model)
    is_hand = np.zeros(model.ngeom, dtype=bool)
    is_hand[ix.hand_geoms] = True
    is_object = np.zeros(model.ngeom, dtype=bool)
    is_object[ix.object_geoms] = True
    solid = model.geom_contype[ix.hand_geoms] | model.geom_conaffinity[ix.hand_geoms]
    return ix, is_hand, is_object, ix.hand_geoms[solid > 0]


def run_trial(obj: SceneObject, grasp: np.ndarray, hand_cfg: HandConfig,
              cfg: SimulationConfig, yaw: float = 0.0) -> TrialOutcome:
    """Simulate one grasp of `obj` (rotated by `yaw`); never raises for a bad grasp."""
    grasp = np.asarray(grasp, dtype=np.float64)
    error = check_grasp(grasp, cfg)
    if error is not None:
        return failed("invalid_grasp", error)
    model = compiled_model(obj, float(yaw), hand_cfg)
    try:
        return Trial(model, grasp, cfg).run()
    except mujoco.FatalError as exc:
        return failed("unstable", f"MuJoCo error: {exc}")


def minimum_jerk(s: float) -> float:
    """Fraction of the way covered at time fraction `s` of a minimum-jerk move (Flash & Hogan
    1985: how human arms move): zero velocity and acceleration at both ends, so the hand does
    not jerk the object out of the fingers as a constant-speed ramp's velocity step does."""
    return s * s * s * (10 - 15 * s + 6 * s * s)


def geom_label(m: mujoco.MjModel, g: int) -> str:
    return m.geom(g).name or f"{m.body(m.geom_bodyid[g]).name} geom {g}"


def turn_degrees(q_from: np.ndarray, q_to: np.ndarray) -> float:
    """Angle of the rotation from one unit quaternion to another."""
    w = abs(float(np.dot(q_from, q_to)))
    return float(np.degrees(2 * np.arccos(min(1.0, w))))


class Trial:
    """State of one running trial (a class only to share the model addresses between phases)."""

    def __init__(self, model: mujoco.MjModel, grasp: np.ndarray, cfg: SimulationConfig):
        self.m, self.cfg = model, cfg
        self.d = mujoco.MjData(model)
        self.ix, self.is_hand, self.is_object, self.solid_hand_geoms = model_index(model)
        self.pre, self.closed = postures(int(grasp_type_index(grasp)), servos_of(model))
        self.mount_pos, self.mount_quat = mount_pose_for_palm(self.ix, grasp[POS], grasp[QUAT])
        back = quat_to_mat(grasp[QUAT]) @ np.array([0.0, cfg.approach_distance, 0.0])
        self.start_pos = self.mount_pos + back
        self.obj0 = np.zeros(3)
        self.max_rise = 0.0
        self.step_time = 0.0
        self.grip = np.zeros(3)  # object position in the palm frame once the fingers closed
        self.palm_z0 = 0.0  # palm height when the lift starts
        self.held = np.zeros(3)  # object position in the palm frame at the hold's start
        self.hold_slip = 0.0
        self.hold_track: list[np.ndarray] = []  # object in palm after each hold chunk
        self.stopped_early = False
        self.on_moment: Callable[[str, mujoco.MjData], None] | None = None  # render hook
        self.batched = True  # step blocks of chunks in C where the readings allow it
        self._roller: Roller | None = None

    @property
    def fast(self) -> bool:
        """Blocks of chunks in one C call (`graspwgan.sim.blocks`): the same trial, bit for
        bit; a render hook needs the MjData after every moment, so it steps chunk by chunk."""
        return self.batched and self.on_moment is None

    @property
    def roller(self) -> Roller:
        if self._roller is None:
            self._roller = Roller(self.m, self.d, self.cfg.chunk_steps)
        return self._roller

    def _profile(self, s: float) -> float:
        return minimum_jerk(s) if self.cfg.motion == "minimum_jerk" else s

    def _moment(self, name: str) -> None:
        if self.on_moment is not None:
            self.on_moment(name, self.d)

    # -- setup -----------------------------------------------------------------------------
    def _place(self) -> None:
        m, d, ix = self.m, self.d, self.ix
        d.qpos[ix.hand_qpos:ix.hand_qpos + 3] = self.start_pos
        d.qpos[ix.hand_qpos + 3:ix.hand_qpos + 7] = self.mount_quat
        d.mocap_pos[ix.mocap_id] = self.start_pos
        d.mocap_quat[ix.mocap_id] = self.mount_quat
        set_posture_qpos(m, d, self.pre)
        d.ctrl[:] = self.pre
        mujoco.mj_forward(m, d)
        self.obj0 = d.xpos[ix.object_body].copy()

    def _deepest_hand_contact(self) -> tuple[float, str]:
        """Penetration of the deepest contact that involves a hand geom, and its geoms."""
        con = self.d.contact[: self.d.ncon]
        if len(con.dist) == 0:
            return 0.0, ""
        hand = self.is_hand[con.geom1] | self.is_hand[con.geom2]
        if not hand.any():
            return 0.0, ""
        k = np.flatnonzero(hand)[np.argmin(con.dist[hand])]
        pair = f"{geom_label(self.m, con.geom1[k])} and {geom_label(self.m, con.geom2[k])}"
        return float(max(0.0, -con.dist[k])), pair

    # -- stepping --------------------------------------------------------------------------
    def _steps(self, seconds: float) -> int:
        return int(round(seconds / self.m.opt.timestep))

    def _advance(self, nstep: int) -> str | None:
        mujoco.mj_step(self.m, self.d, nstep=nstep)
        self.step_time = self.d.time
        if not (np.all(np.isfinite(self.d.qpos)) and np.all(np.isfinite(self.d.qvel))):
            return "non-finite state"
        counts = self.d.warning.number  # one array read; iterating d.warning costs 20 us a step
        if counts.any():
            return "MuJoCo warning " + ", ".join(mujoco.mjtWarning(int(i)).name
                                                 for i in np.flatnonzero(counts))
        self.max_rise = max(self.max_rise, self._rise())
        return None

    def _rise(self) -> float:
        return float(self.d.xpos[self.ix.object_body, 2] - self.obj0[2])

    def touching_parts(self) -> set[str]:
        """The hand parts (HAND_PARTS) in contact with the object now."""
        con = self.d.contact[: self.d.ncon]
        touched = np.zeros(self.m.ngeom, dtype=bool)
        touched[con.geom2[self.is_object[con.geom1]]] = True
        touched[con.geom1[self.is_object[con.geom2]]] = True
        hit = touched[self.ix.hand_geoms]
        return {p for p, h in zip(self.ix.hand_parts, hit, strict=True) if h}

    def _hand_contact(self) -> bool:
        """Any hand geom touches the object (checked every chunk: no set of part names)."""
        con = self.d.contact[: self.d.ncon]
        g1, g2 = con.geom1, con.geom2
        return bool((self.is_object[g1] & self.is_hand[g2]).any()
                    or (self.is_object[g2] & self.is_hand[g1]).any())

    def _object_in_palm(self) -> np.ndarray:
        d, ix = self.d, self.ix
        return in_palm(d.xmat[ix.palm_body], d.xpos[ix.palm_body], d.xpos[ix.object_body])

    def _object_turn_in_palm(self) -> np.ndarray:
        d, ix = self.d, self.ix
        return turn_in_palm(d.xquat[ix.palm_body], d.xquat[ix.object_body])

    def _decided_failure(self) -> bool:
        """The object is out of the hand for good (see the module docstring)."""
        if self._hand_contact():
            return False
        d, m, ix = self.d, self.m, self.ix
        speed = np.linalg.norm(d.cvel[ix.object_body])
        if speed > self.cfg.rest_speed:
            return False
        hand_bottom = float(np.min(_aabb_z(m, d, self.solid_hand_geoms)[0]))
        obj_top = float(np.max(_aabb_z(m, d, ix.object_geoms)[1]))
        return hand_bottom > obj_top + self.cfg.clearance

    # -- phases ----------------------------------------------------------------------------
    def run(self) -> TrialOutcome:
        self._place()
        depth, pair = self._deepest_hand_contact()
        if depth > self.cfg.start_penetration:
            return failed("start_collision", f"hand starts {depth * 1000:.1f} mm deep: {pair}")
        self._moment("start (pre-grasp)")
        error = self._advance(max(1, self._steps(self.cfg.settle_time)))
        if error:
            return self._unstable(error)
        collision = self._approach()
        if isinstance(collision, TrialOutcome):
            return collision
        error = self._close_lift_hold()
        if error is not None:
            return self._unstable(error)
        outcome = self._verdict()
        if outcome.success and self.cfg.disturbance:
            return self._disturb(outcome)
        self._moment("end")
        return outcome

    def _unstable(self, error: str) -> TrialOutcome:
        return TrialOutcome(False, "unstable", error, self._rise(), 0.0, self.step_time)

    def _approach(self) -> TrialOutcome | None:
        """Move the hand in from its start pose; the outcome if the way in collides."""
        cfg, chunk = self.cfg, self.cfg.chunk_steps
        if cfg.approach_distance == 0:
            return None
        chunks = max(1, self._steps(cfg.approach_time) // chunk)
        for i in range(chunks):
            frac = self._profile((i + 1) / chunks)
            self.d.mocap_pos[self.ix.mocap_id] = (self.start_pos
                                                  + frac * (self.mount_pos - self.start_pos))
            if error := self._advance(chunk):
                return self._unstable(error)
            depth, pair = self._deepest_hand_contact()
            push = float(np.linalg.norm(self.d.xpos[self.ix.object_body] - self.obj0))
            if depth > cfg.start_penetration or push > cfg.approach_tolerance:
                what = (f"{depth * 1000:.1f} mm deep" if depth > cfg.start_penetration
                        else f"pushes the object {push * 1000:.1f} mm")
                return failed("approach_collision",
                              f"hand {what} {frac * cfg.approach_distance * 100:.1f} cm into "
                              f"the approach: {pair or 'no contact now'}")
        short = float(np.linalg.norm(self.d.xpos[self.ix.mount_body] - self.mount_pos))
        if short > cfg.approach_tolerance:
            depth, pair = self._deepest_hand_contact()
            return failed("approach_collision", f"hand stops {short * 100:.1f} cm short of the "
                          f"grasp pose: {pair or 'no contact now'}")
        self._moment("approached")
        return None

    def _close_lift_hold(self) -> str | None:
        cfg, chunk = self.cfg, self.cfg.chunk_steps
        self.d.ctrl[:] = self.closed
        if error := self._close(max(1, self._steps(cfg.close_time) // chunk)):
            return error
        self._moment("closed")
        self.grip = self._object_in_palm()
        self.palm_z0 = float(self.d.xpos[self.ix.palm_body, 2])
        lift_chunks = max(1, self._steps(cfg.lift_time) // chunk)
        total = lift_chunks + self._steps(cfg.hold_time) // chunk
        first = self._lift_hold_blocks(lift_chunks, total) if self.fast else 0
        for i in range(first, total):
            self._lift_target(i, lift_chunks)
            if error := self._advance(chunk):
                return error
            if i + 1 == lift_chunks:
                self._moment("lifted")
                self.held = self._object_in_palm()
            elif i + 1 > lift_chunks:
                self._track_hold(self._object_in_palm())
            if cfg.early_stop and self._decided_failure():
                self.stopped_early = True
                break
        self._moment("held")
        return None

    def _close(self, chunks: int) -> str | None:
        """The fingers close with the hand still: one block, or chunk by chunk."""
        if self.fast:
            ends = self.roller.roll_still(chunks)
            if ends is not None:
                self._passed(ends)
                return None
        for _ in range(chunks):
            if error := self._advance(self.cfg.chunk_steps):
                return error
        return None

    def _lift_target(self, i: int, lift_chunks: int) -> None:
        frac = self._profile(min(1.0, (i + 1) / lift_chunks))
        self.d.mocap_pos[self.ix.mocap_id] = self.mount_pos + [0, 0, self.cfg.lift_height * frac]

    def _lift_hold_blocks(self, lift_chunks: int, total: int) -> int:
        """Lift and hold in blocks while the hand touches the object at every chunk end (no
        early stop can fire there); the chunk to go on from one by one (`total`: done)."""
        i = 0
        while i < total:
            j = min(total, i + BLOCK_CHUNKS)
            controls = []
            for k in range(i, j):
                self._lift_target(k, lift_chunks)
                controls.append(self.roller.control())
            ends = self.roller.roll(np.array(controls))
            if ends is None or (self.cfg.early_stop and not ends.hand_contact.all()):
                if ends is not None:
                    self.roller.undo()
                return i
            self._passed(ends)
            for k in range(i, j):
                pos = in_palm(ends.palm_mat[k - i], ends.palm_pos[k - i], ends.object_pos[k - i])
                if k + 1 == lift_chunks:
                    self.held = pos
                elif k + 1 > lift_chunks:
                    self._track_hold(pos)
            i = j
        return total

    def _passed(self, ends: ChunkEnds) -> None:
        """What `_advance` keeps after each chunk, for a block of them."""
        self.step_time = float(ends.time[-1])
        rises = ends.object_pos[:, 2] - self.obj0[2]
        self.max_rise = max(self.max_rise, float(rises.max()))

    def _track_hold(self, pos: np.ndarray) -> None:
        self.hold_track.append(pos)
        self.hold_slip = max(self.hold_slip, float(np.linalg.norm(pos - self.held)))

    def _final_speed(self) -> float:
        """Mean object speed relative to the palm over the last `final_speed_window`."""
        window = max(1, self._steps(self.cfg.final_speed_window) // self.cfg.chunk_steps)
        track = self.hold_track
        if len(track) <= window:
            return 0.0
        seconds = window * self.cfg.chunk_steps * self.m.opt.timestep
        return float(np.linalg.norm(track[-1] - track[-1 - window]) / seconds)

    def _verdict(self) -> TrialOutcome:
        cfg = self.cfg
        rise = self._rise()
        parts = self.touching_parts()
        slip = float(np.linalg.norm(self._object_in_palm() - self.grip))
        speed = self._final_speed()
        record = dict(lift_height=rise, slip=slip, sim_time=self.step_time,
                      hold_slip=self.hold_slip, final_speed=speed,
                      contacts=",".join(p for p in HAND_PARTS if p in parts),
                      opposed=opposed(parts))
        held = bool(parts) and rise >= cfg.success_lift and not self.stopped_early
        if not held:
            if self.max_rise >= cfg.success_lift:
                return TrialOutcome(False, "dropped", f"rose {self.max_rise * 100:.1f} cm, then "
                                    "fell", **record)
            return TrialOutcome(False, "not_lifted",
                                f"rose at most {self.max_rise * 100:.1f} cm", **record)
        if cfg.judge == "lift":
            return TrialOutcome(True, None, "lifted and held", **record)
        palm_rise = float(self.d.xpos[self.ix.palm_body, 2]) - self.palm_z0
        lag = palm_rise - rise
        if rise < cfg.follow_fraction * palm_rise or self.hold_slip > cfg.max_hold_slip \
                or speed > cfg.max_final_speed:
            return TrialOutcome(False, "slipped", f"lags the palm {lag * 100:.1f} cm, slips "
                                f"{self.hold_slip * 1000:.1f} mm over the hold, ends at "
                                f"{speed * 1000:.1f} mm/s", **record)
        if not record["opposed"]:
            return TrialOutcome(False, "not_opposed", "held from one side only ("
                                f"{record['contacts']})", **record)
        return TrialOutcome(True, None, "firm: follows the palm, held from opposing sides",
                            **record)

    # -- second protocol -------------------------------------------------------------------
    def _disturb(self, outcome: TrialOutcome) -> TrialOutcome:
        """Push the object along each of PUSH_DIRECTIONS; the outcome with disturb_* set."""
        cfg, chunk, ix = self.cfg, self.cfg.chunk_steps, self.ix
        ref_pos, ref_quat = self._object_in_palm(), self._object_turn_in_palm()
        weight = float(self.m.body_subtreemass[ix.object_body]) * float(-self.m.opt.gravity[2])
        shift = turn = 0.0
        failed_dir = ""
        for name, direction in PUSH_DIRECTIONS:
            self.d.xfrc_applied[ix.object_body, :3] = cfg.disturb_force * weight * np.array(
                direction, dtype=float)
            chunks = max(1, self._steps(cfg.disturb_time) // chunk)
            ends = self.roller.roll_still(chunks) if self.fast else None
            for k in range(chunks):
                if ends is None:
                    if error := self._advance(chunk):
                        self.d.xfrc_applied[ix.object_body] = 0.0
                        return _with_disturbance(outcome, False, shift, turn,
                                                 f"{name}: {error}", self.step_time)
                    pos, quat = self._object_in_palm(), self._object_turn_in_palm()
                else:
                    self.step_time = float(ends.time[k])
                    pos = in_palm(ends.palm_mat[k], ends.palm_pos[k], ends.object_pos[k])
                    quat = turn_in_palm(ends.palm_quat[k], ends.object_quat[k])
                shift = max(shift, float(np.linalg.norm(pos - ref_pos)))
                turn = max(turn, turn_degrees(ref_quat, quat))
                if shift > cfg.disturb_max_shift or turn > cfg.disturb_max_turn:
                    failed_dir = name
                    break
            if failed_dir:
                break
        self.d.xfrc_applied[ix.object_body] = 0.0
        self._moment("pushed")
        return _with_disturbance(outcome, not failed_dir, shift, turn, failed_dir,
                                 self.step_time)


def in_palm(palm_mat: np.ndarray, palm_pos: np.ndarray, object_pos: np.ndarray) -> np.ndarray:
    """Object position in the palm frame (the palm's rotation matrix, 9 values, transposed)."""
    return palm_mat.reshape(3, 3).T @ (object_pos - palm_pos)


def turn_in_palm(palm_quat: np.ndarray, object_quat: np.ndarray) -> np.ndarray:
    """Object orientation in the palm frame, as a unit quaternion."""
    return quat_mul(quat_conj(palm_quat), object_quat)


def _with_disturbance(outcome: TrialOutcome, ok: bool, shift: float, turn: float,
                      failed_dir: str, sim_time: float) -> TrialOutcome:
    return TrialOutcome(**{**outcome.as_dict(), "disturb_success": ok, "disturb_shift": shift,
                           "disturb_turn": turn, "disturb_fail": failed_dir,
                           "sim_time": sim_time})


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
