"""Inference-only model rewrites: batch norm folded into convolutions, the four heads fused, weights cast.

Each rewrite leaves the maps unchanged up to rounding (float32) or bf16 rounding (cast weights).
"""

from __future__ import annotations

import copy

import torch
from torch import nn


def _folded_conv(conv: nn.Conv2d | nn.ConvTranspose2d, bn: nn.BatchNorm2d) -> nn.Module:
    """A copy of `conv` whose weights include the (eval-mode) batch norm that follows it."""
    folded = copy.deepcopy(conv)
    scale = bn.weight.detach() / torch.sqrt(bn.running_var + bn.eps)
    shift = bn.bias.detach() - bn.running_mean * scale
    # Conv2d weights are (out, in, k, k); ConvTranspose2d weights are (in, out, k, k).
    shape = (1, -1, 1, 1) if isinstance(conv, nn.ConvTranspose2d) else (-1, 1, 1, 1)
    bias = conv.bias.detach() if conv.bias is not None else torch.zeros_like(bn.running_mean)
    with torch.no_grad():
        folded.weight.mul_(scale.reshape(shape))
        folded.bias = nn.Parameter(bias * scale + shift)
    return folded


def fold_batchnorm(model: nn.Module) -> nn.Module:
    """An eval-mode copy of `model` with every conv → BatchNorm2d pair merged into one conv.

    Pairs are found inside ``nn.Sequential`` containers (conv, then BN, as in ConvBnRelu and
    DeconvBnRelu) and as the ``conv1/bn1``, ``conv2/bn2`` attributes of residual blocks; each
    folded BN becomes ``nn.Identity``. The input model is not modified.
    """
    model = copy.deepcopy(model).eval()
    convs = (nn.Conv2d, nn.ConvTranspose2d)
    for module in model.modules():
        if isinstance(module, nn.Sequential):
            children = list(module._modules.items())
            for (name_a, a), (name_b, b) in zip(children, children[1:]):
                if isinstance(a, convs) and isinstance(b, nn.BatchNorm2d):
                    module._modules[name_a] = _folded_conv(a, b)
                    module._modules[name_b] = nn.Identity()
        for conv_name, bn_name in (("conv1", "bn1"), ("conv2", "bn2")):
            conv, bn = getattr(module, conv_name, None), getattr(module, bn_name, None)
            if isinstance(conv, convs) and isinstance(bn, nn.BatchNorm2d):
                setattr(module, conv_name, _folded_conv(conv, bn))
                setattr(module, bn_name, nn.Identity())
    return model


class FusedHeads(nn.Module):
    """The four 2x2 head convolutions of GR-CNN / GR-AttNet as one convolution with four outputs (eval only)."""

    def __init__(self, heads: nn.Module) -> None:
        super().__init__()
        parts = (heads.quality, heads.cos, heads.sin, heads.width)
        first = parts[0]
        self.conv = nn.Conv2d(first.in_channels, 4, first.kernel_size, stride=first.stride, padding=first.padding)
        with torch.no_grad():
            self.conv.weight.copy_(torch.cat([h.weight for h in parts], dim=0))
            self.conv.bias.copy_(torch.cat([h.bias for h in parts], dim=0))

    def forward(self, x: torch.Tensor):
        maps = self.conv(x)
        return maps[:, 0:1], maps[:, 1:2], maps[:, 2:3], maps[:, 3:4]


def fuse_heads(model: nn.Module) -> nn.Module:
    """`model` (changed in place, eval mode) with its ``heads`` replaced by :class:`FusedHeads`.

    Dropout before the heads is the identity in eval mode, so the maps are unchanged.
    Models without GR-ConvNet-style heads (GG-CNN) are returned as they are.
    """
    heads = getattr(model, "heads", None)
    if heads is not None and all(isinstance(getattr(heads, n, None), nn.Conv2d) for n in ("quality", "cos", "sin", "width")):
        model.eval()
        model.heads = FusedHeads(heads)
    return model


def cast_conv_weights(model: nn.Module, dtype: torch.dtype) -> nn.Module:
    """Store every convolution's weight and bias in `dtype` (in place), so autocast need not cast them per call."""
    for module in model.modules():
        if isinstance(module, (nn.Conv2d, nn.ConvTranspose2d)):
            module.to(dtype)
    return model
