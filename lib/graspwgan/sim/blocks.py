"""Many chunks of a trial stepped in one C call (`mujoco.rollout`), read at every chunk end.

Why: between chunks a trial reads a few numbers (palm and object pose, whether the hand touches
the object). Calling `mj_step` once per chunk put Python after every 10 physics steps, about a
fifth of a trial's time. `mujoco.rollout` steps the same per-step inputs (finger targets, mocap
pose, external force) in C and records every step's sensors. After a chunk, `d.xpos` holds the
kinematics of the state before the chunk's last step, which is exactly what that step's frame
sensors read, and the hand-object contact sensor counts the contacts `d.contact` holds then.
So the readings, and the state after the block, equal those of stepping chunk by chunk, bit for
bit (tests/test_blocks.py runs both ways).

Where a block cannot stand in for its chunks (MuJoCo warned, the state ended non-finite, or
the trial must inspect a chunk the sensors do not cover), `Roller.undo` puts the MjData back to
the block's start, warm start included, and the trial steps chunk by chunk from there.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from graspwgan.sim.hand import TRIAL_SENSORS

State = mujoco.mjtState
# What a trial changes between chunks; everything else evolves by itself.
CONTROL = (State.mjSTATE_CTRL | State.mjSTATE_MOCAP_POS | State.mjSTATE_MOCAP_QUAT
           | State.mjSTATE_XFRC_APPLIED)
PHYSICS = State.mjSTATE_FULLPHYSICS  # rollout's initial state and its per-step output
EVERYTHING = State.mjSTATE_INTEGRATION  # physics, inputs and warm start: an exact snapshot


@dataclass(frozen=True)
class ChunkEnds:
    """The trial's readings after each chunk of a block, one row per chunk."""

    time: np.ndarray  # (n,)
    palm_pos: np.ndarray  # (n, 3), as d.xpos of the palm
    palm_mat: np.ndarray  # (n, 9), as d.xmat of the palm
    palm_quat: np.ndarray  # (n, 4), as d.xquat of the palm
    object_pos: np.ndarray  # (n, 3)
    object_quat: np.ndarray  # (n, 4)
    hand_contact: np.ndarray  # (n,) bool: any contact between the object and the hand


def _sensor_slices(model: mujoco.MjModel) -> dict[str, slice]:
    out = {}
    for name, *_ in TRIAL_SENSORS:
        s = model.sensor(name)
        out[name] = slice(int(s.adr[0]), int(s.adr[0] + s.dim[0]))
    return out


class Roller:
    """Steps blocks of chunks of one trial's MjData, keeping the block's start to undo it."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, chunk_steps: int):
        self.m, self.d, self.chunk = model, data, chunk_steps
        self.slices = _sensor_slices(model)
        self.snapshot = np.empty(mujoco.mj_stateSize(model, EVERYTHING))
        self._state0 = np.empty((1, mujoco.mj_stateSize(model, PHYSICS)))
        self._ncontrol = mujoco.mj_stateSize(model, CONTROL)

    def control(self) -> np.ndarray:
        """The inputs set in the MjData now, as one rollout control vector."""
        out = np.empty(self._ncontrol)
        mujoco.mj_getState(self.m, self.d, out, CONTROL)
        return out

    def roll_still(self, chunks: int) -> ChunkEnds | None:
        """`roll` for `chunks` chunks with the inputs held as they are now (a hold, a push)."""
        return self.roll(np.tile(self.control(), (chunks, 1)))

    def roll(self, controls: np.ndarray) -> ChunkEnds | None:
        """Step one chunk per row of `controls`; None (and the block undone) if MuJoCo warned
        or the state ended non-finite, so the caller replays it chunk by chunk."""
        m, d = self.m, self.d
        mujoco.mj_getState(m, d, self.snapshot, EVERYTHING)
        mujoco.mj_getState(m, d, self._state0[0], PHYSICS)
        per_step = np.repeat(np.asarray(controls, dtype=np.float64), self.chunk, axis=0)
        nstep = len(per_step)
        state = np.empty((1, nstep, self._state0.shape[1]))
        sensors = np.empty((1, nstep, m.nsensordata))
        rollout.rollout([m], [d], self._state0, per_step[None], control_spec=CONTROL,
                        skip_checks=True, nstep=nstep,
                        initial_warmstart=d.qacc_warmstart[None].copy(),
                        state=state, sensordata=sensors)
        if d.warning.number.any() or not (np.isfinite(d.qpos).all()
                                          and np.isfinite(d.qvel).all()):
            self.undo()
            return None
        ends = sensors[0, self.chunk - 1::self.chunk]
        return self._readings(state[0, self.chunk - 1::self.chunk, 0], ends)

    def undo(self) -> None:
        """Back to the start of the last block (state, inputs, warm start; no warnings)."""
        mujoco.mj_setState(self.m, self.d, self.snapshot, EVERYTHING)
        self.d.warning.number[:] = 0  # a block runs only after chunks without warnings

    def _readings(self, time: np.ndarray, ends: np.ndarray) -> ChunkEnds:
        s = self.slices
        axes = np.stack([ends[:, s["trial_palm_x"]], ends[:, s["trial_palm_y"]],
                         ends[:, s["trial_palm_z"]]], axis=-1)  # columns of xmat
        return ChunkEnds(
            time=time, palm_pos=ends[:, s["trial_palm_pos"]],
            palm_mat=axes.reshape(len(ends), 9), palm_quat=ends[:, s["trial_palm_quat"]],
            object_pos=ends[:, s["trial_object_pos"]],
            object_quat=ends[:, s["trial_object_quat"]],
            hand_contact=ends[:, s["trial_hand_contact"]][:, 0] > 0)
