"""Training of the conditional WGAN-GP (Patzelt et al. 2019, eqs. 1 and 2).

Critic loss  L_C = E[C(x̃|d)] − E[C(x|d)] + λ E[(‖∇_x̂ C(x̂|d)‖₂ − 1)²],
             x̃ = G(z|d), x̂ = αx + (1−α)x̃, α ~ U[0,1], z ~ U[-1,1]^n, with x, x̃, x̂ for the same
             depth image d and the gradient taken w.r.t. the grasp input only.
Generator    L_G = −E[C(G(z|d)|d)], one step after every `n_critic` critic steps.

Every critic step consumes one real batch, so an epoch is one pass over the data by the
critic. Two stabilisers, both params (Gulrajani et al. decay the learning rate linearly to zero
in their CIFAR-10 runs; the weight average is Yazıcı et al. 2019): `lr_decay: linear` scales
both learning rates by 1 − step/total_steps, and `ema_decay` > 0 keeps an exponential moving
average of the generator's weights, which is what `generator.pt` holds. Its batch-norm
statistics are re-estimated over training batches at export, because the running statistics
of the live generator belong to other weights. Without them one run's lift success swung
between 36% and 64% from one evaluation to the next (docs/gan.md, run B).

Two options change the frame the labels are learnt in: `frame: footprint` turns them by the
heading read off each image, and `symmetry: half_turn` trains each as one of its twin pair on
a half-turn symmetric object (graspwgan.gan.heading). Two weights add distance terms to the
generator loss (`generator_step`): `best_of_many_weight` pulls the nearest of
`samples_per_image` samples towards each real grasp, `nearest_label_weight` pulls every sample
towards the nearest grasp labelled for its image. With all of these the default profile's
GAN went from 78.7% to 93.0% (docs/gan.md). `type_mix_weight` adds the likelihood of each
label's grasp type under the mean type of its image's samples, so a type labelled at the pose
of another is not dropped (docs/gan.md). With none of them, this is the paper's recipe.
`pose_labels` and `type_labels` choose which labels teach the pose (critic, adversarial and
distance terms) and which the type: all of them, or those that also survived the pushes
(`RowWeights`); `pushes_margin` > 0 keeps every label but counts one that failed the pushes as
farther in the nearest-label term. `survival_head` fits, after training, each type's
P(survives the pushes | depth) on the exported generator's frozen features
(graspwgan.gan.survival).

`init_from` starts a run from another dataset's trained generator and critic (the YCB
generator from the primitives one: docs/ycb.md); the optimisers start afresh.

All randomness after initialisation (z, α) comes from one CPU `torch.Generator`, saved in
each checkpoint with the optimiser states and the weight average; the data order of epoch e
depends only on (seed, e). A run resumed from a checkpoint therefore continues bit for bit on
CPU.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from graspwgan.core.atomic import place_dir, read_torch, write_torch
from graspwgan.core.errors import (
    ConfigError,
    InputFileError,
    ShardDataError,
    TrainingDivergedError,
)
from graspwgan.core.grasp import TYPE
from graspwgan.core.params import CameraConfig, ModelConfig, TrainConfig
from graspwgan.core.threads import torch_threads
from graspwgan.gan.batches import Batch, ShardDataset
from graspwgan.gan.networks import (
    MODEL_FORMAT,
    SURVIVAL_PREFIX,
    Critic,
    DepthRange,
    Generator,
    network_config,
    to_network_space,
)
from graspwgan.gan.survival import check_survival_data, fit_survival_head

CHECKPOINT_FORMAT = "graspwgan.checkpoint/2"
# Train settings that may change between an interrupted run and its resumption (`epochs` only
# without lr decay: the linear schedule's slope depends on it).
# `survival_head` is fitted after training, on the exported generator.
RESUMABLE_CHANGES = ("epochs", "checkpoint_every", "device", "survival_head")
BN_EPOCH = 2**31 - 1  # data order of the BN re-estimate: a pseudo-epoch no run reaches




@dataclass
class TrainState:
    """Everything that evolves during training; a checkpoint is exactly this."""

    generator: Generator
    critic: Critic
    opt_g: torch.optim.Adam
    opt_c: torch.optim.Adam
    noise: torch.Generator
    ema: Generator | None = None  # weight average of `generator` (train.ema_decay > 0)
    epoch: int = 0  # completed epochs
    step: int = 0   # critic steps so far (generator steps at every n_critic-th)
    history: list[dict[str, float]] = field(default_factory=list)


@dataclass(frozen=True)
class TrainResult:
    history: list[dict[str, float]]
    epochs_run: int          # epochs trained in this call (0 if the checkpoint was complete)
    resumed_from: int | None  # completed epochs found in the checkpoint, None if fresh
    note: str                # why a checkpoint was or was not used
    seconds: float
    samples_per_s: float
    data_wait_fraction: float


def resolve_device(name: str) -> torch.device:
    """`auto` → CUDA when available, else CPU; `cuda` without a GPU is an error."""
    if name == "cuda" and not torch.cuda.is_available():
        raise RuntimeError("train.device is 'cuda' but no CUDA device is available")
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


def gradient_penalty(score: Callable[[torch.Tensor], torch.Tensor], real: torch.Tensor,
                     fake: torch.Tensor, alpha: torch.Tensor, gp_lambda: float,
                     weight: torch.Tensor | None = None) -> torch.Tensor:
    """λ·mean((‖∇ score(x̂)‖ − 1)²) at x̂ = α·real + (1−α)·fake, differentiable (eq. 2);
    `weight` (n,): the rows' weighted mean (`weighted_mean`)."""
    interp = (alpha * real + (1.0 - alpha) * fake).detach().requires_grad_(True)
    (grad,) = torch.autograd.grad(score(interp).sum(), interp, create_graph=True)
    return gp_lambda * weighted_mean((grad.norm(dim=1) - 1.0) ** 2, weight)


