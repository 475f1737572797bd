"""GG-CNN2 (Morrison et al. 2020, IJRR): GG-CNN with max pooling, dilated convs and bilinear upsampling.

Layer list (as dougsm/ggcnn's models/ggcnn2.py builds it, written here from that description):

- two convs at full resolution (11x11 then 5x5, 16 filters), 2x2 max pool;
- two 5x5 convs (16 filters), 2x2 max pool (H/4 x W/4);
- two dilated 5x5 convs (32 filters, dilation 2 then 4, padding keeping the size);
- twice: bilinear upsampling x2 (corners aligned) and a 3x3 conv (16 filters);
- four 1x1 heads: quality, cos 2θ, sin 2θ, width.

ReLU after every conv but the heads; no batch norm; PyTorch's default biases.
66,676 parameters with one input channel (the layer-by-layer sum is in tests/models/test_models.py).
The two pools need H, W to be a multiple of 4; other sizes are zero-padded up to one and the
outputs cropped back, as GG-CNN does, so the output size equals the input size (300 needs none).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from grasprepro.models.blocks import GraspMaps, crop_padding, pad_to_multiple, xavier_init
from grasprepro.models.configs import GGCNN2Config

INPUT_MULTIPLE = 4  # two 2x2 max pools


def conv(c_in: int, c_out: int, kernel: int, dilation: int = 1) -> nn.Conv2d:
    """A stride-1 conv whose padding keeps H and W (kernel odd)."""
    return nn.Conv2d(c_in, c_out, kernel, padding=kernel // 2 * dilation, dilation=dilation)


class GGCNN2(nn.Module):
    """GG-CNN2: (B, C, H, W) -> (quality, cos 2θ, sin 2θ, width), each (B, 1, H, W), raw."""

    def __init__(self, config: GGCNN2Config = GGCNN2Config()) -> None:
        super().__init__()
        self.config = config
        first, second, dilated, up = config.filters
        k = config.dilated_kernel
        # Each stage ends in a 2x2 max pool.
        self.stage1 = nn.ModuleList([conv(config.in_channels, first, 11), conv(first, first, 5)])
        self.stage2 = nn.ModuleList([conv(first, second, 5), conv(second, second, 5)])
        self.dilated = nn.ModuleList(
            [conv(second, dilated, k, config.dilations[0]), conv(dilated, dilated, k, config.dilations[1])]
        )
        # Each conv follows a x2 bilinear upsampling.
        self.upsampled = nn.ModuleList([conv(dilated, up, 3), conv(up, up, 3)])
        self.quality = nn.Conv2d(up, 1, 1)
        self.cos = nn.Conv2d(up, 1, 1)
        self.sin = nn.Conv2d(up, 1, 1)
        self.width = nn.Conv2d(up, 1, 1)
        xavier_init(self)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """The trunk: (B, C, H, W) with H, W multiples of 4 -> (B, filters[3], H, W)."""
        for stage in (self.stage1, self.stage2):
            for layer in stage:
                x = F.relu(layer(x))
            x = F.max_pool2d(x, 2)
        for layer in self.dilated:
            x = F.relu(layer(x))
        for layer in self.upsampled:
            x = F.interpolate(x, scale_factor=2, mode="bilinear", align_corners=True)
            x = F.relu(layer(x))
        return x

    def forward(self, x: torch.Tensor) -> GraspMaps:
        x, pads = pad_to_multiple(x, INPUT_MULTIPLE)
        x = self.features(x)
        maps = (self.quality(x), self.cos(x), self.sin(x), self.width(x))
        return tuple(crop_padding(m, pads) for m in maps)  # type: ignore[return-value]
