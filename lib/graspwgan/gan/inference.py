"""The generator in the form sampling runs it: each batch norm folded into the layer before
it, the convolutions channels-last.

In eval mode a batch norm is a fixed affine map per channel, so it and the convolution or
linear layer before it are one layer with other weights; channels-last (NHWC) memory lets
oneDNN pick faster convolution kernels. The function is the same, the float rounding is not:
on Table 1's 600 test objects the samples move by at most ~54 µm, none changes type, and the
GAN's 600 trials keep their outcomes (`python benchmarks/bench_bn_fold.py`), while the
generator alone is 1.3–1.5x faster on CPU (docs/benchmarks.md). `load_generator` returns this
form; training keeps the batch norms it learns with.
"""

from __future__ import annotations

import copy

import torch
from torch import nn

from graspwgan.gan.networks import Generator


def inference_form(generator: Generator) -> Generator:
    """A copy of `generator` in eval mode, its batch norms folded and its encoder's
    convolutions channels-last."""
    out = copy.deepcopy(generator).eval()
    with torch.no_grad():
        _fold(out.encoder.net)
        _fold(out.body)
    out.encoder.net = _ChannelsLast(out.encoder.net)
    return out


def _fold(layers: nn.Sequential) -> None:
    """Each (layer, batch norm) pair of `layers` as (one layer, identity), in place."""
    for i in range(len(layers) - 1):
        if isinstance(layers[i + 1], nn.BatchNorm1d | nn.BatchNorm2d):
            layers[i] = _folded_layer(layers[i], layers[i + 1])
            layers[i + 1] = nn.Identity()


def _folded_layer(layer: nn.Module, norm: nn.Module) -> nn.Module:
    """`layer` (Conv2d or Linear) followed by `norm` (eval mode) as one layer with a bias."""
    assert isinstance(layer, nn.Conv2d | nn.Linear) and norm.running_var is not None
    scale = norm.weight / torch.sqrt(norm.running_var + norm.eps)
    bias = layer.bias if layer.bias is not None else torch.zeros_like(norm.running_mean)
    if isinstance(layer, nn.Conv2d):
        out: nn.Module = nn.Conv2d(layer.in_channels, layer.out_channels, layer.kernel_size,
                                   stride=layer.stride, padding=layer.padding)
    else:
        out = nn.Linear(layer.in_features, layer.out_features)
    out.weight.copy_(layer.weight * scale.view(-1, *(1,) * (layer.weight.dim() - 1)))
    out.bias.copy_((bias - norm.running_mean) * scale + norm.bias)
    return out


class _ChannelsLast(nn.Module):
    """A convolution stack run on channels-last (NHWC) tensors."""

    def __init__(self, net: nn.Sequential) -> None:
        super().__init__()
        self.net = net.to(memory_format=torch.channels_last)

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        return self.net(image.contiguous(memory_format=torch.channels_last))