def weighted_mean(values: torch.Tensor, weight: torch.Tensor | None) -> torch.Tensor:
    """The mean of `values` (n, ...), or with `weight` (n,) its mean weighted by rows (0 when
    every weight is 0): the terms of the rows whose labels teach that part (`RowWeights`). A
    row of weight 0 is left out, not multiplied by 0: its value may be infinite (a label set
    with no grasp that teaches the pose)."""
    if weight is None:
        return values.mean()
    per_row = values.reshape(len(values), -1).mean(dim=1)
    per_row = torch.where(weight > 0, per_row, torch.zeros_like(per_row))
    return (per_row * weight).sum() / weight.sum().clamp_min(1.0)


def uniform_latent(n: int, dim: int, rng: torch.Generator, device: torch.device) -> torch.Tensor:
    """z ~ U[-1, 1]^dim, drawn on the CPU generator so CPU and CUDA runs see the same z."""
    return (torch.rand(n, dim, generator=rng) * 2.0 - 1.0).to(device)


def build_state(model_cfg: ModelConfig, train_cfg: TrainConfig, depth_range: DepthRange,
                device: torch.device, camera: CameraConfig | None = None) -> TrainState:
    """Freshly initialised networks and optimisers, seeded from `train.seed`.

    The networks' frame is the dataset's (`train_cfg.frame`), whatever `model_cfg.frame` says.
    """
    if model_cfg.type_from == "head" and train_cfg.type_mix_weight <= 0:
        raise ConfigError("model.type_from: head needs train.<dataset>.type_mix_weight > 0: "
                          "that term is what trains the type head")
    model_cfg = replace(model_cfg, frame=train_cfg.frame)
    torch.manual_seed(train_cfg.seed)
    generator = Generator(model_cfg, depth_range, camera).to(device)
    critic = Critic(model_cfg, depth_range).to(device)
    betas = (train_cfg.beta1, train_cfg.beta2)
    noise = torch.Generator().manual_seed(train_cfg.seed + 1)
    ema = copy.deepcopy(generator) if train_cfg.ema_decay > 0 else None
    return TrainState(generator, critic,
                      torch.optim.Adam(generator.parameters(), lr=train_cfg.lr, betas=betas),
                      torch.optim.Adam(critic.parameters(), lr=train_cfg.lr, betas=betas), noise,
                      ema)


def _normalised(config: dict[str, Any]) -> dict[str, Any]:
    return json.loads(json.dumps(config))


