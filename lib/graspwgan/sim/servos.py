"""The hand's joint servos: the model's position servos, or Shadow Robot's own simulated
controllers (params.yaml `hand.servos`).

The gymnasium-robotics model drives every joint with a proportional position servo (kp = 1
N·m/rad on fingers and thumb, torque limits 0.72-2.4 N·m). Shadow Robot's own simulation of
the hand (shadow-robot/sr_common, `sr_description/hand/config/rh_controller_gazebo.yaml`) runs a
PID position controller per joint instead: the same proportional gain on the finger joints,
softer on the thumb's base, an integral term bounded by `i_clamp`, a derivative term, and a
`max_force` torque limit. The integral term is what matters for a grasp: it winds up against a
steady load until the joint is back at its target (or the bound is reached), so a pinch does not
sag by load / kp. MuJoCo's first-party `mujoco.pid` actuator plugin computes exactly this law
(`imax` bounds the integral term's torque, as `i_clamp` does), in C, so blocks stepped by
`mujoco.rollout` keep it.

Joint names differ: the model counts from the tip (its FFJ3 is Shadow's FFJ4, its THJ4 Shadow's
THJ5, its WRJ1 Shadow's WRJ2). Shadow's J0 controller commands the coupled J1 + J2; the model's
J1 actuator drives the middle joint with the distal one coupled to it (J1 = J2), so J0's gains
per radian of J1 + J2 are doubled per radian of the middle joint; its torque terms are kept.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import mujoco
import numpy as np

from graspwgan.core.params import Servos

PID_SUFFIX = "__pid"  # the plugin actuators' names until the model's servos they replace are gone


@dataclass(frozen=True)
class Pid:
    """One joint's PID position controller: gains in N·m per rad (per rad·s, per rad/s), the
    integral term's torque bound and the output torque bound, N·m."""

    kp: float
    ki: float
    imax: float
    kd: float
    limit: float


_J3_J4 = Pid(kp=1.0, ki=0.2, imax=0.2, kd=0.05, limit=1.0)  # Shadow's FFJ3/FFJ4, LFJ5, ...
_J0 = Pid(kp=2 * 0.5, ki=2 * 0.1, imax=0.05, kd=2 * 0.005, limit=1.0)  # Shadow's FFJ0 (J1 + J2)
# rh_controller_gazebo.yaml, keyed by the model's joint (its numbering; Shadow's in comments).
SHADOW_PID: dict[str, Pid] = {
    "WRJ1": Pid(kp=8.0, ki=1.5, imax=0.5, kd=0.2, limit=10.0),  # WRJ2
    "WRJ0": Pid(kp=10.0, ki=1.5, imax=0.8, kd=1.0, limit=5.0),  # WRJ1
    "THJ4": Pid(kp=0.4, ki=0.1, imax=0.4, kd=0.05, limit=3.0),  # THJ5, base rotation
    "THJ3": Pid(kp=1.0, ki=0.4, imax=0.3, kd=0.0, limit=2.0),  # THJ4
    "THJ2": Pid(kp=0.5, ki=0.2, imax=0.2, kd=0.0, limit=1.0),  # THJ3, hub
    "THJ1": Pid(kp=1.5, ki=0.7, imax=0.4, kd=0.0, limit=1.0),  # THJ2
    "THJ0": Pid(kp=1.0, ki=0.2, imax=0.2, kd=0.0, limit=1.0),  # THJ1, distal
    "LFJ4": _J3_J4,  # LFJ5, the little finger's metacarpal
    **{f"{f}J{j}": _J3_J4 for f in ("FF", "MF", "RF", "LF") for j in (3, 2)},
    **{f"{f}J1": _J0 for f in ("FF", "MF", "RF", "LF")},
}


def servos_of(model: mujoco.MjModel) -> Servos:
    """Which `Servos` drive `model`'s hand: its actuators are Shadow's PID plugins or not (a
    trial reads it from the compiled model, so it needs no params of its own)."""
    return "shadow" if bool(np.any(model.actuator_plugin >= 0)) else "model"


def _joint(actuator_name: str) -> str:
    match = re.search(r"A_(\w+J\d)$", actuator_name)
    if match is None or match.group(1) not in SHADOW_PID:
        raise ValueError(f"actuator {actuator_name!r} has no Shadow controller")
    return match.group(1)


def _pid_element(actuator: mujoco.MjsActuator) -> str:
    pid = SHADOW_PID[_joint(actuator.name)]
    joint = actuator.target
    lo, hi = (float(x) for x in actuator.ctrlrange)
    config = "".join(f'<config key="{k}" value="{v!r}"/>' for k, v in
                     (("kp", pid.kp), ("ki", pid.ki), ("imax", pid.imax), ("kd", pid.kd)))
    return (f'<plugin name="{actuator.name}{PID_SUFFIX}" joint="{joint}" plugin="mujoco.pid" '
            f'actdim="1" ctrllimited="true" ctrlrange="{lo!r} {hi!r}" forcelimited="true" '
            f'forcerange="{-pid.limit!r} {pid.limit!r}">{config}</plugin>')


def with_shadow_servos(hand_xml: str, model_servos: mujoco.MjSpec) -> str:
    """`hand_xml` with a PID actuator (plugin) for every position servo of `model_servos`, the
    same hand parsed as is; `drop_model_servos` then removes the servos they replace. (The
    MjSpec plugin API cannot yet build these actuators, so they go through the XML.)"""
    elements = "".join(_pid_element(a) for a in model_servos.actuators)
    extension = '<extension><plugin plugin="mujoco.pid"/></extension>'
    head, tail = hand_xml.split("<mujoco>", 1)
    body, end = tail.rsplit("</mujoco>", 1)
    return f"{head}<mujoco>{extension}{body}<actuator>{elements}</actuator></mujoco>{end}"


def drop_model_servos(hand: mujoco.MjSpec) -> None:
    """Delete the position servos that PID actuators replace and give those their names, so
    the actuator order (what `ctrl` indexes) and names stay the model's."""
    replaced = {a.name.removesuffix(PID_SUFFIX) for a in hand.actuators
                if a.name.endswith(PID_SUFFIX)}
    for actuator in [a for a in hand.actuators if a.name in replaced]:
        hand.delete(actuator)
    for actuator in hand.actuators:
        actuator.name = actuator.name.removesuffix(PID_SUFFIX)
