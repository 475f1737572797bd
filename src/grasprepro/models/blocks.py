"""Building blocks shared by GR-CNN and GR-AttNet: encoder, residual blocks, decoder, heads.

Layer shapes follow GR-ConvNet (Kumra et al. 2020). Every convolution keeps PyTorch's
default bias; the published parameter counts depend on it.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

GraspMaps = tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]


class ConvBnRelu(nn.Sequential):
    """Conv2d (with bias) -> BatchNorm2d -> ReLU."""

    def __init__(self, c_in: int, c_out: int, kernel: int, stride: int = 1, padding: int = 0) -> None:
        super().__init__(
            nn.Conv2d(c_in, c_out, kernel, stride=stride, padding=padding),
            nn.BatchNorm2d(c_out),
            nn.ReLU(inplace=True),
        )


class DeconvBnRelu(nn.Sequential):
    """ConvTranspose2d (with bias) -> BatchNorm2d -> ReLU."""

    def __init__(
        self, c_in: int, c_out: int, kernel: int, stride: int, padding: int, output_padding: int
    ) -> None:
        super().__init__(
            nn.ConvTranspose2d(
                c_in, c_out, kernel, stride=stride, padding=padding, output_padding=output_padding
            ),
            nn.BatchNorm2d(c_out),
            nn.ReLU(inplace=True),
        )


class ResidualBlock(nn.Module):
    """conv3-BN-ReLU-conv3-BN plus the identity.

    ``relu_after_sum=False`` (GR-ConvNet's block): ``x + f(x)``, no activation after the sum.
    ``relu_after_sum=True`` (GR-AttNet's released network.py): ``relu(x + f(x))``.
    """

    def __init__(self, channels: int, relu_after_sum: bool = False) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(channels, channels, 3, padding=1)
        self.bn1 = nn.BatchNorm2d(channels)
        self.conv2 = nn.Conv2d(channels, channels, 3, padding=1)
        self.bn2 = nn.BatchNorm2d(channels)
        self.relu_after_sum = relu_after_sum

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = F.relu(self.bn1(self.conv1(x)))
        out = x + self.bn2(self.conv2(y))
        return F.relu(out) if self.relu_after_sum else out


class Encoder(nn.Sequential):
    """9x9 conv (in -> w), 4x4 stride-2 conv (-> 2w), 4x4 stride-2 conv (-> 4w): H/4 x W/4."""

    def __init__(self, in_channels: int, width: int) -> None:
        super().__init__(
            ConvBnRelu(in_channels, width, 9, padding=4),
            ConvBnRelu(width, 2 * width, 4, stride=2, padding=1),
            ConvBnRelu(2 * width, 4 * width, 4, stride=2, padding=1),
        )


class Decoder(nn.Sequential):
    """Transposed convs 4x4 s2 p1 op1 (-> 2w) and 4x4 s2 p2 op1 (-> w), each BN+ReLU, then a
    plain 9x9 transposed conv (-> w; no BN, no ReLU, as in GR-ConvNet): (H+1) x (W+1)."""

    def __init__(self, width: int) -> None:
        super().__init__(
            DeconvBnRelu(4 * width, 2 * width, 4, stride=2, padding=1, output_padding=1),
            DeconvBnRelu(2 * width, width, 4, stride=2, padding=2, output_padding=1),
            nn.ConvTranspose2d(width, width, 9, stride=1, padding=4),
        )


class GraspHeads(nn.Module):
    """Four 2x2 convs (quality, cos 2θ, sin 2θ, width), raw outputs, each after its own dropout."""

    def __init__(self, channels: int, dropout: float) -> None:
        super().__init__()
        self.quality = nn.Conv2d(channels, 1, 2)
        self.cos = nn.Conv2d(channels, 1, 2)
        self.sin = nn.Conv2d(channels, 1, 2)
        self.width = nn.Conv2d(channels, 1, 2)
        self.drops = nn.ModuleList(nn.Dropout(dropout) if dropout > 0 else nn.Identity() for _ in range(4))

    def forward(self, x: torch.Tensor) -> GraspMaps:
        heads = (self.quality, self.cos, self.sin, self.width)
        q, c, s, w = (head(drop(x)) for head, drop in zip(heads, self.drops))
        return q, c, s, w


def xavier_init(model: nn.Module) -> None:
    """Xavier-uniform (gain 1) weights for every conv and transposed conv, as GR-ConvNet and
    GG-CNN initialise them; biases, BN and fc layers keep PyTorch's defaults."""
    for module in model.modules():
        if isinstance(module, (nn.Conv2d, nn.ConvTranspose2d)):
            nn.init.xavier_uniform_(module.weight, gain=1.0)


def pad_to_multiple(x: torch.Tensor, multiple: int) -> tuple[torch.Tensor, tuple[int, int, int, int]]:
    """Zero-pad H and W up to a multiple of `multiple`, split evenly (extra pixel bottom/right).

    Returns the padded tensor and the (left, right, top, bottom) padding for `crop_padding`.
    """
    height, width = x.shape[-2:]
    extra_h = -height % multiple
    extra_w = -width % multiple
    pads = (extra_w // 2, extra_w - extra_w // 2, extra_h // 2, extra_h - extra_h // 2)
    if extra_h or extra_w:
        x = F.pad(x, pads)
    return x, pads


def crop_padding(x: torch.Tensor, pads: tuple[int, int, int, int]) -> torch.Tensor:
    """Undo `pad_to_multiple` on an output map of the padded size."""
    left, right, top, bottom = pads
    height, width = x.shape[-2:]
    return x[..., top : height - bottom, left : width - right]
