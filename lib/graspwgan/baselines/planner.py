"""The hand-engineered grasp planner: the ground-truth upper baseline and the label source.

For an object at rest (yaw 0, centred at x = y = 0 on the table z = 0) it builds candidates of
the four grasp types from the shape, its dimensions and its symmetry, scores them, and returns
the best K. Candidates:

- top precision (two-, three-, all-finger): palm facing down, the thumb–finger pinch line laid
  along one horizontal axis of the object, the pinch point `precision_depth` below its top
  (spheres: at the equator). Where the tips meet an object of width w, and along which
  direction, is not guessed: `grip_profile` closes each precision posture in free space once
  and records the tip aperture, tip midpoint and pinch direction (about 36–50° off the palm's
  z axis, varying with the aperture), and the candidate puts that midpoint, at aperture
  w + `pinch_pad`, on the object. Boxes: along x and along y, each from both sides; round
  shapes: four headings (symmetric copies that differ only in the hand's heading).
- top power (only with `power_top`): palm pressed on the object's top, fingers curling over
  the far side. Off by default: on a table the fingers cannot get under the object and curl
  into a fist beside it (9 of 84 held under the firm judge; docs/simulation.md).
- side power (boxes and cylinders taller than `side_min_height`, at most
  `power_side_depth_max` deep along the approach; a ball rolls out of a side wrap): palm
  facing the object horizontally, thumb up, fingers wrapping around its vertical axis, from
  the four horizontal directions; at `side_height_fraction` of the height, but never more
  than `power_side_top_max` below the top (a taller part above the wrap tips into the
  closing hand and the object falls over).

Ranking heuristic (higher is better), explicit so a reader can predict the order:

    score = type_prior[type] + approach_prior[top|side] − |w − w_pref[type]| / width_scale

where w is the object's width across the grip (the extent along the pinch line for precision,
across the wrap for power) and w_pref the width each type holds best. A candidate whose w lies
outside the type's [w_min, w_max] is dropped. Ties (symmetric copies) keep generation order,
so the result is deterministic.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from graspwgan.core.grasp import GRASP_TYPES, make_grasp
from graspwgan.core.params import PlannerConfig
from graspwgan.core.rotations import mat_to_quat
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.hand import free_hand_tips


@dataclass(frozen=True)
class Candidate:
    grasp: np.ndarray
    score: float
    label: str


@dataclass(frozen=True)
class GripProfile:
    """How a precision posture closes in free space: thumb-to-fingers aperture over time, the
    midpoint between the tips and the pinch direction's angle in the palm x–z plane."""

    aperture: np.ndarray
    midpoint: np.ndarray
    angle: np.ndarray

    def at_width(self, width: float) -> tuple[np.ndarray, float] | None:
        """(tip midpoint in the palm frame, pinch angle) when the aperture first shrinks to
        `width`; None if the pre-grasp opening is already narrower."""
        if width > self.aperture[0]:
            return None
        i = int(np.argmax(self.aperture <= width)) if np.any(self.aperture <= width) else -1
        return self.midpoint[i], float(self.angle[i])


@functools.cache
def grip_profile(grasp_type: int, timestep: float, duration: float, servos: str = "model"
                 ) -> GripProfile:
    """Close the precision posture of `grasp_type` on nothing under `servos` and record the
    tips (cached)."""
    thumb, fingers = free_hand_tips(grasp_type, timestep, duration, servos)
    u = fingers - thumb
    return GripProfile(np.linalg.norm(u, axis=1), (thumb + fingers) / 2,
                       np.arctan2(u[:, 2], u[:, 0]))


def _top_rotation(theta: float) -> np.ndarray:
    """Palm facing down (palm −Y = world −z), palm x at heading `theta` in the table plane.

    Palm z then points at heading theta − 90°, so a palm-frame x–z direction at angle β
    (from palm x towards palm z) points at world heading theta − β."""
    x = np.array([np.cos(theta), np.sin(theta), 0.0])
    y = np.array([0.0, 0.0, 1.0])
    return np.column_stack([x, y, np.cross(x, y)])


def _side_rotation(approach_heading: float) -> np.ndarray:
    """Palm facing the object horizontally along `approach_heading`, thumb (palm x) up."""
    a = np.array([np.cos(approach_heading), np.sin(approach_heading), 0.0])
    x, y = np.array([0.0, 0.0, 1.0]), -a
    return np.column_stack([x, y, np.cross(x, y)])


def _place(rot: np.ndarray, target: np.ndarray, point_in_palm: np.ndarray) -> np.ndarray:
    """Palm position that puts palm-frame point `point_in_palm` at world point `target`."""
    return target - rot @ point_in_palm


def _extent(obj: PrimitiveObject, heading: float) -> float:
    """Width of the object along a horizontal direction (boxes: along their axes only)."""
    if obj.shape == "box":
        return obj.size[0] if np.isclose(np.cos(heading) ** 2, 1.0) else obj.size[1]
    return obj.size[0]


