"""Sampling grasps from a trained generator, vectorised over images and latents.

Each image is encoded once and its features are repeated for its `n` latents, so a batch of
B images × n grasps costs B encoder passes and B·n passes of the small MLP head.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import torch

from graspwgan.core.atomic import read_torch
from graspwgan.core.errors import GraspwganError, InputFileError, UsageError
from graspwgan.core.grasp import GRASP_DIM, GRASP_TYPES, QUAT, TYPE
from graspwgan.core.params import DEPTH_PIXELS, SamplingConfig
from graspwgan.core.rotations import quat_canonical
from graspwgan.gan.inference import inference_form
from graspwgan.gan.latents import pool_size, steady_latents
from graspwgan.gan.networks import (
    MODEL_FORMAT,
    SURVIVAL_PREFIX,
    Critic,
    DepthRange,
    Generator,
    configs_from_dict,
    from_network_space,
    to_network_space,
)

GENERATOR_FILE = "generator.pt"
CHUNK_ROWS = 1 << 16  # grasps per forward pass: bounds memory for very large requests


def load_generator(model_dir: str | Path, inference: bool = True,
                   sampling: SamplingConfig | None = None) -> tuple[Generator, dict[str, Any]]:
    """The generator saved by training (a model dir or the .pt file), in eval mode, on CPU:
    in its inference form (graspwgan.gan.inference), or as trained (`inference=False`: with
    its batch norms, e.g. to go on training it); drawing types as `sampling` says (the
    `sampling` params; None: the type head's own distribution)."""
    path = Path(model_dir)
    if path.is_dir():
        path = path / GENERATOR_FILE
    if not path.is_file():
        raise FileNotFoundError(f"no generator at {path}: run the train stage first")
    payload = read_torch(path, "generator")
    if payload.get("format") != MODEL_FORMAT.format(kind="generator"):
        raise InputFileError(f"{path} is not a graspwgan generator (format "
                             f"{payload.get('format')!r})")
    bad = [k for k, v in payload["state_dict"].items()
           if v.is_floating_point() and not torch.isfinite(v).all()]
    if bad:
        raise InputFileError(f"{path}: weights {bad[0]} are not finite (a diverged training "
                             "run); retrain")
    model_cfg, depth_range, camera = configs_from_dict(payload["config"])
    generator = Generator(model_cfg, depth_range, camera)
    if any(k.startswith(SURVIVAL_PREFIX) for k in payload["state_dict"]):
        generator.survival_head = torch.nn.Linear(model_cfg.depth_features, len(GRASP_TYPES))
    generator.load_state_dict(payload["state_dict"])
    generator.eval()
    sampling = sampling or SamplingConfig()
    generator.type_temperature = sampling.type_temperature
    generator.type_weights = tuple(float(w) for w in sampling.type_weights)
    generator.survival_weight = sampling.survival_weight
    generator.latent_draw = sampling.latents
    return (inference_form(generator) if inference else generator), payload["config"]


def load_critic(model_dir: str | Path) -> Critic:
    """The critic saved beside the generator (`critic.pt`), in eval mode, on CPU."""
    path = Path(model_dir) / "critic.pt"
    if not path.is_file():
        raise FileNotFoundError(f"no critic at {path}: run the train stage first")
    payload = read_torch(path, "critic")
    if payload.get("format") != MODEL_FORMAT.format(kind="critic"):
        raise InputFileError(f"{path} is not a graspwgan critic")
    model_cfg, depth_range, _ = configs_from_dict(payload["config"])
    critic = Critic(model_cfg, depth_range)
    critic.load_state_dict(payload["state_dict"])
    return critic.eval()


def critic_scores(critic: Critic, generator: Generator, image: np.ndarray, grasps: np.ndarray,
                  half_turn: bool = False) -> np.ndarray:
    """The critic's score of each world-frame grasp for one depth image (higher: more like
    the training labels), in the frame the networks were trained in; `half_turn`: the critic
    saw half-turn representatives (train.<dataset>.symmetry)."""
    frame = generator.frame
    depth = torch.from_numpy(np.asarray(image, np.float32).reshape(1, -1))
    heading = None
    if frame.kind != "world":
        heading = torch.from_numpy(frame.headings(depth.numpy())).repeat(len(grasps))
    with torch.inference_mode():
        net = to_network_space(torch.as_tensor(grasps, dtype=torch.float32), critic.cfg,
                               heading, half_turn)
        features = critic.encode(depth).expand(len(grasps), -1)
        return critic.head(net, features).numpy().astype(np.float64)


def critic_ranked(generator: Generator, critic: Critic, image: np.ndarray, n: int, pool: int,
                  seed: int, half_turn: bool = False) -> np.ndarray:
    """(n, 11) one-hot: the `n` best-scored by the critic of `pool` samples for one depth
    image, best first. The GAN ranks its own grasps, as sample-and-rank ranks its candidates,
    with no simulator in the loop."""
    grasps = types_to_one_hot(sample_grasps(generator, image[None], n_per_image=pool,
                                            seed=seed))[0]
    order = np.argsort(-critic_scores(critic, generator, image, grasps, half_turn),
                       kind="stable")
    return grasps[order[:n]]


def _depth_tensor(depth_images: np.ndarray) -> torch.Tensor:
    depth = np.asarray(depth_images, dtype=np.float32)
    if depth.ndim == 3 and depth.shape[1:] == (32, 32):
        depth = depth.reshape(len(depth), DEPTH_PIXELS)
    if depth.ndim != 2 or depth.shape[1] != DEPTH_PIXELS:
        raise ValueError(f"depth images must have shape (B, 32, 32) or (B, {DEPTH_PIXELS}), "
                         f"got {depth.shape}")
    if not np.all(np.isfinite(depth)):
        raise ValueError("depth images contain NaN or infinite values")
    return torch.from_numpy(np.ascontiguousarray(depth))


def _latents(b: int, n: int, dim: int, seed: int | None, z: np.ndarray | None,
             draw: str = "uniform") -> torch.Tensor:
    """(B, n, dim) latents: given explicitly (shared (n, dim) or per image), or U[-1,1] seeded,
    each image's n independent (`draw` "uniform") or `stratified`."""
    if z is None:
        rng = torch.Generator().manual_seed(0 if seed is None else seed)
        u = torch.rand(b, n, dim, generator=rng)
        if draw == "stratified":
            u = stratified(u, rng)
        return u * 2.0 - 1.0
    zt = torch.as_tensor(np.asarray(z, dtype=np.float32))
    if zt.ndim == 2:
        zt = zt.expand(b, *zt.shape)
    if zt.shape != (b, n, dim):
        raise ValueError(f"z must have shape ({n}, {dim}) or ({b}, {n}, {dim}), got "
                         f"{tuple(zt.shape)}")
    return zt


def stratified(u: torch.Tensor, rng: torch.Generator) -> torch.Tensor:
    """(B, n, dim) uniforms on [0, 1) made a Latin hypercube per image: along each latent axis
    the n samples fall one in each of n equal strata, in a random order (McKay, Beckman and
    Conover 1979), u's place within its stratum. Each sample alone is still U[0, 1)^dim, so a
    single grasp is drawn as from `torch.rand`, and with n = 1 it is `u` itself; but an image's
    n samples spread over the latent square instead of clumping. Along z_1, whose quantile is
    the grasp type (`networks.quantile_types`), a type of probability p gets less than two
    away from n p of the samples instead of a binomial count: one of p >= 2 / n is always
    drawn, and the pose latents of a type spread over its band."""
    strata = torch.argsort(torch.rand(u.shape, generator=rng), dim=1, stable=True)
    return (strata + u) / u.shape[1]


def load_depth_file(path: str | Path, depth_range: DepthRange) -> np.ndarray:
    """Depth images (B, 32, 32) from a .npy file, checked as the model's camera would give them:
    float metres along the ray, finite, within [0, far] (misses read `far`). A UsageError
    names the file and what is wrong: an integer image (millimetres?), values beyond `far`
    (millimetres or another camera?), negative or non-finite values, a wrong shape, a file that
    is not a .npy array."""
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"--depth {path}: no such file")
    try:
        images = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:  # empty, text, pickled
        raise UsageError(f"--depth {path}: not a .npy array file ({exc})") from exc
    if not np.issubdtype(images.dtype, np.floating):
        raise UsageError(f"--depth {path}: {images.dtype} values; depth must be float metres "
                         "(an integer image is usually millimetres: divide by 1000)")
    if images.size % DEPTH_PIXELS or images.size == 0 or images.shape[-1] not in (32, 1024):
        raise UsageError(f"--depth {path}: shape {images.shape}; want (32, 32) or (B, 32, 32) "
                         "in the model's camera")
    images = images.reshape(-1, 32, 32).astype(np.float64)
    if not np.isfinite(images).all():
        raise UsageError(f"--depth {path}: NaN or infinite values (fill holes with `far`, "
                         f"{depth_range.far} m)")
    low, high = float(images.min()), float(images.max())
    if low < 0 or high > depth_range.far * (1 + 1e-6):
        raise UsageError(f"--depth {path}: values in [{low:.4g}, {high:.4g}], but the model's "
                         f"camera sees [0, {depth_range.far}] m (millimetres? another camera?)")
    return images


