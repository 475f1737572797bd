"""GG-CNN (Morrison et al. 2018): a small fully convolutional net on depth.

Convs 9/5/3 with strides 3/2/2 and 32/16/8 filters, mirrored transposed convs, four 2x2
heads: 62,420 parameters with one input channel. The strides need H, W to be a multiple
of 12; other sizes (e.g. 224) are zero-padded up to one and the outputs cropped back,
so the output size always equals the input size (300 needs no padding).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from grasprepro.models.blocks import GraspMaps, crop_padding, pad_to_multiple, xavier_init
from grasprepro.models.configs import GGCNNConfig

INPUT_MULTIPLE = 12  # strides 3 * 2 * 2


class GGCNN(nn.Module):
    """GG-CNN: (B, C, H, W) -> (quality, cos 2θ, sin 2θ, width), each (B, 1, H, W), raw.

    No batch norm; ReLU after every conv and transposed conv, as in the original.
    """

    def __init__(self, config: GGCNNConfig = GGCNNConfig()) -> None:
        super().__init__()
        self.config = config
        f, k, s, p = config.filters, config.kernels, config.strides, config.paddings
        conv_in = (config.in_channels, f[0], f[1])
        self.convs = nn.ModuleList(
            nn.Conv2d(conv_in[i], f[i], k[i], stride=s[i], padding=p[i]) for i in range(3)
        )
        # Mirror of the convs, last layer first: 8 -> 8 (3x3 s2), 8 -> 16 (5x5 s2), 16 -> 32 (9x9 s3).
        deconv_in = (f[2], f[2], f[1])
        deconv_out = (f[2], f[1], f[0])
        self.deconvs = nn.ModuleList(
            nn.ConvTranspose2d(
                deconv_in[i], deconv_out[i], k[2 - i], stride=s[2 - i], padding=p[2 - i], output_padding=1
            )
            for i in range(3)
        )
        self.quality = nn.Conv2d(f[0], 1, 2)
        self.cos = nn.Conv2d(f[0], 1, 2)
        self.sin = nn.Conv2d(f[0], 1, 2)
        self.width = nn.Conv2d(f[0], 1, 2)
        xavier_init(self)

    def forward(self, x: torch.Tensor) -> GraspMaps:
        x, pads = pad_to_multiple(x, INPUT_MULTIPLE)
        for layer in (*self.convs, *self.deconvs):
            x = F.relu(layer(x))
        maps = (self.quality(x), self.cos(x), self.sin(x), self.width(x))
        return tuple(crop_padding(m, pads) for m in maps)  # type: ignore[return-value]
