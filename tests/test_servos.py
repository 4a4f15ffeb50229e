"""The hand's joint servos (`hand.servos`): the model's position servos and Shadow Robot's
simulated PID controllers (graspwgan.sim.servos)."""

from __future__ import annotations

import dataclasses
import re

import mujoco
import numpy as np
import pytest

from graspwgan.core.errors import ConfigError
from graspwgan.core.params import HandConfig, Params
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.hand import compile_hand_scene, free_hand
from graspwgan.sim.postures import ACTUATORS, postures
from graspwgan.sim.servos import SHADOW_PID, servos_of
from tests.conftest import PARAMS

FAR = PrimitiveObject("far", "sphere", (0.01, 0.01, 0.01), 0.01, 1.0)


def hand(servos: str) -> HandConfig:
    return dataclasses.replace(Params.load(PARAMS).hand, servos=servos)


def test_shadow_servos_replace_every_servo_keeping_names_order_and_ranges():
    model, shadow = (compile_hand_scene(FAR, hand(s)) for s in ("model", "shadow"))
    names = [model.actuator(i).name for i in range(model.nu)]
    assert names == [shadow.actuator(i).name for i in range(shadow.nu)]
    assert (model.actuator_plugin == -1).all() and (shadow.actuator_plugin >= 0).all()
    np.testing.assert_array_equal(model.actuator_ctrlrange, shadow.actuator_ctrlrange)
    np.testing.assert_array_equal(model.actuator_trnid, shadow.actuator_trnid)
    limits = [SHADOW_PID[n.split(":A_")[1]].limit for n in names]
    np.testing.assert_allclose(shadow.actuator_forcerange[:, 1], limits)
    assert (servos_of(model), servos_of(shadow)) == ("model", "shadow")


def test_shadow_two_finger_pre_grasp_starts_the_thumb_rotated_and_nothing_else_differs():
    """Under Shadow's controllers the two-finger pinch starts with THJ4 at 0.5 (its thumb
    flexes ahead of its rotation, graspwgan.sim.postures); every other target is the model's."""
    for t in range(4):
        (pre_m, grip_m), (pre_s, grip_s) = postures(t, "model"), postures(t, "shadow")
        np.testing.assert_array_equal(grip_m, grip_s)
        changed = [ACTUATORS[i] for i in np.flatnonzero(pre_m != pre_s)]
        assert changed == (["THJ4"] if t == 0 else [])
    assert postures(0, "shadow")[0][ACTUATORS.index("THJ4")] == 0.5


def loaded_joint_error(servos: str, load: float, seconds: float) -> float:
    """How far the first finger's knuckle (the model's FFJ2) stands from its 0.8 rad target
    after `seconds` against a constant `load` (N·m), the hand alone in the air."""
    m, d, _ = free_hand(0, servos=servos)
    joint = m.joint("robot0:FFJ2")
    d.ctrl[m.actuator("robot0:A_FFJ2").id] = d.qpos[joint.qposadr[0]] = 0.8
    d.qfrc_applied[joint.dofadr[0]] = -load
    mujoco.mj_step(m, d, nstep=int(seconds / m.opt.timestep))
    return abs(0.8 - float(d.qpos[joint.qposadr[0]]))


def test_integral_term_brings_a_loaded_finger_back_to_its_target():
    """kp = 1 N·m/rad gives way by load / kp for good; Shadow's integral term (bounded at
    0.2 N·m on this joint) winds up against a 0.15 N·m load until the joint is back."""
    assert loaded_joint_error("model", 0.15, 15.0) == pytest.approx(0.15, abs=0.02)
    assert loaded_joint_error("shadow", 0.15, 15.0) < 0.02
    # past the integral bound the rest of the load is kp's again: (0.4 - 0.2) / 1
    assert loaded_joint_error("shadow", 0.4, 15.0) == pytest.approx(0.2, abs=0.03)


def test_unknown_servos_value_is_a_one_line_error(tmp_path):
    text = re.sub(r"(?m)^  servos: \w+", "  servos: stiff", PARAMS.read_text(), count=1)
    (tmp_path / "params.yaml").write_text(text)
    with pytest.raises(ConfigError, match="servos") as err:
        Params.load(tmp_path / "params.yaml")
    assert "\n" not in str(err.value)


def test_planner_profile_servos_must_be_the_hands(tmp_path):
    text = re.sub(r"(?m)^  servos: \w+", "  servos: model", PARAMS.read_text(), count=1)
    (tmp_path / "params.yaml").write_text(text)
    with pytest.raises(ConfigError, match=r"planner.profile_servos \(shadow\) must equal "
                                          r"hand.servos \(model\)"):
        Params.load(tmp_path / "params.yaml")
