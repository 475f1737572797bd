"""GR-ConvNet ("GR-CNN", Kumra et al. 2020): encoder, residual blocks, decoder, four heads.

At width 32 with 4 input channels it has 1,900,900 parameters. The decoder gives
(H+1) x (W+1) maps and the 2x2 heads bring them back to H x W for H, W divisible by 4;
other sizes are zero-padded up to a multiple of 4 and the outputs cropped back.
"""

from __future__ import annotations

import torch
from torch import nn

from grasprepro.models.blocks import (
    Decoder,
    Encoder,
    GraspHeads,
    GraspMaps,
    ResidualBlock,
    crop_padding,
    pad_to_multiple,
    xavier_init,
)
from grasprepro.models.configs import GRConvNetConfig

INPUT_MULTIPLE = 4  # two stride-2 convolutions


class GRConvNet(nn.Module):
    """GR-CNN: (B, C, H, W) -> (quality, cos 2θ, sin 2θ, width), each (B, 1, H, W), raw."""

    def __init__(self, config: GRConvNetConfig = GRConvNetConfig()) -> None:
        super().__init__()
        self.config = config
        self.encoder = Encoder(config.in_channels, config.width)
        self.residuals = nn.Sequential(*(ResidualBlock(4 * config.width) for _ in range(config.residual_blocks)))
        self.decoder = Decoder(config.width)
        self.heads = GraspHeads(config.width, config.dropout)
        xavier_init(self)

    def forward(self, x: torch.Tensor) -> GraspMaps:
        x, pads = pad_to_multiple(x, INPUT_MULTIPLE)
        features = self.decoder(self.residuals(self.encoder(x)))
        q, c, s, w = self.heads(features)
        return tuple(crop_padding(m, pads) for m in (q, c, s, w))  # type: ignore[return-value]
