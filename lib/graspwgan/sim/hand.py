"""The floating Shadow Dexterous Hand, assembled with `mujoco.MjSpec` from gymnasium-robotics.

Palm frame (the frame every grasp vector refers to): the grasp pose is the pose of body
``robot0:palm`` in the world frame; its local −Y axis points out of the palm surface towards the
object (the palm collision box ends at y ≈ −0.011 m), +Z points along the fingers (knuckles at
z ≈ 0.095 m), and +X points towards the thumb/index side (the first finger's knuckle is at
x = +0.033 m, the little finger's at x < 0).

The hand model (meshes, kinematics, tendons, actuators) comes unmodified from the
`gymnasium-robotics` package's assets (see docs/THIRD_PARTY.md for its license); this module only
changes contact/solver settings and mounts it on a mocap-driven free joint.
"""

from __future__ import annotations

import contextlib
import functools
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from graspwgan.core.params import HandConfig, Servos
from graspwgan.core.rotations import quat_conj, quat_mul, rotate_vec
from graspwgan.scene.spec import OBJECT_BODY, PrimitiveObject, SceneObject, build_scene_spec
from graspwgan.sim.postures import postures
from graspwgan.sim.servos import drop_model_servos, with_shadow_servos

PREFIX = "robot0:"
MOUNT_BODY = "robot0:hand mount"
PALM_BODY = "robot0:palm"
MOCAP_BODY = "hand_target"
HAND_FREE_JOINT = "hand_free"
WRIST_ACTUATORS = ("robot0:A_WRJ1", "robot0:A_WRJ0")
_S, _XBODY = mujoco.mjtSensor, mujoco.mjtObj.mjOBJ_XBODY
# What a trial reads after each chunk, as sensors, so that `graspwgan.sim.blocks` can read it
# after every chunk of a block stepped in C: (name, type, body, reference body). They only
# read the state; the physics is the same with or without them.
TRIAL_SENSORS = (
    ("trial_palm_pos", _S.mjSENS_FRAMEPOS, PALM_BODY, ""),
    ("trial_palm_quat", _S.mjSENS_FRAMEQUAT, PALM_BODY, ""),
    ("trial_palm_x", _S.mjSENS_FRAMEXAXIS, PALM_BODY, ""),
    ("trial_palm_y", _S.mjSENS_FRAMEYAXIS, PALM_BODY, ""),
    ("trial_palm_z", _S.mjSENS_FRAMEZAXIS, PALM_BODY, ""),
    ("trial_object_pos", _S.mjSENS_FRAMEPOS, OBJECT_BODY, ""),
    ("trial_object_quat", _S.mjSENS_FRAMEQUAT, OBJECT_BODY, ""),
    ("trial_hand_contact", _S.mjSENS_CONTACT, OBJECT_BODY, MOUNT_BODY),  # contacts found
)




def asset_dir() -> Path:
    """The gymnasium-robotics hand assets (robot.xml, shared.xml, shared_asset.xml)."""
    import importlib.util

    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None or spec.origin is None:
        raise FileNotFoundError(
            "gymnasium-robotics is not installed: it provides the Shadow hand model "
            "(pip install gymnasium-robotics)"
        )
    path = Path(spec.origin).parent / "envs" / "assets" / "hand"
    if not (path / "robot.xml").is_file():
        raise FileNotFoundError(f"Shadow hand model not found at {path}/robot.xml")
    return path


def _hand_xml(assets: Path) -> str:
    meshdir = (assets.parent / "stls" / "hand").as_posix()
    texturedir = (assets.parent / "textures").as_posix()
    return f"""<mujoco>
  <compiler angle="radian" coordinate="local" meshdir="{meshdir}" texturedir="{texturedir}"/>
  <include file="{assets.as_posix()}/shared.xml"/>
  <asset><include file="{assets.as_posix()}/shared_asset.xml"/></asset>
  <worldbody><include file="{assets.as_posix()}/robot.xml"/></worldbody>
</mujoco>"""


@functools.cache
def _hand_template(servos: Servos = "model", visual: bool = True) -> mujoco.MjSpec:
    if not visual:
        hand = _hand_template(servos).copy()
        drop_visual_meshes(hand)
        return hand
    xml = _hand_xml(asset_dir())
    if servos == "model":
        return mujoco.MjSpec.from_string(xml)
    hand = mujoco.MjSpec.from_string(with_shadow_servos(xml, _hand_template("model")))
    drop_model_servos(hand)
    return hand


