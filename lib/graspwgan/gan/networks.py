"""Generator and critic of the conditional WGAN (after Patzelt et al., ESANN 2019, Fig. 2).

Both networks take the raw depth image in metres and normalise it themselves
(`normalise_depth`), so a saved generator needs only its file to be used. Both work in the
*network space* of grasps (`to_network_space`):

- the position is that of a fixed palm-frame point of the grasp's type (`model.grasp_points`:
  where that type's fingers close) rather than the palm origin. The palm origin sits ~12 cm
  behind where the fingers meet, so in world coordinates every orientation error would also
  move the position; the grasp point sits on the object whatever the approach, which decouples
  the two. One point per type, because the types close in different places (the power grasp
  ~6 cm from the pinches): with one shared point, the grasp points of a round object's
  yaw-symmetric labels lay on a ring of 4-5 cm radius instead of on its axis;
- it is expressed relative to a workspace centre in units of its half-extent, so that one
  centimetre of position error weighs comparably to a few degrees of rotation under the
  critic's 1-Lipschitz constraint (in metres a 1-Lipschitz critic could barely tell grasps 1 cm
  apart). Quaternion and type are unchanged. The map is exactly invertible.

Generator: (z ~ U[-1,1]^latent_dim, depth) → [p (tanh, network space), unit q with qw >= 0,
softmax over the four types]; leaky ReLU; batch norm. With `model.type_from: head` the type is
not one of its outputs: a type head gives p(type | depth), z_1's quantile under it picks the
type (`quantile_types`), and the pose is generated for that type from the rest of z_1's range
and the other latents. Each type then has the whole latent square for its poses, with no seam
between two types for the pose to cross. Critic: (grasp, depth) → score; leaky
ReLU; no batch norm (it would couple the samples of a batch and break the per-sample gradient
penalty).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import torch
from torch import nn

from graspwgan.core.config import from_dict
from graspwgan.core.errors import ConfigError
from graspwgan.core.grasp import GRASP_DIM, GRASP_TYPES, TYPE
from graspwgan.core.params import DEPTH_SIDE, CameraConfig, ModelConfig
from graspwgan.gan.heading import HeadingFrame, half_turn_representative, turn_about_z

MODEL_FORMAT = "graspwgan.{kind}/1"  # .format(kind="generator" | "critic")
SURVIVAL_PREFIX = "survival_head."  # a saved generator's survival head weights, where fitted




@dataclass(frozen=True)
class DepthRange:
    """The camera's near/far range (metres) that maps depth to [-1, 1]."""

    near: float
    far: float

    def __post_init__(self) -> None:
        if not self.near < self.far:
            raise ConfigError(f"depth range: near ({self.near}) must be below far ({self.far})")


def normalise_depth(depth: torch.Tensor, rng: DepthRange) -> torch.Tensor:
    """Map depth in metres to [-1, 1]: near → -1, far (and misses) → +1, clipped outside.

    The one place the network's view of a depth image is defined; training and sampling both
    pass raw metres and the networks call this.
    """
    scaled = 2.0 * (depth - rng.near) / (rng.far - rng.near) - 1.0
    return scaled.clamp(-1.0, 1.0)


def to_network_space(grasps: torch.Tensor, cfg: ModelConfig,
                     heading: torch.Tensor | None = None, half_turn: bool = False
                     ) -> torch.Tensor:
    """Grasps in metres → the space the networks see (grasp point, centred and scaled).

    With `heading` (N,), each grasp is first turned by −heading about the world z axis: the
    frame of `train.<dataset>.frame: footprint` (graspwgan.gan.heading). With `half_turn`, it is
    then replaced by its half-turn representative (train.<dataset>.symmetry; the inverse below
    returns that representative).
    """
    if heading is not None:
        grasps = turn_about_z(grasps, -heading)
    if half_turn:
        grasps = half_turn_representative(grasps)
    centre, half, point = _position_affine(grasps, cfg)
    grasp_point = grasps[:, :3] + rotate(grasps[:, 3:7], point)
    return torch.cat([(grasp_point - centre) / half, grasps[:, 3:]], dim=1)