def load_init(state: TrainState, init_dir: Path, depth_range: DepthRange,
              camera: CameraConfig | None) -> None:
    """Copy the generator (into the weight average too) and the critic saved in `init_dir`.

    Refused with a ConfigError when they were built with another network config, which
    would otherwise fail later as a shape mismatch or, worse, load into the wrong frame."""
    want = _normalised(network_config(state.generator.cfg, depth_range, camera))
    for kind, module in (("generator", state.generator), ("critic", state.critic)):
        path = init_dir / f"{kind}.pt"
        if not path.is_file():
            raise FileNotFoundError(f"train.init_from: no {kind} at {path}: train that "
                                    "dataset first")
        payload = read_torch(path, f"train.init_from {kind}")
        saved = _normalised(payload["config"])
        if kind == "generator" and saved != want:
            differs = [f"model.{k}" for k in sorted({**saved["model"], **want["model"]})
                       if saved["model"].get(k) != want["model"].get(k)]
            differs += [k for k in want if k != "model" and saved.get(k) != want[k]]
            raise ConfigError(f"train.init_from: {path} was trained with another network "
                              f"(differs in {', '.join(differs)}); model.frame is set by "
                              "train.<dataset>.frame")
        module.load_state_dict(trained_weights(payload["state_dict"]))
        try:
            check_finite_weights(module, f"train.init_from {path}")
        except TrainingDivergedError as exc:
            raise InputFileError(f"{exc.args[0].split(';')[0]}: not a usable start") from None
    if state.ema is not None:
        state.ema.load_state_dict(state.generator.state_dict())