def load_hand_spec(servos: Servos = "model", visual: bool = True) -> mujoco.MjSpec:
    """A fresh spec of the bare hand with `servos` (graspwgan.sim.servos), with or without its
    visual meshes (`drop_visual_meshes`); parsed once per process, then copied (cheap)."""
    return _hand_template(servos, visual).copy()


def drop_visual_meshes(hand: mujoco.MjSpec) -> None:
    """Delete the mesh geoms that never collide (contype = conaffinity = 0: the hand's visual
    shells) and the meshes no geom is left using, in place.

    Meshes are most of what a compile does: without these 23 a hand scene compiles in about
    2 ms instead of 5, and a worker compiles one scene per (object, yaw). They move nothing:
    every hand body's mass and inertia come from its <inertial> element, not its geoms, and a
    geom that collides with nothing takes part in no contact (tests/test_simulation.py
    compares the models and the trials of both)."""
    for geom in list(hand.geoms):
        if geom.type == mujoco.mjtGeom.mjGEOM_MESH and geom.contype == 0 \
                and geom.conaffinity == 0:
            hand.delete(geom)
    used = {g.meshname for g in hand.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH}
    for mesh in list(hand.meshes):
        if mesh.name not in used:
            hand.delete(mesh)


def _configure_hand(hand: mujoco.MjSpec, cfg: HandConfig) -> None:
    for name in ("njmax", "nconmax", "nuser_jnt", "nuser_site", "nuser_tendon",
                 "nuser_actuator", "nuser_sensor"):
        setattr(hand, name, -1)  # let the scene size these; avoids attach-conflict warnings
    mount = hand.body(MOUNT_BODY)
    # The mount's orientation is given as euler in robot.xml: clear that alternative so the
    # quaternion we set (identity: mount frame = palm frame orientation) is the one compiled.
    mount.alt.euler = [0.0, 0.0, 0.0]
    mount.quat = [1.0, 0.0, 0.0, 0.0]
    mount.pos = [0.0, 0.0, 0.0]
    mount.add_freejoint(name=HAND_FREE_JOINT)
    for body in hand.bodies:
        # Gravity compensation: the finger servos (kp = 1 N·m/rad, ±1 N·m) sag under the
        # fingers' own weight otherwise, and the mocap weld need not carry the 5 kg arm.
        body.gravcomp = 1.0 if cfg.gravcomp else 0.0
    for geom in hand.geoms:
        # With a priority above the object's and the table's (0), a hand contact takes this
        # friction as configured; at equal priority MuJoCo would take the larger of the two.
        # Torsional and rolling friction stay at MuJoCo's defaults (docs/simulation.md).
        geom.friction = [cfg.friction, 0.005, 0.0001]
        geom.priority = cfg.priority


@contextlib.contextmanager
def _quiet_empty_prefix_warning() -> Iterator[None]:
    """An empty prefix keeps the model's own names (robot0:palm, ...); MuJoCo warns (in C and
    in Python) that such a spec may not round-trip to XML, which we never do."""
    previous = mujoco.get_mju_user_warning()

    def handler(msg: str) -> None:
        if "empty prefix" not in msg and previous is not None:
            previous(msg)

    mujoco.set_mju_user_warning(handler)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Attaching a spec with an empty prefix")
            yield
    finally:
        mujoco.set_mju_user_warning(previous)


def attach_hand(scene: mujoco.MjSpec, cfg: HandConfig, visual: bool = False) -> mujoco.MjSpec:
    """Add the floating hand (free joint welded to a mocap body) to a scene spec, in place;
    with `visual`, its visual meshes too (for pictures: the physics is the same without)."""
    hand = load_hand_spec(cfg.servos, visual)
    _configure_hand(hand, cfg)
    frame = scene.worldbody.add_frame()
    with _quiet_empty_prefix_warning():
        frame.attach_body(hand.body(MOUNT_BODY), "", "")
    scene.worldbody.add_body(name=MOCAP_BODY, mocap=True)
    weld = scene.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD, name="hand_weld", objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1=MOUNT_BODY, name2=MOCAP_BODY,
    )
    # anchor (3), relpos (3), relquat (4), torquescale: the default data vector of an MjSpec
    # weld is all zeros, which gives a zero (invalid) relquat and a wrong anchor.
    weld.data[:10] = [0, 0, 0, 0, 0, 0, 1, 0, 0, 0]
    weld.solref = list(cfg.weld_solref)
    opt = scene.option
    # Elliptic cones with impratio ~10: the single largest effect on grasp success measured
    # (195/240 vs 70/240 for MuJoCo's default pyramidal/1); soft pyramidal cones let the object
    # creep out of a fingertip grip.
    opt.cone = (mujoco.mjtCone.mjCONE_ELLIPTIC if cfg.cone == "elliptic"
                else mujoco.mjtCone.mjCONE_PYRAMIDAL)
    opt.impratio = cfg.impratio
    # Soft contacts let a held object creep out of a grip (power wraps at up to ~5 mm/s) that
    # friction could hold; MuJoCo's noslip post-solver is its remedy (docs/simulation.md).
    opt.noslip_iterations = cfg.noslip_iterations
    opt.timestep = cfg.timestep
    _add_trial_sensors(scene)
    return scene