def sample_grasps(generator: Generator, depth_images: np.ndarray, n_per_image: int = 1,
                  seed: int | None = 0, z: np.ndarray | None = None,
                  device: str | torch.device = "cpu", keep: float = 1.0) -> np.ndarray:
    """Grasps (B, n, 11) in the contract form (metres, unit q with qw >= 0, type softmax).

    `depth_images` are in metres. Without `z`, latents are U[-1,1]^latent_dim from `seed`
    (each image's n of them a Latin hypercube where the generator's `latent_draw` is
    "stratified", `sampling.latents`);
    with `z` ((n, latent_dim) shared by all images, or (B, n, latent_dim)), `n_per_image` is
    taken from it — e.g. a latent grid for the paper's Fig. 3. The grasps come back in the world
    frame: turned by each image's heading when the generator has one (`train.<dataset>.frame`).
    With `keep` < 1 (and no `z`), each image's latents are the `n` of lowest Jacobian norm of
    `pool_size(n, keep)` drawn, in draw order (graspwgan.gan.latents): the seams between the
    generator's modes are left out.
    """
    depth = _depth_tensor(depth_images)
    dim = generator.cfg.latent_dim
    n = n_per_image if z is None else int(np.shape(z)[-2])
    if n < 1:
        raise ValueError(f"n_per_image must be >= 1, got {n}")
    if not 0 < keep <= 1:
        raise ValueError(f"keep must be in (0, 1], got {keep}")
    generator = generator.to(device).eval()
    with torch.inference_mode():
        encoded = generator.encode(depth.to(device))
    drawn = _latents(len(depth), n if z is not None else pool_size(n, keep), dim, seed, z,
                     generator.latent_draw)
    latents = steady_latents(generator, encoded, drawn.to(device), n).reshape(-1, dim).cpu()
    heading = torch.from_numpy(generator.frame.headings(depth.numpy())).repeat_interleave(n)
    turn = generator.frame.kind != "world"
    out = torch.empty(len(latents), GRASP_DIM)
    with torch.inference_mode():
        features = encoded.repeat_interleave(n, dim=0)
        for start in range(0, len(latents), CHUNK_ROWS):
            sl = slice(start, start + CHUNK_ROWS)
            grasps = generator.decode(latents[sl].to(device), features[sl])
            out[sl] = from_network_space(grasps, generator.cfg,
                                         heading[sl].to(device) if turn else None).cpu()
    grasps = out.numpy().astype(np.float64).reshape(len(depth), n, GRASP_DIM)
    if not np.isfinite(grasps).all():
        raise GraspwganError("the generator produced non-finite grasps (its weights or these "
                             "depth images are out of what it was trained on)")
    grasps[..., QUAT] = quat_canonical(grasps[..., QUAT])  # exact unit length in float64
    return grasps