def from_network_space(grasps: torch.Tensor, cfg: ModelConfig,
                       heading: torch.Tensor | None = None) -> torch.Tensor:
    """Inverse of `to_network_space`: the palm origin back in metres (and in the world frame).

    The point is that of the most probable type in both directions, so the map is exactly
    invertible for soft (generated) types too, and the grasp executed, whose type is that
    argmax, puts its own closing point where the generator placed it.
    """
    centre, half, point = _position_affine(grasps, cfg)
    palm = grasps[:, :3] * half + centre - rotate(grasps[:, 3:7], point)
    world = torch.cat([palm, grasps[:, 3:]], dim=1)
    return world if heading is None else turn_about_z(world, heading)


def rotate(quat: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vector(s) v by unit quaternions (N, 4) in (w, x, y, z) order."""
    w, xyz = quat[:, :1], quat[:, 1:]
    v = v.expand_as(xyz)
    t = 2.0 * torch.linalg.cross(xyz, v, dim=1)
    return v + w * t + torch.linalg.cross(xyz, t, dim=1)


def _position_affine(like: torch.Tensor, cfg: ModelConfig
                     ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    def tensor(values: tuple[float, ...]) -> torch.Tensor:
        return torch.tensor(values, dtype=like.dtype, device=like.device)

    points = torch.tensor(cfg.grasp_points, dtype=like.dtype, device=like.device)
    return (tensor(cfg.position_center), tensor(cfg.position_half_extent),
            points[like[:, TYPE].argmax(dim=1)])


class DepthEncoder(nn.Module):
    """Stride-2 3x3 convolutions over the normalised 32x32 image, then a linear feature layer."""

    def __init__(self, cfg: ModelConfig, depth_range: DepthRange, batch_norm: bool) -> None:
        super().__init__()
        self.depth_range = depth_range
        layers: list[nn.Module] = []
        channels, side = 1, DEPTH_SIDE
        for out in cfg.conv_channels:
            layers.append(nn.Conv2d(channels, out, 3, stride=2, padding=1, bias=not batch_norm))
            if batch_norm:
                layers.append(nn.BatchNorm2d(out))
            layers.append(nn.LeakyReLU(cfg.leaky_slope))
            channels, side = out, (side + 1) // 2
        layers += [nn.Flatten(), nn.Linear(channels * side * side, cfg.depth_features),
                   nn.LeakyReLU(cfg.leaky_slope)]
        self.net = nn.Sequential(*layers)

    def forward(self, depth: torch.Tensor) -> torch.Tensor:
        """Depth (N, 1024) or (N, 32, 32) in metres → features (N, depth_features)."""
        image = normalise_depth(depth.reshape(-1, 1, DEPTH_SIDE, DEPTH_SIDE), self.depth_range)
        return self.net(image)


def _mlp(sizes: list[int], slope: float, batch_norm: bool) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:], strict=True):
        layers.append(nn.Linear(a, b, bias=not batch_norm))
        if batch_norm:
            layers.append(nn.BatchNorm1d(b))
        layers.append(nn.LeakyReLU(slope))
    return nn.Sequential(*layers)


def quantile_types(probs: torch.Tensor, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Types (N, 4) one-hot and pose latents (N, dim) from type probabilities (N, 4) and z.

    u = (z_1 + 1) / 2 falls in one type's interval of the cumulative probabilities; that is the
    type, and u's place within the interval, stretched back to [-1, 1], replaces z_1. Given the
    type, the pose latent is therefore U[-1,1]^dim again, and the type regions of z are bands
    along z_1 as wide as their probabilities. Comparisons, not searchsorted: vmap and jacfwd
    (graspwgan.gan.latents) go through it.
    """
    u = ((z[:, :1] + 1.0) / 2.0).clamp(0.0, 1.0)
    upper = probs.cumsum(dim=1)
    index = (u >= upper[:, :-1]).sum(dim=1, keepdim=True)
    one_hot = (index == torch.arange(probs.shape[1], device=probs.device)).to(probs.dtype)
    share = (probs * one_hot).sum(dim=1, keepdim=True)
    lower = (upper * one_hot).sum(dim=1, keepdim=True) - share
    within = ((u - lower) / share.clamp_min(1e-12)).clamp(0.0, 1.0)
    return one_hot, torch.cat([2.0 * within - 1.0, z[:, 1:]], dim=1)


def tempered(probs: torch.Tensor, temperature: float) -> torch.Tensor:
    """probs (N, K) ** (1 / T), renormalised (`sampling.type_temperature`): T < 1 sharpens a
    distribution towards its most probable class, T = 1 returns `probs` itself."""
    if temperature == 1.0:
        return probs
    sharp = probs ** (1.0 / temperature)
    return sharp / sharp.sum(dim=1, keepdim=True)


def weighted(probs: torch.Tensor, weights: tuple[float, ...]) -> torch.Tensor:
    """probs (N, K) times one weight per class, renormalised (`sampling.type_weights`): a prior
    over the classes laid on each image's distribution; a class the distribution gives no
    mass keeps none, and equal weights return `probs` itself."""
    if len(set(weights)) == 1:
        return probs
    scaled = probs * torch.tensor(weights, dtype=probs.dtype, device=probs.device)
    return scaled / scaled.sum(dim=1, keepdim=True)


def survival_weighted(probs: torch.Tensor, survival: torch.Tensor, power: float
                      ) -> torch.Tensor:
    """probs (N, K) times each class's survival (N, K) ** power, renormalised
    (`sampling.survival_weight`): per image, a class whose grasps survive the pushes more
    often gains on one whose grasps fail them; power 0 returns `probs` itself. The hold head
    weighs the draw the same way (`sampling.hold_weight`)."""
    if power == 0:
        return probs
    scaled = probs * survival ** power
    return scaled / scaled.sum(dim=1, keepdim=True)


class Generator(nn.Module):
    """(z, depth) → grasp in network space; `encode` once per image, `decode` per latent.

    `frame` reads each image's heading (the camera is needed for the footprint frame);
    sampling turns the decoded grasps by it (graspwgan.gan.sampling). With a type head
    (`cfg.type_from == "head"`), `type_probs` is p(type | depth) and `decode_typed` places a
    grasp of given types; training uses the two apart (graspwgan.gan.trainer). A survival
    head, fitted after training where the labels carry the pushes' outcome
    (graspwgan.gan.survival), gives `survival`: each type's P(survives the pushes | depth).
    """

    def __init__(self, cfg: ModelConfig, depth_range: DepthRange,
                 camera: CameraConfig | None = None) -> None:
        super().__init__()
        self.cfg, self.depth_range = cfg, depth_range
        self.frame = HeadingFrame(cfg.frame, cfg.frame_table_margin, camera)
        self.encoder = DepthEncoder(cfg, depth_range, batch_norm=True)
        typed = cfg.type_from == "head"
        n_types = len(GRASP_TYPES)
        sizes = [cfg.latent_dim + cfg.depth_features + (n_types if typed else 0),
                 *cfg.generator_hidden]
        self.body = _mlp(sizes, cfg.leaky_slope, batch_norm=True)
        self.out = nn.Linear(sizes[-1], GRASP_DIM - n_types if typed else GRASP_DIM)
        self.type_head = nn.Linear(cfg.depth_features, n_types) if typed else None
        self.survival_head: nn.Linear | None = None  # graspwgan.gan.survival fits it
        self.hold_head: nn.Module | None = None  # graspwgan.gan.holding fits it (train_success)
        self.type_temperature = 1.0  # sampling's sharpening of p(type | depth): not trained
        self.type_weights = (1.0,) * n_types  # sampling's prior over the types: not trained
        self.survival_weight = 0.0  # sampling's power of the survival head: not trained
        self.hold_weight = 0.0  # sampling's power of the hold head: not trained
        self.latent_draw = "uniform"  # sampling's draw of an image's n latents (`sampling.latents`)

    def encode(self, depth: torch.Tensor) -> torch.Tensor:
        return self.encoder(depth)

    def type_probs(self, features: torch.Tensor) -> torch.Tensor:
        """p(type | depth) (N, 4) of the type head; only with `type_from: head`."""
        if self.type_head is None:
            raise ConfigError("this generator has no type head (model.type_from: latent)")
        return torch.softmax(self.type_head(features), dim=1)

    def survival(self, features: torch.Tensor) -> torch.Tensor:
        """(N, 4) each type's P(a held grasp of it survives the pushes | depth)."""
        if self.survival_head is None:
            raise ConfigError("this generator has no survival head (its labels carried no "
                              "pushes outcome, or train.<dataset>.survival_head was false)")
        return torch.sigmoid(self.survival_head(features))

    def hold(self, features: torch.Tensor) -> torch.Tensor:
        """(N, 4) each type's P(a grasp this generator places of it holds | depth)."""
        if self.hold_head is None:
            raise ConfigError("this generator has no hold head (fitted by train_success: "
                              "graspwgan.gan.holding.attach_hold_head)")
        return torch.sigmoid(self.hold_head(features))

    def sampling_probs(self, features: torch.Tensor) -> torch.Tensor:
        """The distribution sampling draws types from: `tempered` at `type_temperature`,
        `weighted` by `type_weights`, then `survival_weighted` at `survival_weight` where the
        generator has a survival head and the weight is not 0, and so again by the hold head
        at `hold_weight` where it has one."""
        probs = weighted(tempered(self.type_probs(features), self.type_temperature),
                         self.type_weights)
        if self.survival_head is not None and self.survival_weight != 0:
            probs = survival_weighted(probs, self.survival(features), self.survival_weight)
        if self.hold_head is not None and self.hold_weight != 0:
            probs = survival_weighted(probs, self.hold(features), self.hold_weight)
        return probs

    def decode(self, z: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
        if self.type_head is None:
            return self._grasp(self.out(self.body(torch.cat([z, features], dim=1))), None)
        types, pose_z = quantile_types(self.sampling_probs(features), z)
        return self.decode_typed(pose_z, features, types)

    def decode_typed(self, z: torch.Tensor, features: torch.Tensor, types: torch.Tensor
                     ) -> torch.Tensor:
        """Grasps of the given types (N, 4, one-hot) from pose latents; type head only."""
        return self._grasp(self.out(self.body(torch.cat([z, features, types], dim=1))), types)

    @staticmethod
    def _grasp(raw: torch.Tensor, types: torch.Tensor | None) -> torch.Tensor:
        position = torch.tanh(raw[:, :3])
        quat = nn.functional.normalize(raw[:, 3:7], dim=1, eps=1e-8)
        quat = torch.where(quat[:, :1] < 0, -quat, quat)
        if types is None:
            types = torch.softmax(raw[:, 7:], dim=1)
        return torch.cat([position, quat, types], dim=1)

    def forward(self, z: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        return self.decode(z, self.encode(depth))


class Critic(nn.Module):
    """(grasp in network space, depth) → unbounded score; `head` reuses encoded features."""

    def __init__(self, cfg: ModelConfig, depth_range: DepthRange) -> None:
        super().__init__()
        self.cfg, self.depth_range = cfg, depth_range
        self.encoder = DepthEncoder(cfg, depth_range, batch_norm=False)
        sizes = [GRASP_DIM + cfg.depth_features, *cfg.critic_hidden]
        self.body = _mlp(sizes, cfg.leaky_slope, batch_norm=False)
        self.out = nn.Linear(sizes[-1], 1)

    def encode(self, depth: torch.Tensor) -> torch.Tensor:
        return self.encoder(depth)

    def head(self, grasps: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
        return self.out(self.body(torch.cat([grasps, features], dim=1))).squeeze(1)

    def forward(self, grasps: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        return self.head(grasps, self.encode(depth))


def network_config(cfg: ModelConfig, depth_range: DepthRange,
                   camera: CameraConfig | None = None) -> dict[str, Any]:
    """The plain-dict config embedded in saved models (loadable with `weights_only=True`)."""
    return {"model": asdict(cfg), "near": depth_range.near, "far": depth_range.far,
            "grasp_types": list(GRASP_TYPES),
            "camera": None if camera is None else asdict(camera)}


def configs_from_dict(data: dict[str, Any]
                      ) -> tuple[ModelConfig, DepthRange, CameraConfig | None]:
    """Inverse of `network_config`, validated like params.yaml."""
    try:
        model = from_dict(ModelConfig, data["model"], "model")
        camera = data.get("camera")
        return (model, DepthRange(float(data["near"]), float(data["far"])),
                None if camera is None else from_dict(CameraConfig, camera, "camera"))
    except KeyError as exc:
        raise ConfigError(f"saved model config lacks {exc.args[0]!r}") from exc