HEADINGS = (0.0, np.pi / 2, np.pi, 3 * np.pi / 2)  # the symmetric copies of every candidate


Raw = list[tuple[np.ndarray, int, str, float]]  # grasp, type index, label, grip width


def _precision(obj: PrimitiveObject, cfg: PlannerConfig) -> Raw:
    """Top pinches: the grip profile says where the tips meet an object of this width."""
    out = []
    h = obj.size[2]
    depth = min(cfg.precision_depth, cfg.precision_depth_fraction * h)
    if obj.shape == "sphere":
        depth = h / 2  # pinch a ball at its equator: above it, the squeeze pops the ball out
    for alpha in HEADINGS:
        width = _extent(obj, alpha)
        for t in range(3):
            profile = grip_profile(t, cfg.profile_timestep, cfg.profile_time,
                                   cfg.profile_servos)
            contact = profile.at_width(width + cfg.pinch_pad)
            if contact is None:
                continue
            mid, beta = contact
            rot = _top_rotation(alpha + beta)
            pos = _place(rot, np.array([0.0, 0.0, h - depth]), mid)
            # never lower than a palm gap over the top, nor so low the tips dig into the table
            pos[2] = max(pos[2], h + cfg.palm_gap, cfg.min_palm_height)
            pinch_z = pos[2] + mid[1]
            if obj.shape == "sphere" and pinch_z - h / 2 > cfg.round_pinch_above * h / 2:
                continue  # the palm would hit the ball before the tips reach its equator
            out.append((make_grasp(pos, mat_to_quat(rot), t), t, f"top-{np.rad2deg(alpha):.0f}",
                        width))
    return out


def _power(obj: PrimitiveObject, cfg: PlannerConfig) -> Raw:
    return (_top_power(obj, cfg) if cfg.power_top else []) + _side_power(obj, cfg)


def _top_power(obj: PrimitiveObject, cfg: PlannerConfig) -> Raw:
    out = []
    h = obj.size[2]
    power = GRASP_TYPES.index("power")
    cx, cz = cfg.power_top_center
    for alpha in HEADINGS:
        # fingers (palm z) along `alpha`: the wrap spans the object's extent along alpha
        rot = _top_rotation(alpha + np.pi / 2)
        half = h / 2
        target = np.array([0.0, 0.0, half])
        pos = _place(rot, target, np.array([cx, -(cfg.power_top_gap + half), cz]))
        out.append((make_grasp(pos, mat_to_quat(rot), power), power,
                    f"top-power-{np.rad2deg(alpha):.0f}", _extent(obj, alpha)))
    return out


def _side_power(obj: PrimitiveObject, cfg: PlannerConfig) -> Raw:
    out: Raw = []
    h = obj.size[2]
    if h < cfg.side_min_height or obj.shape == "sphere":
        return out  # too short for the forearm to clear the table; a ball rolls out of a wrap
    power = GRASP_TYPES.index("power")
    sx, sz = cfg.power_side_center
    for alpha in HEADINGS:
        depth = _extent(obj, alpha)
        if depth > cfg.power_side_depth_max:
            continue  # the curled fingers cannot reach round the far side
        rot = _side_rotation(alpha)
        radius = depth / 2
        height = max(cfg.side_height_fraction * h, h - cfg.power_side_top_max)
        target = np.array([0.0, 0.0, height])
        pos = _place(rot, target, np.array([sx, -(cfg.power_side_gap + radius), sz]))
        out.append((make_grasp(pos, mat_to_quat(rot), power), power,
                    f"side-power-{np.rad2deg(alpha):.0f}", _extent(obj, alpha + np.pi / 2)))
    return out


def candidate_grasps(obj: PrimitiveObject, cfg: PlannerConfig) -> list[Candidate]:
    """All feasible candidates for `obj`, best first (see the module docstring for the score)."""
    cands = []
    for grasp, t, label, width in _precision(obj, cfg) + _power(obj, cfg):
        if not cfg.width_min[t] <= width <= cfg.width_max[t]:
            continue
        approach = cfg.side_prior if label.startswith("side") else cfg.top_prior
        score = cfg.type_prior[t] + approach - abs(width - cfg.width_pref[t]) / cfg.width_scale
        cands.append(Candidate(grasp, float(score), f"{GRASP_TYPES[t]}:{label}"))
    order = sorted(range(len(cands)), key=lambda i: -cands[i].score)  # stable: ties keep order
    return [cands[i] for i in order]


def plan_grasps(obj: PrimitiveObject, cfg: PlannerConfig, k: int) -> np.ndarray:
    """The top `k` grasps, shape (K, 11), best first; fewer if fewer are feasible."""
    cands = candidate_grasps(obj, cfg)[:k]
    if not cands:
        return np.zeros((0, 11))
    return np.stack([c.grasp for c in cands])