def _add_trial_sensors(scene: mujoco.MjSpec) -> None:
    for name, kind, body, ref in TRIAL_SENSORS:
        sensor = scene.add_sensor(name=name, type=kind, objtype=_XBODY, objname=body)
        if ref:  # a contact sensor: the object's subtree against the hand's, count them
            sensor.reftype, sensor.refname = _XBODY, ref
            sensor.intprm[:3] = [1, 0, 1]  # data "found", no reduction, one slot


def build_hand_scene(obj: SceneObject, cfg: HandConfig, yaw: float = 0.0,
                     visual: bool = False) -> mujoco.MjSpec:
    """The table, `obj` (free, rotated by `yaw`) and the floating hand, as one spec; the
    hand's visual meshes only with `visual` (`attach_hand`)."""
    return attach_hand(build_scene_spec(obj, yaw, free=True), cfg, visual)


def compile_hand_scene(obj: SceneObject, cfg: HandConfig, yaw: float = 0.0,
                       visual: bool = False) -> mujoco.MjModel:
    """Compiled `build_hand_scene` (2 ms on one core of the development machine, 5 ms with
    `visual`)."""
    spec = build_hand_scene(obj, cfg, yaw, visual)
    with _quiet_empty_prefix_warning():
        return spec.compile()


@dataclass(frozen=True)
class HandIndex:
    """Addresses into a compiled hand scene, looked up once per model."""

    palm_body: int
    mount_body: int
    mocap_id: int
    object_body: int
    object_qpos: int
    hand_qpos: int
    hand_geoms: np.ndarray
    hand_parts: tuple[str, ...]  # HAND_PARTS name of each of `hand_geoms`
    object_geoms: np.ndarray  # a mesh object has one geom per convex part
    palm_in_mount: tuple[np.ndarray, np.ndarray]

    @classmethod
    def of(cls, model: mujoco.MjModel) -> HandIndex:
        def bid(name: str) -> int:
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)

        mount, palm = bid(MOUNT_BODY), bid(PALM_BODY)
        obj_jnt = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "object_free")
        hand_jnt = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, HAND_FREE_JOINT)
        hand_bodies = _subtree(model, mount)
        geoms = np.flatnonzero(np.isin(model.geom_bodyid, hand_bodies))
        return cls(
            palm_body=palm, mount_body=mount, mocap_id=int(model.body_mocapid[bid(MOCAP_BODY)]),
            object_body=bid("object"), object_qpos=int(model.jnt_qposadr[obj_jnt]),
            hand_qpos=int(model.jnt_qposadr[hand_jnt]),
            hand_geoms=geoms, hand_parts=tuple(hand_part(model.body(model.geom_bodyid[g]).name)
                                               for g in geoms),
            object_geoms=np.flatnonzero(model.geom_bodyid == bid("object")),
            palm_in_mount=_palm_in_mount(model, mount, palm),
        )


HAND_PARTS = ("palm", "th", "ff", "mf", "rf", "lf", "arm")
FINGERS = ("ff", "mf", "rf", "lf")


def hand_part(body_name: str) -> str:
    """Which part of the hand a body belongs to: the palm (with the little finger's
    metacarpal, which lies in it), the thumb, one of the four fingers, or the arm (forearm,
    wrist, mount) that never counts as gripping."""
    name = body_name.removeprefix(PREFIX)
    if name in ("palm", "lfmetacarpal"):
        return "palm"
    return name[:2] if name[:2] in HAND_PARTS else "arm"


def opposed(parts: set[str]) -> bool:
    """Contacts on opposing sides of the object: the thumb against at least one finger, or the
    palm against a finger or the thumb (a power wrap)."""
    fingers = bool(parts & set(FINGERS))
    return ("th" in parts and fingers) or ("palm" in parts and (fingers or "th" in parts))


def _subtree(model: mujoco.MjModel, root: int) -> np.ndarray:
    ids = [root]
    for b in range(root + 1, model.nbody):
        if model.body_parentid[b] in ids:
            ids.append(b)
    return np.array(ids)