def trained_weights(state_dict: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """A saved network's weights without its survival head: fitted on its frozen features
    after training (graspwgan.gan.survival), it is not a start for another training, whose
    features move, and it changes nothing that training does."""
    return {k: v for k, v in state_dict.items() if not k.startswith(SURVIVAL_PREFIX)}


def init_fingerprint(init_dir: Path | None) -> str:
    """Hash of the initial networks' weights, so a checkpoint started from others is not
    continued. Of the weights, not the files: a re-export of the same weights (train stage
    rerun on a complete checkpoint) writes other bytes."""
    if init_dir is None:
        return ""
    digest = hashlib.sha256()
    for kind in ("generator", "critic"):
        weights = trained_weights(read_torch(init_dir / f"{kind}.pt",
                                             f"train.init_from {kind}")["state_dict"])
        for name in sorted(weights):
            digest.update(name.encode())
            digest.update(weights[name].contiguous().numpy().tobytes())
    return digest.hexdigest()


def set_learning_rate(state: TrainState, cfg: TrainConfig, total_steps: int) -> None:
    """`lr_decay: linear`: both rates fall from `lr` at step 0 to 0 at `total_steps`.

    A function of the step count alone, so a resumed run follows the same schedule."""
    if cfg.lr_decay == "none":
        return
    lr = cfg.lr * max(0.0, 1.0 - state.step / total_steps)
    for opt in (state.opt_g, state.opt_c):
        for group in opt.param_groups:
            group["lr"] = lr


@torch.no_grad()
def update_ema(state: TrainState, decay: float) -> None:
    """ema ← decay·ema + (1 − decay)·generator, after each generator step."""
    if state.ema is None:
        return
    for avg, live in zip(state.ema.parameters(), state.generator.parameters(), strict=True):
        avg.lerp_(live, 1.0 - decay)


@torch.no_grad()
def recalibrate_batch_norm(generator: Generator, data: ShardDataset, batches: int,
                           seed: int, device: torch.device) -> None:
    """Re-estimate `generator`'s batch-norm statistics as plain means over training batches.

    Deterministic: the data order of a fixed pseudo-epoch and latents from `seed`."""
    norms = [m for m in generator.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    momenta = [m.momentum for m in norms]
    for m in norms:
        m.reset_running_stats()
        m.momentum = None  # cumulative average
    generator.train()
    rng = torch.Generator().manual_seed(seed)
    stream = iter(data.epoch(BN_EPOCH))
    for _ in range(min(batches, len(data))):
        depth = torch.from_numpy(next(stream).depth).to(device)
        generator(uniform_latent(len(depth), generator.cfg.latent_dim, rng, device), depth)
    for m, momentum in zip(norms, momenta, strict=True):
        m.momentum = momentum
    generator.eval()


def critic_step(state: TrainState, depth: torch.Tensor, real: torch.Tensor,
                cfg: TrainConfig, weight: torch.Tensor | None = None) -> dict[str, float]:
    """One critic update on a batch of (depth, real grasp in network space); `weight` (n,):
    only the rows that teach the pose (`RowWeights.pose`) count, each with its fake."""
    n, device = len(real), real.device
    z = uniform_latent(n, state.generator.cfg.latent_dim, state.noise, device)
    alpha = torch.rand(n, 1, generator=state.noise).to(device)
    with torch.no_grad():
        fake = generated(state.generator, z, state.generator.encode(depth), real[:, TYPE])
    features = state.critic.encode(depth)
    real_score = weighted_mean(state.critic.head(real, features), weight)
    fake_score = weighted_mean(state.critic.head(fake, features), weight)
    gp = gradient_penalty(lambda x: state.critic.head(x, features), real, fake, alpha,
                          cfg.gp_lambda, weight)
    loss = fake_score - real_score + gp
    state.opt_c.zero_grad(set_to_none=True)
    loss.backward()
    state.opt_c.step()
    return {"critic_loss": loss.item(), "wasserstein": (real_score - fake_score).item(),
            "gradient_penalty": gp.item()}


def generated(generator: Generator, z: torch.Tensor, features: torch.Tensor,
              types: torch.Tensor) -> torch.Tensor:
    """Generated grasps to set against real ones of `types` (N, 4).

    Without a type head the generator chooses each type, as the paper's. With one
    (`model.type_from: head`) it places a grasp of the real row's type: the critic and the
    distance terms judge the pose given the type, and the type head learns p(type | depth)
    apart, by the type term (`type_mix_nll` of its distribution), so the types of fake and
    real rows match.
    """
    if generator.type_head is None:
        return generator.decode(z, features)
    return generator.decode_typed(z, features, types)


def grasp_distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Distance of network-space grasps (..., 11): position + rotation + type.

    Position: Euclidean, in network units. Rotation: sin of half the angle between the two
    rotations (q and −q are one rotation). Type: total variation between the type vectors.
    Each term lies in about [0, 1], so none of them dominates.
    """
    position = (a[..., :3] - b[..., :3]).norm(dim=-1)
    cos_half = (a[..., 3:7] * b[..., 3:7]).sum(dim=-1)
    rotation = (1.0 - cos_half**2).clamp_min(1e-8).sqrt()
    types = 0.5 * (a[..., 7:] - b[..., 7:]).abs().sum(dim=-1)
    return position + rotation + types


def type_mix_nll(sample_types: torch.Tensor, own_types: torch.Tensor,
                 weight: torch.Tensor | None = None) -> torch.Tensor:
    """Mean −log of each row's own type (one-hot, (n, 4)) under the mean of its image's
    sample type distributions ((n, k, 4)): the likelihood of the label's type under the
    generator's type mixture for that image. `weight` (n,): a weighted mean instead, so that
    only some labels teach the type (`RowWeights.type`)."""
    mixture = sample_types.mean(dim=1)
    return weighted_mean(-torch.log((mixture * own_types).sum(dim=1) + 1e-12), weight)


@dataclass(frozen=True)
class RowWeights:
    """Which labels of a batch teach what (`train.<dataset>.pose_labels`, `type_labels`):
    None where every label does (the default, and the unweighted means of before)."""

    pose: torch.Tensor | None = None    # (n,) 1.0: the row's own grasp teaches the pose
    labels: torch.Tensor | None = None  # (n, M) bool: the label-set grasps that do
    type: torch.Tensor | None = None    # (n,) 1.0: the row's grasp type teaches the type
    failed: torch.Tensor | None = None  # (n, M) 1.0: the label-set grasps that failed the
    #                                     pushes (`pushes_margin` > 0)


def row_weights(batch: Batch, cfg: TrainConfig, device: torch.device) -> RowWeights:
    """Per row of `batch`: every label, or only those that also survived the pushes (the
    shards' `pushes`), for the pose terms and for the type term."""
    def survived(codes: np.ndarray) -> torch.Tensor:
        return torch.from_numpy(codes == 1).to(device)

    pose = cfg.pose_labels == "pushes"
    failed = (torch.from_numpy(batch.label_pushes == 0).to(device).float()
              if cfg.pushes_margin > 0 else None)
    return RowWeights(pose=survived(batch.pushes).float() if pose else None,
                      labels=survived(batch.label_pushes) if pose else None,
                      type=survived(batch.pushes).float() if cfg.type_labels == "pushes"
                      else None, failed=failed)


def check_label_choice(data: ShardDataset, cfg: TrainConfig) -> None:
    """With `pose_labels` or `type_labels: pushes`, or a `pushes_margin`, refuse data whose
    labels lack the pushes outcome (their labeller did not run the pushes) or where none
    survived, before any epoch is spent."""
    asked = [f"{k} is 'pushes'" for k in ("pose_labels", "type_labels")
             if getattr(cfg, k) == "pushes"]
    asked += [f"pushes_margin is {cfg.pushes_margin:g}"] if cfg.pushes_margin > 0 else []
    if not asked:
        return
    survived, failed, unknown = data.pushes_counts()
    if unknown:
        raise ShardDataError(f"train.<dataset>.{asked[0]} but {unknown} of the "
                             f"{data.num_rows} shard rows carry no pushes outcome: their "
                             "labeller did not run the pushes (label_primitives with "
                             "simulation.disturbance does)")
    if not survived:
        raise ShardDataError(f"train.<dataset>.{asked[0]} but none of the "
                             f"{failed} shard rows' labels survived the pushes")


def generator_step(state: TrainState, depth: torch.Tensor, labels: torch.Tensor,
                   cfg: TrainConfig, weights: RowWeights = RowWeights()) -> dict[str, float]:
    """One generator update: −critic score, plus two distance terms and a type term when they
    have weight.

    `labels` (n, M, 11) is each image's label set in network space, the batch's own grasp
    first. Both terms draw `samples_per_image` latents per image and measure `grasp_distance`:

    - best of many (Bhattacharyya et al. 2018): the sample nearest to the row's own grasp is
      pulled towards it. Unlike a regression it does not average the modes of a label set;
      each label pulls only its nearest sample. It is the direct pull towards a box's heading
      that the critic alone did not give.
    - nearest label: every sample is pulled towards the nearest grasp of its image's set. A
      continuous generator must cross from one mode to the next somewhere in z; the samples
      there, between the labels, were the box grasps that failed (docs/gan.md).

    - type mix: the image's samples, as a mixture over z, should give the row's own grasp
      type a high probability (its negative log). Over the rows of one image that is the
      cross-entropy of its label set's type histogram against the samples' mean type, so a
      type that the labels hold at the pose of another keeps its share of z. The distance terms
      cannot do that: at a pose labelled with several types the nearest label is always one of
      the sample's own type, and a saturated softmax passes no gradient back to a dropped type.
      With a type head the samples are of the row's own type (`generated`), and the term is
      the head's likelihood of that type instead: the same cross-entropy, the head's p(type |
      depth) standing for the samples' mixture.

    `weights` says which labels teach the pose (the adversarial and both distance terms: the
    rows and the label-set grasps) and which the type (`row_weights`). With a `pushes_margin`
    the nearest-label term counts each label that failed the pushes as that much farther: of
    two labels about as near, a sample goes to the one that also survived them, while an image
    whose labels all failed (or all survived) is pulled as without it.

    The critic's depth features carry no gradient to G.
    """
    n = len(depth)
    weighted = (cfg.best_of_many_weight > 0 or cfg.nearest_label_weight > 0
                or cfg.type_mix_weight > 0)
    k = cfg.samples_per_image if weighted else 1
    z = uniform_latent(n * k, state.generator.cfg.latent_dim, state.noise, depth.device)
    with torch.no_grad():
        features = state.critic.encode(depth)
    own = state.generator.encode(depth)
    fake = generated(state.generator, z, own.repeat_interleave(k, dim=0),
                     labels[:, 0, TYPE].repeat_interleave(k, dim=0))
    scores = state.critic.head(fake, features.repeat_interleave(k, dim=0)).view(n, k)
    adversarial = -weighted_mean(scores, weights.pose)
    losses = {"generator_loss": adversarial.item()}
    loss = adversarial
    per_image = fake.view(n, k, -1)
    if cfg.best_of_many_weight > 0:
        nearest = grasp_distance(per_image, labels[:, None, 0])
        best_of_many = weighted_mean(nearest.min(dim=1).values, weights.pose)
        loss = loss + cfg.best_of_many_weight * best_of_many
        losses["best_of_many"] = best_of_many.item()
    if cfg.nearest_label_weight > 0:
        to_labels = grasp_distance(per_image[:, :, None], labels[:, None])
        if weights.failed is not None:
            to_labels = to_labels + cfg.pushes_margin * weights.failed[:, None]
        if weights.labels is not None:
            to_labels = to_labels.masked_fill(~weights.labels[:, None], torch.inf)
        nearest_label = weighted_mean(to_labels.min(dim=2).values, weights.pose)
        loss = loss + cfg.nearest_label_weight * nearest_label
        losses["nearest_label"] = nearest_label.item()
    if cfg.type_mix_weight > 0:
        mixture = (per_image[..., TYPE] if state.generator.type_head is None
                   else state.generator.type_probs(own)[:, None])
        type_mix = type_mix_nll(mixture, labels[:, 0, TYPE], weights.type)
        loss = loss + cfg.type_mix_weight * type_mix
        losses["type_mix"] = type_mix.item()
    state.opt_g.zero_grad(set_to_none=True)
    loss.backward()
    state.opt_g.step()
    return losses


def network_labels(batch: Batch, model_cfg: ModelConfig, cfg: TrainConfig,
                   device: torch.device) -> torch.Tensor:
    """The batch's label sets (n, M, 11) in network space; [:, 0] are its own grasps."""
    n, size = batch.labels.shape[:2]
    heading = None
    if batch.heading is not None:
        heading = torch.from_numpy(batch.heading).to(device).repeat_interleave(size)
    flat = torch.from_numpy(batch.labels.reshape(n * size, -1)).to(device)
    return to_network_space(flat, model_cfg, heading,
                            half_turn=cfg.symmetry == "half_turn").view(n, size, -1)


def run_epoch(state: TrainState, data: ShardDataset, cfg: TrainConfig,
              device: torch.device) -> dict[str, float]:
    """Train one epoch; return the epoch means of the losses and timing figures."""
    state.generator.train()
    state.critic.train()
    sums = {"critic_loss": 0.0, "wasserstein": 0.0, "gradient_penalty": 0.0}
    g_sums: dict[str, float] = {}
    g_steps = 0
    wait, start, batches = 0.0, time.perf_counter(), iter(data.epoch(state.epoch))
    for _ in range(len(data)):
        t0 = time.perf_counter()
        batch = next(batches)
        depth = torch.from_numpy(batch.depth).to(device)
        labels = network_labels(batch, state.generator.cfg, cfg, device)
        real = labels[:, 0]
        wait += time.perf_counter() - t0
        weights = row_weights(batch, cfg, device)
        set_learning_rate(state, cfg, cfg.epochs * len(data))
        for key, value in critic_step(state, depth, real, cfg, weights.pose).items():
            sums[key] += value
        state.step += 1
        if state.step % cfg.n_critic == 0:
            for key, value in generator_step(state, depth, labels, cfg, weights).items():
                g_sums[key] = g_sums.get(key, 0.0) + value
            g_steps += 1
            update_ema(state, cfg.ema_decay)
    seconds = time.perf_counter() - start
    metrics = {k: v / len(data) for k, v in sums.items()}
    metrics.update({k: v / g_steps for k, v in g_sums.items()})
    metrics.update(epoch_seconds=seconds, data_wait_fraction=wait / seconds,
                   samples_per_s=len(data) * data.batch_size / seconds)
    state.epoch += 1
    state.history.append(metrics)
    return metrics


def resume_key(model_cfg: ModelConfig, train_cfg: TrainConfig, depth_range: DepthRange,
               data: ShardDataset, camera: CameraConfig | None = None, init: str = ""
               ) -> dict[str, Any]:
    """What must match for a checkpoint to be continued (JSON-normalised for comparison);
    `init` is `init_fingerprint` of the networks the run started from."""
    fixed = {"epochs"} if train_cfg.lr_decay != "none" else set()
    train = {k: v for k, v in asdict(train_cfg).items()
             if k not in RESUMABLE_CHANGES or k in fixed}
    if not train_cfg.init_from:
        del train["init_from"]  # the key of a fresh run, as before init_from existed
    for choice in ("pose_labels", "type_labels"):
        if train[choice] == "all":
            del train[choice]  # the key of before the choice existed
    if train["pushes_margin"] == 0:
        del train["pushes_margin"]
    key = {"network": network_config(model_cfg, depth_range, camera), "train": train,
           "data": data.fingerprint()}
    if init:
        key["init"] = init
    return _normalised(key)


def save_checkpoint(state: TrainState, path: Path, key: dict[str, Any]) -> None:
    """Write the whole training state atomically (tmp file, then rename)."""
    payload = {
        "format": CHECKPOINT_FORMAT, "resume_key": key, "epoch": state.epoch,
        "step": state.step, "history": state.history,
        "generator": state.generator.state_dict(), "critic": state.critic.state_dict(),
        "ema": None if state.ema is None else state.ema.state_dict(),
        "opt_g": state.opt_g.state_dict(), "opt_c": state.opt_c.state_dict(),
        "noise": state.noise.get_state(), "torch_rng": torch.get_rng_state(),
    }
    write_torch(payload, path, now=True)  # a resumable state, also inside an output set


def stash_path(path: Path, key: dict[str, Any]) -> Path:
    """Where the checkpoint of another run (config, data, init) waits beside this one:
    models/stash/<dataset>-<hash of its resume key>.pt, outside the model folder, which is a
    DVC dep of the stages after training."""
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:12]
    return path.parent.parent / "stash" / f"{path.parent.name}-{digest}.pt"


def swap_checkpoint(path: Path, key: dict[str, Any]) -> str:
    """Before a run starts: move a checkpoint of another run aside to its stash, and bring
    this run's stashed checkpoint back, if there is one. So one accidental param change costs
    no finished run: changing it back resumes where that run was. Returns what was done."""
    notes = []
    if path.is_file():
        old = read_torch(path, "training checkpoint")
        if old.get("format") == CHECKPOINT_FORMAT and old.get("resume_key") != key:
            aside = stash_path(path, old["resume_key"])
            aside.parent.mkdir(parents=True, exist_ok=True)
            os.replace(path, aside)
            notes.append(f"the checkpoint of a different config or data was moved to {aside}")
    mine = stash_path(path, key)
    if not path.is_file() and mine.is_file():
        os.replace(mine, path)
        notes.append(f"this config's checkpoint came back from {mine}")
    return "; ".join(notes)


def try_resume(state: TrainState, path: Path, key: dict[str, Any], epochs: int) -> str:
    """Load `path` into `state` if it belongs to this run; return why it was (not) used."""
    if not path.is_file():
        return "no checkpoint, starting fresh"
    ckpt = read_torch(path, "training checkpoint")
    if ckpt.get("format") != CHECKPOINT_FORMAT or ckpt.get("resume_key") != key:
        return f"checkpoint {path} is from a different config or data, starting fresh"
    if ckpt["epoch"] > epochs:
        return f"checkpoint {path} has {ckpt['epoch']} epochs > train.epochs, starting fresh"
    state.generator.load_state_dict(ckpt["generator"])
    state.critic.load_state_dict(ckpt["critic"])
    if state.ema is not None:
        state.ema.load_state_dict(ckpt["ema"])
    state.opt_g.load_state_dict(ckpt["opt_g"])
    state.opt_c.load_state_dict(ckpt["opt_c"])
    state.noise.set_state(ckpt["noise"])
    torch.set_rng_state(ckpt["torch_rng"])
    state.epoch, state.step, state.history = ckpt["epoch"], ckpt["step"], list(ckpt["history"])
    return f"resumed from {path} after epoch {state.epoch}"


def check_finite_weights(module: torch.nn.Module, what: str) -> None:
    """TrainingDivergedError naming the first non-finite parameter or buffer of `module`."""
    for name, tensor in [*module.named_parameters(), *module.named_buffers()]:
        if tensor.is_floating_point() and not torch.isfinite(tensor).all():
            raise TrainingDivergedError(f"{what}: {name} is not finite; the last checkpoint "
                                        "and model files are kept (lower train.<dataset>.lr?)")


def check_finite(state: TrainState, metrics: dict[str, float]) -> None:
    """Stop before an epoch whose losses or weights are non-finite is checkpointed or exported:
    what is on disk stays the last good state."""
    bad = sorted(k for k, v in metrics.items() if not math.isfinite(v))
    if bad:
        raise TrainingDivergedError(f"epoch {state.epoch}: {', '.join(bad)} not finite; the "
                                    "last checkpoint and model files are kept (lower "
                                    "train.<dataset>.lr?)")
    check_finite_weights(state.generator, f"epoch {state.epoch}, generator")
    check_finite_weights(state.critic, f"epoch {state.epoch}, critic")


def save_model(module: Generator | Critic, kind: str, path: Path, epochs: int) -> None:
    """A self-contained model file: weights plus the config needed to rebuild the network."""
    camera = module.frame.camera if isinstance(module, Generator) else None
    payload = {"format": MODEL_FORMAT.format(kind=kind), "epochs_trained": epochs,
               "config": network_config(module.cfg, module.depth_range, camera),
               "state_dict": {k: v.cpu() for k, v in module.state_dict().items()}}
    write_torch(payload, path)


def exported_generator(state: TrainState, data: ShardDataset, cfg: TrainConfig,
                       device: torch.device) -> Generator:
    """The generator that sampling uses: the weight average (BN re-estimated) when kept."""
    if state.ema is None:
        return state.generator
    export = copy.deepcopy(state.ema)
    recalibrate_batch_norm(export, data, cfg.bn_batches, cfg.seed + 2, device)
    return export


class _Metrics:
    """dvclive logging; the lead declares the plots in dvc.yaml, hence dvcyaml=False.

    DVCLive writes as training goes, into `.<name>.running` beside `live_dir` (watch it
    there); at the end that folder replaces `live_dir` with the stage's other outputs, so a run
    that fails leaves the old curves beside the old models. A fresh Live replays the
    checkpoint's history, so the files always match the weights, even when a run died between
    logging and checkpointing."""

    KEYS = ("critic_loss", "wasserstein", "gradient_penalty", "generator_loss", "best_of_many",
            "nearest_label", "data_wait_fraction", "samples_per_s")

    def __init__(self, live_dir: Path | None, history: list[dict[str, float]]) -> None:
        self.live, self.final = None, live_dir
        if live_dir is not None:
            from dvclive import Live

            self.staging = live_dir.parent / f".{live_dir.name}.running"
            shutil.rmtree(self.staging, ignore_errors=True)
            self.live = Live(str(self.staging), dvcyaml=False, save_dvc_exp=False)
            for metrics in history:
                self.log(metrics)

    def log(self, metrics: dict[str, float]) -> None:
        if self.live is None:
            return
        for key in self.KEYS:
            if key in metrics:
                self.live.log_metric(f"train/{key}", metrics[key])
        self.live.next_step()

    def end(self) -> None:
        if self.live is not None:
            self.live.end()
            place_dir(self.staging, self.final)


def train(data: ShardDataset, model_cfg: ModelConfig, train_cfg: TrainConfig,
          depth_range: DepthRange, out_dir: str | Path, *, camera: CameraConfig | None = None,
          live_dir: str | Path | None = None, init_dir: str | Path | None = None,
          on_epoch: Callable[[int, dict[str, float]], None] | None = None) -> TrainResult:
    """Train (or resume) and write `generator.pt`, `critic.pt` and `checkpoint.pt` in out_dir,
    with torch on `train_cfg.threads` threads.

    `data` must read headings with the generator's frame (`ShardDataset(frame=...)`).
    `init_dir`: start from the networks saved there (`train.<dataset>.init_from`).
    """
    with torch_threads(train_cfg.threads):
        return _train(data, model_cfg, train_cfg, depth_range, Path(out_dir), camera,
                      live_dir, init_dir, on_epoch)


def _train(data: ShardDataset, model_cfg: ModelConfig, train_cfg: TrainConfig,
           depth_range: DepthRange, out_dir: Path, camera: CameraConfig | None,
           live_dir: str | Path | None, init_dir: str | Path | None,
           on_epoch: Callable[[int, dict[str, float]], None] | None) -> TrainResult:
    if model_cfg.frame not in ("world", train_cfg.frame):
        raise ConfigError(f"model.frame is {model_cfg.frame!r}: the frame is set per dataset, "
                          f"as train.<dataset>.frame (here {train_cfg.frame!r})")
    device = resolve_device(train_cfg.device)
    state = build_state(model_cfg, train_cfg, depth_range, device, camera)
    if state.generator.frame.kind != "world" and data.frame != state.generator.frame:
        raise ValueError(f"train.frame is {train_cfg.frame!r} but the training data reads "
                         f"headings with {data.frame}: pass ShardDataset(frame=...) the same")
    check_label_choice(data, train_cfg)
    check_survival_data(data, train_cfg, model_cfg)
    init_dir = None if init_dir is None else Path(init_dir)
    if init_dir is not None:
        load_init(state, init_dir, depth_range, camera)
    key = resume_key(model_cfg, train_cfg, depth_range, data, camera,
                     init_fingerprint(init_dir))
    ckpt_path = out_dir / "checkpoint.pt"
    swapped = swap_checkpoint(ckpt_path, key)
    note = "; ".join(n for n in (swapped, try_resume(state, ckpt_path, key, train_cfg.epochs)) if n)
    resumed_from = state.epoch if note.startswith("resumed") else None
    metrics_log = _Metrics(Path(live_dir) if live_dir else None, state.history)
    first, start, wait = state.epoch, time.perf_counter(), 0.0
    while state.epoch < train_cfg.epochs:
        metrics = run_epoch(state, data, train_cfg, device)
        check_finite(state, metrics)
        wait += metrics["data_wait_fraction"] * metrics["epoch_seconds"]
        metrics_log.log(metrics)
        if state.epoch % train_cfg.checkpoint_every == 0 or state.epoch == train_cfg.epochs:
            save_checkpoint(state, ckpt_path, key)
        if on_epoch is not None:
            on_epoch(state.epoch, metrics)
    metrics_log.end()
    generator = exported_generator(state, data, train_cfg, device)
    if train_cfg.survival_head:
        fit_survival_head(generator, data)
    check_finite_weights(generator, f"the exported generator after epoch {state.epoch}")
    save_model(generator, "generator", out_dir / "generator.pt", state.epoch)
    save_model(state.critic, "critic", out_dir / "critic.pt", state.epoch)
    seconds = time.perf_counter() - start
    run = state.epoch - first
    return TrainResult(state.history, run, resumed_from, note, seconds,
                       run * len(data) * data.batch_size / seconds if run else 0.0,
                       wait / seconds if run else 0.0)
