"""GR-AttNet (Zhou et al. 2025): GR-CNN's encoder, a selective-kernel attention module,
residual blocks, GR-CNN's decoder and heads.

Attention module (after the third conv, at 4·width = 128 channels): one branch per odd
kernel k (k×k conv with bias, "same" padding, BN, ReLU); the branch outputs are summed,
globally average-pooled, squeezed by one fc C -> d with d = max(32, C/16) (with bias; no
BN), and expanded by one fc d -> C (with bias) per branch. A gate turns the branch logits
into weights: ``softmax`` across branches (the released code) or ``sigmoid`` per branch
independently (the paper's text says "Sigmoid"). The output is the weighted sum of the
branch outputs. Parameters: 16384·Σk² + 4608·n + 4128 at width 32 (n branches); neither the
gate nor the squeeze activation adds any.

What is taken from where, and what is assumed (the released network.py, zsliu0304/GR-AttNet@20a9137,
ships its attention class with an empty body: "still being organized"):

* Residual blocks: ``released`` = the released file's ``ResidualBlock``, which returns
  ``relu(x + f(x))``; ``paper`` = GR-ConvNet's block (no ReLU after the sum), since the
  paper's counts (2.8M / 3.1M) need GR-CNN's five blocks.
* Attention body: from the same network.py at 06f1e49 (a commit no longer on the repository's branch), which has one
  (branches conv+BN+ReLU, sum, mean over H and W, ``fc`` C->d, one fc d->C per branch,
  softmax over branches, weighted sum). Its squeeze has no activation; ``released`` follows
  it (squeeze activation ``none``). ASSUMPTION for ``paper``: a ReLU after the squeeze, as in
  selective-kernel networks (SKNet: fc, BN, ReLU; we keep the ReLU, not the BN, to keep the
  parameter count the paper's). The paper does not say.
* ASSUMPTION for both: convolutions and transposed convolutions are Xavier-uniform
  initialised as GR-ConvNet does (the released file sets no initialisation; PyTorch's default
  would apply there).
* Dropout: ``paper`` 0.1 before each head (GR-ConvNet's); ``released`` none (the released file
  has no dropout).

Variants: ``paper`` keeps GR-CNN's 5 residual blocks; its parameter counts are 2,864,516
(3x3+7x7) and 3,126,660 (5x5+7x7): the audit finds 3.1M consistent and 2.8M consistent only if
truncated (2,864,516 rounds to 2.9M). ``released`` has 3 residual blocks (2,273,156 for
3x3+7x7), as the released network.py, and matches neither printed count.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from grasprepro.models.blocks import (
    ConvBnRelu,
    Decoder,
    Encoder,
    GraspHeads,
    GraspMaps,
    ResidualBlock,
    crop_padding,
    pad_to_multiple,
    xavier_init,
)
from grasprepro.models.configs import GATES, SQUEEZE_ACTIVATIONS, GRAttNetConfig

INPUT_MULTIPLE = 4


class SelectiveKernelAttention(nn.Module):
    """Selective-kernel attention over parallel k×k branches.

    After each forward, ``last_weights`` holds the detached branch weights, shape
    (B, n_branches, C); use `capture_attention` for the module's output map.
    """

    def __init__(self, channels: int, kernels: tuple[int, ...], squeeze: int, gate: str,
                 squeeze_activation: str = "relu") -> None:
        super().__init__()
        if gate not in GATES:
            raise ValueError(f"gate must be one of {GATES}, got {gate!r}")
        if squeeze_activation not in SQUEEZE_ACTIVATIONS:
            raise ValueError(f"squeeze_activation must be one of {SQUEEZE_ACTIVATIONS}, got {squeeze_activation!r}")
        self.gate = gate
        self.squeeze_activation = squeeze_activation
        self.branches = nn.ModuleList(ConvBnRelu(channels, channels, k, padding=k // 2) for k in kernels)
        self.squeeze = nn.Linear(channels, squeeze)
        self.expand = nn.ModuleList(nn.Linear(squeeze, channels) for _ in kernels)
        self.last_weights: torch.Tensor | None = None

    def branch_weights(self, summed: torch.Tensor) -> torch.Tensor:
        """Gate weights (B, n, C) from the summed branch features (B, C, h, w)."""
        z = self.squeeze(summed.mean(dim=(2, 3)))
        if self.squeeze_activation == "relu":
            z = F.relu(z)
        logits = torch.stack([fc(z) for fc in self.expand], dim=1)
        return torch.softmax(logits, dim=1) if self.gate == "softmax" else torch.sigmoid(logits)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        features = torch.stack([branch(x) for branch in self.branches], dim=1)  # (B, n, C, h, w)
        weights = self.branch_weights(features.sum(dim=1))
        self.last_weights = weights.detach()
        return (features * weights[..., None, None]).sum(dim=1)


class GRAttNet(nn.Module):
    """GR-AttNet: (B, C, H, W) -> (quality, cos 2θ, sin 2θ, width), each (B, 1, H, W), raw."""

    def __init__(self, config: GRAttNetConfig = GRAttNetConfig()) -> None:
        super().__init__()
        self.config = config
        channels = 4 * config.width
        squeeze = max(config.squeeze_min, channels // config.squeeze_ratio)
        self.encoder = Encoder(config.in_channels, config.width)
        self.attention = SelectiveKernelAttention(channels, config.kernels, squeeze, config.gate, config.squeeze_activation)
        self.residuals = nn.Sequential(*(ResidualBlock(channels, config.relu_after_sum) for _ in range(config.residual_blocks)))
        self.decoder = Decoder(config.width)
        self.heads = GraspHeads(config.width, config.dropout)
        xavier_init(self)

    def forward(self, x: torch.Tensor) -> GraspMaps:
        x, pads = pad_to_multiple(x, INPUT_MULTIPLE)
        features = self.decoder(self.residuals(self.attention(self.encoder(x))))
        q, c, s, w = self.heads(features)
        return tuple(crop_padding(m, pads) for m in (q, c, s, w))  # type: ignore[return-value]


def capture_attention(model: GRAttNet, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Run `model` on `x`; return the attention module's output (B, C, H/4, W/4) and its
    branch weights (B, n, C), both detached (the paper's Fig 5 "Att" panel is a view of the
    output, e.g. its channel mean)."""
    captured: list[torch.Tensor] = []
    handle = model.attention.register_forward_hook(lambda _m, _i, out: captured.append(out.detach()))
    try:
        with torch.no_grad():
            model(x)
    finally:
        handle.remove()
    assert model.attention.last_weights is not None
    return captured[0], model.attention.last_weights