def _palm_in_mount(model: mujoco.MjModel, mount: int, palm: int) -> tuple[np.ndarray, np.ndarray]:
    """Pose of the palm in the mount frame with the wrist at zero (compose the body chain)."""
    pos, quat = np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0])
    b = palm
    while b != mount:
        pos = model.body_pos[b] + rotate_vec(model.body_quat[b], pos)
        quat = quat_mul(model.body_quat[b], quat)
        b = model.body_parentid[b]
    return pos, quat


def mount_pose_for_palm(index: HandIndex, pos: np.ndarray, quat: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """The mount (free joint) pose that puts the palm frame at (pos, quat) in the world."""
    rel_pos, rel_quat = index.palm_in_mount
    mount_quat = quat_mul(quat, quat_conj(rel_quat))
    return np.asarray(pos) - rotate_vec(mount_quat, rel_pos), mount_quat


PRECISION_FINGERS = (("ff",), ("ff", "mf"), ("ff", "mf", "rf", "lf"))


def free_hand(grasp_type: int, timestep: float = 0.002, servos: Servos = "model"
              ) -> tuple[mujoco.MjModel, mujoco.MjData, HandIndex]:
    """The hand alone (its object far away, so nothing touches), palm at (1, 1, 1) and
    unrotated, in the pre-grasp posture of `grasp_type`, after a forward pass: for reading the
    hand's own geometry (grip profile, outline) from the model."""
    cfg = HandConfig(cone="elliptic", impratio=1.0, friction=1.0, priority=0, timestep=timestep,
                     gravcomp=True, weld_solref=(0.02, 1.0), servos=servos,
                     noslip_iterations=0)  # no contacts
    far = PrimitiveObject("far", "sphere", (0.01, 0.01, 0.01), 0.01, 1.0)
    m = compile_hand_scene(far, cfg)
    d = mujoco.MjData(m)
    ix = HandIndex.of(m)
    pos, quat = mount_pose_for_palm(ix, np.array([1.0, 1.0, 1.0]), np.array([1.0, 0, 0, 0]))
    d.qpos[ix.hand_qpos:ix.hand_qpos + 7] = [*pos, *quat]
    d.mocap_pos[ix.mocap_id], d.mocap_quat[ix.mocap_id] = pos, quat
    set_posture_qpos(m, d, postures(grasp_type, servos)[0])
    mujoco.mj_forward(m, d)
    return m, d, ix


def free_hand_tips(grasp_type: int, timestep: float, duration: float, servos: Servos = "model",
                   every: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Thumb tip and mean finger tip (palm frame) over time while a precision posture closes
    in free space under `servos`: the hand's real grip geometry, read from the model rather
    than guessed."""
    m, d, ix = free_hand(grasp_type, timestep, servos)
    d.ctrl[:] = postures(grasp_type, servos)[1]
    thumb, fingers = [], []
    for _ in range(int(duration / timestep) // every):
        thumb.append(_tip_in_palm(d, ix, "th"))
        fingers.append(np.mean([_tip_in_palm(d, ix, n) for n in PRECISION_FINGERS[grasp_type]],
                               axis=0))
        mujoco.mj_step(m, d, nstep=every)
    return np.array(thumb), np.array(fingers)


def _tip_in_palm(d: mujoco.MjData, ix: HandIndex, finger: str) -> np.ndarray:
    rel = d.site(f"robot0:S_{finger}tip").xpos - d.xpos[ix.palm_body]
    return rotate_vec(quat_conj(d.xquat[ix.palm_body]), rel)


def set_posture_qpos(m: mujoco.MjModel, d: mujoco.MjData, targets: np.ndarray) -> None:
    """Put actuated joints at their targets and coupled distal joints where the tendon wants
    them, so the trial does not start with a posture transient."""
    for a in range(m.nu):
        j = m.actuator_trnid[a, 0]
        d.qpos[m.jnt_qposadr[j]] = targets[a]
    for t in range(m.ntendon):
        adr, num = m.tendon_adr[t], m.tendon_num[t]
        lo, hi = m.tendon_range[t]
        if num != 2 or hi - lo > 0.01:
            continue
        (j_free, c_free), (j_act, c_act) = (
            (m.wrap_objid[adr + k], m.wrap_prm[adr + k]) for k in range(2))
        q = -c_act * d.qpos[m.jnt_qposadr[j_act]] / c_free
        lo_j, hi_j = m.jnt_range[j_free]
        d.qpos[m.jnt_qposadr[j_free]] = np.clip(q, lo_j, hi_j)
