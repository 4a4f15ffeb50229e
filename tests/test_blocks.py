"""Blocks of chunks stepped in C (`graspwgan.sim.blocks`) give the trial of chunk-by-chunk
stepping, bit for bit: successes, slips, drops (early stop), failed pushes, MuJoCo warnings."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from graspwgan.baselines.planner import plan_grasps
from graspwgan.core.config import load_section
from graspwgan.core.params import HandConfig, PlannerConfig, SimulationConfig
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim import blocks
from graspwgan.sim.hand import TRIAL_SENSORS, build_hand_scene
from graspwgan.sim.trial import Trial, TrialOutcome, compiled_model
from tests.conftest import PARAMS

OBJECTS = [
    PrimitiveObject("box", "box", (0.05, 0.06, 0.07), 0.126, 0.5),
    PrimitiveObject("wide_box", "box", (0.075, 0.08, 0.09), 0.32, 0.5),
    PrimitiveObject("cylinder", "cylinder", (0.06, 0.06, 0.12), 0.2, 0.5),
    PrimitiveObject("ball", "sphere", (0.055, 0.055, 0.055), 0.05, 0.5),
]


@pytest.fixture(scope="module")
def cfgs() -> tuple[HandConfig, SimulationConfig]:
    return load_section(PARAMS, "hand", HandConfig), load_section(PARAMS, "simulation",
                                                                  SimulationConfig)


@pytest.fixture(scope="module")
def cases() -> list[tuple[PrimitiveObject, np.ndarray]]:
    """Planner grasps, and the same moved 1-2 cm: they slip, drop, miss and collide."""
    planner = load_section(PARAMS, "planner", PlannerConfig)
    rng = np.random.default_rng(3)
    out = []
    for obj in OBJECTS:
        for g in plan_grasps(obj, planner, 3):
            out.append((obj, g))
            moved = g.copy()
            moved[:3] += rng.normal(scale=0.015, size=3)
            out.append((obj, moved))
    return out


def _run(obj, grasp, hand, sim, batched: bool) -> TrialOutcome:
    trial = Trial(compiled_model(obj, 0.0, hand), grasp, sim)
    trial.batched = batched
    return trial.run()


def test_blocks_give_the_chunk_by_chunk_trial(cfgs, cases):
    hand, sim = cfgs
    strong = dataclasses.replace(sim, disturb_force=4.0)  # some pushes break the grip
    reasons, pushes = set(), set()
    for obj, g in cases:
        for cfg in (sim, strong):
            slow = _run(obj, g, hand, cfg, batched=False)
            assert _run(obj, g, hand, cfg, batched=True) == slow, (obj.object_id, g)
            reasons.add(slow.reason)
            pushes.add((slow.success, slow.disturb_success))
    assert {None, "slipped"} <= reasons and reasons & {"dropped", "not_lifted"}
    assert {(True, True), (True, False)} <= pushes  # held pushes and broken ones both ran


def test_a_block_with_a_warning_is_replayed_chunk_by_chunk(cfgs, cases, monkeypatch):
    """A warning inside a block: the block is undone and stepped chunk by chunk, so the
    trial is that of chunk-by-chunk stepping (here the warning is only pretended)."""
    hand, sim = cfgs
    obj, g = cases[0]
    slow = _run(obj, g, hand, sim, batched=False)
    real = blocks.rollout.rollout
    warned = []

    def warn_once(model, data, *args, **kwargs):
        out = real(model, data, *args, **kwargs)
        if not warned:
            data[0].warning[mujoco.mjtWarning.mjWARN_BADQACC].number = 1
            warned.append(True)
        return out

    real_undo = blocks.Roller.undo
    undos = []

    def counted_undo(self):
        undos.append(self.d.warning.number.sum())
        real_undo(self)
        assert not self.d.warning.number.any()

    monkeypatch.setattr(blocks.rollout, "rollout", warn_once)
    monkeypatch.setattr(blocks.Roller, "undo", counted_undo)
    assert _run(obj, g, hand, sim, batched=True) == slow
    assert undos[0] == 1  # the pretended warning undid the first block


@pytest.mark.filterwarnings("ignore:Attaching a spec with an empty prefix")
def test_trial_sensors_leave_the_physics_unchanged(cfgs, cases):
    hand, sim = cfgs
    for obj, g in cases[:4]:
        spec = build_hand_scene(obj, hand, 0.0)
        for name, *_ in TRIAL_SENSORS:
            spec.delete(spec.sensor(name))
        bare = spec.compile()
        assert bare.nsensor == compiled_model(obj, 0.0, hand).nsensor - len(TRIAL_SENSORS)
        plain = Trial(bare, g, sim)
        plain.batched = False  # blocks read the trial sensors; chunk by chunk needs none
        assert plain.run() == _run(obj, g, hand, sim, batched=False)