def types_to_one_hot(grasps: np.ndarray) -> np.ndarray:
    """A copy with the type softmax replaced by the one-hot of its argmax, for simulation."""
    out = np.array(grasps, dtype=np.float64, copy=True)
    index = np.argmax(out[..., TYPE], axis=-1)
    out[..., TYPE] = np.eye(TYPE.stop - TYPE.start)[index]
    return out


def format_grasps(grasps: np.ndarray, fmt: str) -> str:
    """Grasps (B, n, 11) as JSON records or CSV rows, each with its image and sample index."""
    names = ["px", "py", "pz", "qw", "qx", "qy", "qz", *(f"t{i}" for i in range(4))]
    records = [
        {"image": b, "sample": i, "type": GRASP_TYPES[int(np.argmax(g[TYPE]))],
         **{k: float(v) for k, v in zip(names, g, strict=True)}}
        for b, per_image in enumerate(grasps) for i, g in enumerate(per_image)
    ]
    if fmt == "json":
        return json.dumps(records, indent=1) + "\n"
    if fmt == "csv":
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=["image", "sample", *names, "type"],
                                lineterminator="\n")
        writer.writeheader()
        writer.writerows(records)
        return buffer.getvalue()
    raise ValueError(f"unknown format {fmt!r} (json or csv)")
