"""Fixed pre-grasp and grasp postures of the Shadow hand's finger actuators, one pair per type.

Targets are for the 20 position actuators of the gymnasium-robotics hand, in model order
(radians); the two wrist actuators are held at 0 so the palm frame is the commanded pose. The
finger servos are weak (kp = 1 N·m/rad, ±0.7–0.9 N·m), so each grasp posture commands the
fingers well *past* the point of contact: the residual error is the grip force.

Rationale per type (J2 = knuckle flexion, J1 = middle/distal flexion, the distal joint J0
follows J1 through a tendon coupling):

- two_finger_precision: thumb and first finger pinch at their tips; the other three fingers stay
  straight along the palm, out of the way of a small object under the pinch.
- three_finger_precision: thumb against first and middle finger tips (tips meet near
  palm-frame (0.022, -0.08, 0.093)); ring and little stay straight.
- all_finger_precision: thumb against the four finger tips, the little finger's metacarpal
  cupped slightly so its tip reaches the line of the others; for larger objects held at the tips.
- power: all fingers wrap (J2 = J1 = 1.4) and the thumb swings round (THJ4 0.3 -> 1.0) and
  closes over them; the object is pressed into the palm. The pre-grasp thumb is only slightly
  rotated (THJ4 = 0.3, not DESIGN.md's 1.0): opposed from the start it hangs ~3 cm below the
  palm and collides with flat tops (measured: start_collision on every box/cylinder top grasp).

Under Shadow's own joint controllers (`hand.servos: shadow`) the thumb flexes (THJ2, P 1.5
N·m/rad) ahead of its rotation (THJ4, P 1.0), so from the two-finger pre-grasp above it swings
in low and meets the end of a narrow box before the first finger arrives: 2 of 54 planner box
pinches lifted on the 1,200 default primitives. That pre-grasp therefore starts the thumb
rotated to THJ4 = 0.5: box pinches 48 of 54, cylinder pinches 64 of 64 (0.45: boxes 38 of 54;
0.53: cylinders 50 of 64; docs/simulation.md). The other types and the model's servos keep the
postures above.

Postures from the feasibility study in ../shared/DESIGN.md (measured on Menagerie's hand and
mapped to gymnasium-robotics names: each joint index one lower, THJ1/THJ0 signs flipped), then
tuned against this simulator (see the planner's tuning notes).
"""

from __future__ import annotations

import numpy as np

from graspwgan.core.grasp import GRASP_TYPES
from graspwgan.core.params import Servos

ACTUATORS: tuple[str, ...] = (
    "WRJ1", "WRJ0",
    "FFJ3", "FFJ2", "FFJ1",
    "MFJ3", "MFJ2", "MFJ1",
    "RFJ3", "RFJ2", "RFJ1",
    "LFJ4", "LFJ3", "LFJ2", "LFJ1",
    "THJ4", "THJ3", "THJ2", "THJ1", "THJ0",
)


def _posture(**targets: float) -> np.ndarray:
    unknown = set(targets) - set(ACTUATORS)
    if unknown:
        raise KeyError(f"unknown actuator(s) {sorted(unknown)}; known: {ACTUATORS}")
    q = np.zeros(len(ACTUATORS))
    for name, value in targets.items():
        q[ACTUATORS.index(name)] = value
    return q


# (pre-grasp, grasp) per grasp type, in GRASP_TYPES order.
POSTURES: dict[str, tuple[np.ndarray, np.ndarray]] = {
    "two_finger_precision": (
        _posture(FFJ2=0.3, FFJ1=0.1, THJ4=0.3, THJ3=0.3),
        _posture(FFJ2=1.2, FFJ1=0.7, THJ4=0.63, THJ3=1.22, THJ2=0.1),
    ),
    "three_finger_precision": (
        _posture(FFJ2=0.3, FFJ1=0.1, MFJ2=0.3, MFJ1=0.1, THJ4=0.3, THJ3=0.3),
        _posture(FFJ2=1.2, FFJ1=0.6, MFJ2=1.2, MFJ1=0.6, THJ4=0.63, THJ3=1.22, THJ2=0.1),
    ),
    "all_finger_precision": (
        _posture(FFJ2=0.3, FFJ1=0.1, MFJ2=0.3, MFJ1=0.1, RFJ2=0.3, RFJ1=0.1, LFJ2=0.3,
                 LFJ1=0.1, THJ4=0.3, THJ3=0.3),
        _posture(FFJ2=1.2, FFJ1=0.6, MFJ2=1.2, MFJ1=0.6, RFJ2=1.2, RFJ1=0.6, LFJ4=0.3,
                 LFJ2=1.2, LFJ1=0.6, THJ4=0.63, THJ3=1.22, THJ2=0.1),
    ),
    "power": (
        _posture(FFJ2=0.1, FFJ1=0.1, MFJ2=0.1, MFJ1=0.1, RFJ2=0.1, RFJ1=0.1, LFJ2=0.1,
                 LFJ1=0.1, THJ4=0.3),
        _posture(FFJ2=1.4, FFJ1=1.4, MFJ2=1.4, MFJ1=1.4, RFJ2=1.4, RFJ1=1.4, LFJ4=0.3,
                 LFJ2=1.4, LFJ1=1.4, THJ4=1.0, THJ3=1.22, THJ1=-0.5, THJ0=-1.0),
    ),
}
assert tuple(POSTURES) == GRASP_TYPES

# Pre-grasp targets that differ under Shadow's controllers (see the module docstring).
SHADOW_PRE_GRASP: dict[str, dict[str, float]] = {"two_finger_precision": {"THJ4": 0.5}}


def postures(grasp_type: int, servos: Servos = "model") -> tuple[np.ndarray, np.ndarray]:
    """(pre-grasp, grasp) actuator targets for grasp type index `grasp_type`, closed by
    `servos` (graspwgan.sim.servos)."""
    name = GRASP_TYPES[grasp_type]
    pre, grasp = POSTURES[name][0].copy(), POSTURES[name][1].copy()
    if servos == "shadow":
        for actuator, value in SHADOW_PRE_GRASP.get(name, {}).items():
            pre[ACTUATORS.index(actuator)] = value
    return pre, grasp
