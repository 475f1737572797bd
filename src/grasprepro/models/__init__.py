"""The grasp networks: GR-CNN, GR-AttNet, GG-CNN and GG-CNN2, built by name.

Every model maps (B, C, H, W) to raw (quality, cos 2θ, sin 2θ, width) maps of shape
(B, 1, H, W). Options:

- ``kernels`` (GR-AttNet only, default (3, 7)): odd positive attention kernel sizes, >= 2.
- ``variant`` (GR-AttNet only, default "paper"): "paper" = 5 GR-ConvNet residual blocks +
  dropout 0.1; "released" = 3 residual blocks with ReLU after the sum, no dropout, no
  activation after the attention squeeze (see :mod:`grasprepro.models.grattnet`).
- ``gate`` (GR-AttNet only, default "softmax"): "softmax" across branches (released
  code) or "sigmoid" per branch (paper text).
- ``width_mult`` (all): every channel count c becomes max(1, round(c * width_mult));
  GR-AttNet's squeeze width is max(round(32 * width_mult), C // 16) with C = 4 * width.
- ``in_channels`` (all): default 4 (depth + RGB) for GR-CNN / GR-AttNet and 1 (depth
  only) for GG-CNN / GG-CNN2.

GR-AttNet-only options passed to another model raise GraspReproError rather than being
ignored.
"""

from __future__ import annotations

import math

from torch import nn

from grasprepro import GraspReproError
from grasprepro.models.blocks import scaled_channels
from grasprepro.models.ggcnn import GGCNN, GGCNNConfig
from grasprepro.models.ggcnn2 import GGCNN2, GGCNN2Config
from grasprepro.models.grattnet import (
    GATES,
    VARIANT_DROPOUT,
    VARIANT_RELU_AFTER_SUM,
    VARIANT_RESIDUAL_BLOCKS,
    VARIANT_SQUEEZE_ACTIVATION,
    VARIANTS,
    GRAttNet,
    GRAttNetConfig,
    capture_attention,
)
from grasprepro.models.grcnn import GRConvNet, GRConvNetConfig
from grasprepro.models.spec import ARCHITECTURES, DEPTH_ONLY

MODEL_NAMES = ARCHITECTURES
DEFAULT_KERNELS = (3, 7)
DEFAULT_VARIANT = "paper"
DEFAULT_GATE = "softmax"
DEFAULT_IN_CHANNELS = {name: 1 if name in DEPTH_ONLY else 4 for name in MODEL_NAMES}
GR_BASE_WIDTH = 32

__all__ = [
    "MODEL_NAMES",
    "GATES",
    "VARIANTS",
    "GGCNN",
    "GGCNN2",
    "GRAttNet",
    "GRConvNet",
    "build_model",
    "capture_attention",
    "count_parameters",
]


def check_name(name: str) -> None:
    """Raise GraspReproError unless `name` is a known model."""
    if name not in MODEL_NAMES:
        raise GraspReproError(f"unknown model {name!r}; choose one of {', '.join(MODEL_NAMES)}")


def check_kernels(kernels: tuple[int, ...]) -> tuple[int, ...]:
    """Validate GR-AttNet attention kernel sizes: at least 2, each a positive odd integer."""
    kernels = tuple(kernels)
    for k in kernels:
        if isinstance(k, bool) or not isinstance(k, int) or k <= 0 or k % 2 == 0:
            raise GraspReproError(
                f"attention kernel size {k!r} is not allowed: kernel sizes must be positive odd "
                f"integers (1, 3, 5, 7, ...), got kernels {kernels}"
            )
    if len(kernels) < 2:
        raise GraspReproError(
            f"GR-AttNet needs at least 2 attention kernels (branches), got {kernels}; e.g. 3,7"
        )
    return kernels


def check_choice(option: str, value: str, allowed: tuple[str, ...]) -> None:
    """Raise GraspReproError unless `value` is one of `allowed`."""
    if value not in allowed:
        raise GraspReproError(f"unknown {option} {value!r}; choose one of {', '.join(allowed)}")


def check_width_mult(width_mult: float) -> None:
    """`width_mult` must be a finite positive number."""
    if isinstance(width_mult, bool) or not isinstance(width_mult, (int, float)) or not (
        math.isfinite(width_mult) and width_mult > 0
    ):
        raise GraspReproError(f"width_mult must be a finite number > 0, got {width_mult!r}")


def check_in_channels(in_channels: int) -> None:
    """`in_channels` must be a positive integer."""
    if isinstance(in_channels, bool) or not isinstance(in_channels, int) or in_channels < 1:
        raise GraspReproError(f"in_channels must be an integer >= 1, got {in_channels!r}")


def resolve_options(
    name: str, kernels: tuple[int, ...] | None, variant: str | None, gate: str | None
) -> tuple[tuple[int, ...], str, str]:
    """Check the GR-AttNet options and fill in their defaults; refuse them for other models."""
    check_name(name)
    if name != "grattnet":
        given = [opt for opt, value in (("kernels", kernels), ("variant", variant), ("gate", gate)) if value is not None]
        if given:
            raise GraspReproError(f"option(s) {', '.join(given)} apply to grattnet only, not to {name}")
        return DEFAULT_KERNELS, DEFAULT_VARIANT, DEFAULT_GATE
    kernels = check_kernels(DEFAULT_KERNELS if kernels is None else kernels)
    variant = DEFAULT_VARIANT if variant is None else variant
    gate = DEFAULT_GATE if gate is None else gate
    check_choice("variant", variant, VARIANTS)
    check_choice("gate", gate, GATES)
    return kernels, variant, gate


def build_model(
    name: str,
    *,
    kernels: tuple[int, ...] | None = None,
    variant: str | None = None,
    gate: str | None = None,
    width_mult: float = 1.0,
    in_channels: int | None = None,
) -> nn.Module:
    """Build "grcnn", "grattnet", "ggcnn" or "ggcnn2" (see the module docstring for the options)."""
    kernels, variant, gate = resolve_options(name, kernels, variant, gate)
    check_width_mult(width_mult)
    in_channels = DEFAULT_IN_CHANNELS[name] if in_channels is None else in_channels
    check_in_channels(in_channels)
    if name == "ggcnn":
        filters = tuple(scaled_channels(f, width_mult) for f in GGCNNConfig.filters)
        return GGCNN(GGCNNConfig(in_channels=in_channels, filters=filters))  # type: ignore[arg-type]
    if name == "ggcnn2":
        filters = tuple(scaled_channels(f, width_mult) for f in GGCNN2Config.filters)
        return GGCNN2(GGCNN2Config(in_channels=in_channels, filters=filters))  # type: ignore[arg-type]
    width = scaled_channels(GR_BASE_WIDTH, width_mult)
    if name == "grcnn":
        return GRConvNet(GRConvNetConfig(in_channels=in_channels, width=width))
    config = GRAttNetConfig(
        in_channels=in_channels,
        width=width,
        kernels=kernels,
        residual_blocks=VARIANT_RESIDUAL_BLOCKS[variant],
        dropout=VARIANT_DROPOUT[variant],
        gate=gate,
        squeeze_min=scaled_channels(GR_BASE_WIDTH, width_mult),
        squeeze_activation=VARIANT_SQUEEZE_ACTIVATION[variant],
        relu_after_sum=VARIANT_RELU_AFTER_SUM[variant],
    )
    return GRAttNet(config)


def count_parameters(model: nn.Module) -> int:
    """Number of trainable parameters (BatchNorm running statistics are buffers, not counted)."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
