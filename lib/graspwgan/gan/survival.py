"""A survival head: P(a held grasp of type t on this image also survives the pushes).

The type head learns the label sets' type histogram, and a label set holds every type that held
under protocol 1: a training object with a power wrap holds about as many pinches, which hold
as well but fail protocol 2's six pushes where the wraps survive them (docs/gan.md, "A survival
head"). Whether a held grasp of a type survives can be read off the image (on training objects
held out, the head below tells the outcomes apart with a ROC AUC of 0.98), so after training a
linear head on the exported generator's depth features learns it from the labels' own outcome
(the shards' `pushes`): four logits, each label row teaching its own type's logit, a logistic
regression per type on frozen features. Sampling multiplies each type's probability by its
survival ** `sampling.survival_weight` (`networks.survival_weighted`).

Fitted on frozen features, the head leaves the generator's weights, and every grasp it places
for a given type, as trained; only the type draw moves. The fit is convex, starts from zero
weights and runs full-batch, so it has no randomness of its own.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch
from torch import nn

from graspwgan.core.errors import ConfigError, ShardDataError
from graspwgan.core.grasp import GRASP_TYPES
from graspwgan.core.params import ModelConfig, TrainConfig
from graspwgan.data.shards import PUSHES_UNKNOWN, read_shard_arrays
from graspwgan.gan.batches import ShardDataset
from graspwgan.gan.networks import Generator

FIT_STEPS = 300  # full-batch Adam steps; the default's labels: loss 0.179 (0.177 at 1,000)
FIT_LR = 0.05
FIT_L2 = 1e-3  # on the weights: keeps them finite where a type's labels all survived
ENCODE_ROWS = 4096  # images per encoder pass


def check_survival_data(data: ShardDataset, cfg: TrainConfig, model: ModelConfig) -> None:
    """With `train.<dataset>.survival_head`, refuse a generator without a type head (nothing
    to weigh) and data whose labels lack the pushes outcome, before any epoch is spent."""
    if not cfg.survival_head:
        return
    if model.type_from != "head":
        raise ConfigError("train.<dataset>.survival_head is true but model.type_from is "
                          f"{model.type_from!r}: it weighs a type head's draw (set it false)")
    unknown = data.pushes_counts()[2]
    if unknown:
        raise ShardDataError(f"train.<dataset>.survival_head is true but {unknown} of the "
                             f"{data.num_rows} shard rows carry no pushes outcome: their "
                             "labeller did not run the pushes (set it false, as for YCB)")


@torch.no_grad()
def survival_rows(generator: Generator, data: ShardDataset
                  ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Depth features (N, F), types (N,) and outcomes (N,) of every shard row that was
    pushed, one shard at a time (only the features are kept: streamed data fits too)."""
    generator.eval()
    device = next(generator.parameters()).device
    features, types, survived = [], [], []
    for path in data.paths:
        arrays = read_shard_arrays(path)
        pushed = arrays["pushes"] != PUSHES_UNKNOWN
        depth = torch.from_numpy(np.ascontiguousarray(arrays["depth"][pushed])).to(device)
        features.append(encoded(generator, depth))
        types.append(torch.from_numpy(arrays["grasp_type"][pushed].astype(np.int64)))
        survived.append(torch.from_numpy(arrays["pushes"][pushed] == 1).float())
    return torch.cat(features), torch.cat(types).to(device), torch.cat(survived).to(device)


def encoded(generator: Generator, depth: torch.Tensor) -> torch.Tensor:
    """(N, F) the generator's depth features of (N, 1024) images, `ENCODE_ROWS` at a time
    (bounded memory for any N)."""
    return torch.cat([generator.encode(chunk) for chunk in depth.split(ENCODE_ROWS)])


def fit_head(features: torch.Tensor, types: torch.Tensor, survived: torch.Tensor) -> nn.Linear:
    """The linear head whose logit of each row's own type predicts its outcome."""
    head = nn.Linear(features.shape[1], len(GRASP_TYPES)).to(features.device)
    nn.init.zeros_(head.weight)
    nn.init.zeros_(head.bias)
    opt = torch.optim.Adam(head.parameters(), lr=FIT_LR)
    return fit_type_logits(head, opt, features, types, survived, FIT_STEPS,
                           lambda: FIT_L2 * head.weight.square().sum())


def fit_type_logits(head: nn.Module, opt: torch.optim.Optimizer, features: torch.Tensor,
                    types: torch.Tensor, outcome: torch.Tensor, steps: int,
                    penalty: Callable[[], torch.Tensor] | None = None) -> nn.Module:
    """`steps` full-batch steps of `opt` teaching each row's own type's logit of `head`
    (N, F) -> (N, 4) its outcome (logistic loss, plus `penalty`); `head`, frozen."""
    rows = types[:, None]
    for _ in range(steps):
        logit = head(features).gather(1, rows)[:, 0]
        loss = nn.functional.binary_cross_entropy_with_logits(logit, outcome)
        if penalty is not None:
            loss = loss + penalty()
        opt.zero_grad()
        loss.backward()
        opt.step()
    return head.requires_grad_(False)


def fit_survival_head(generator: Generator, data: ShardDataset) -> None:
    """Fit `generator.survival_head` on its frozen features of `data`'s pushed rows."""
    with torch.enable_grad():
        generator.survival_head = fit_head(*survival_rows(generator, data))
