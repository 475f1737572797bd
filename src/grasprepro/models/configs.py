"""Each architecture's hyper-parameters as a config dataclass (torch-free), and GR-AttNet's variants and gates.

:meth:`grasprepro.models.spec.ModelSpec.config` gives one of these for a spec; each network module builds its network
from its own (:func:`grasprepro.models.build_model`). GR-AttNet's variants are presets of its config
(:data:`GRATTNET_VARIANTS`). Importing this module imports nothing beyond the standard library.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence, Union

from grasprepro import GraspReproError


def scaled_channels(base: int, width_mult: float) -> int:
    """`base` channels scaled by `width_mult`, rounded to the nearest integer, at least 1."""
    return max(1, int(round(base * width_mult)))


def check_in_channels(in_channels: int) -> None:
    """`in_channels` must be a positive integer."""
    if isinstance(in_channels, bool) or not isinstance(in_channels, int) or in_channels < 1:
        raise GraspReproError(f"in_channels must be an integer >= 1, got {in_channels!r}")


def check_choice(option: str, value: str, allowed: Sequence[str]) -> None:
    """Raise GraspReproError unless `value` is one of `allowed`."""
    if value not in allowed:
        raise GraspReproError(f"unknown {option} {value!r}; choose one of {', '.join(allowed)}")


def check_kernels(kernels: tuple[int, ...]) -> None:
    """GR-AttNet attention kernel sizes: at least 2, each a positive odd integer."""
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


def check_width_mult(width_mult: float) -> None:
    """`width_mult` must be a finite positive number."""
    if isinstance(width_mult, bool) or not isinstance(width_mult, (int, float)) or not (
        math.isfinite(width_mult) and width_mult > 0
    ):
        raise GraspReproError(f"width_mult must be a finite number > 0, got {width_mult!r}")


# ---------------------------------------------------------------- each architecture's config


@dataclass(frozen=True)
class GRConvNetConfig:
    """GR-CNN hyper-parameters (defaults: the published network)."""

    in_channels: int = 4
    width: int = 32
    residual_blocks: int = 5
    dropout: float = 0.1

    def __post_init__(self) -> None:
        check_in_channels(self.in_channels)

    def scaled(self, width_mult: float) -> "GRConvNetConfig":
        """Every channel count c becomes max(1, round(c * width_mult))."""
        return replace(self, width=scaled_channels(self.width, width_mult))


#: How GR-AttNet turns its branch logits into weights: across branches (released code) or per branch (paper text).
GATES = ("softmax", "sigmoid")
SQUEEZE_ACTIVATIONS = ("relu", "none")


@dataclass(frozen=True)
class GRAttNetConfig:
    """GR-AttNet hyper-parameters (defaults: the paper's 3x3+7x7 network; see :mod:`grasprepro.models.grattnet`)."""

    in_channels: int = 4
    width: int = 32
    kernels: tuple[int, ...] = (3, 7)
    residual_blocks: int = 5
    dropout: float = 0.1
    gate: str = "softmax"
    squeeze_min: int = 32  # d = max(squeeze_min, channels // squeeze_ratio)
    squeeze_ratio: int = 16
    squeeze_activation: str = "relu"  # "relu" (paper variant, assumed) or "none" (the stored released body)
    relu_after_sum: bool = False  # residual blocks: relu(x + f(x)) as the released network.py

    def __post_init__(self) -> None:
        check_in_channels(self.in_channels)
        check_kernels(self.kernels)
        check_choice("gate", self.gate, GATES)
        check_choice("squeeze_activation", self.squeeze_activation, SQUEEZE_ACTIVATIONS)

    def scaled(self, width_mult: float) -> "GRAttNetConfig":
        """Width and squeeze minimum scaled: the squeeze is max(round(32 * m), C // 16) with C = 4 * width."""
        return replace(self, width=scaled_channels(self.width, width_mult),
                       squeeze_min=scaled_channels(self.squeeze_min, width_mult))


#: GR-AttNet's variants, presets of its config: ``paper`` = GR-ConvNet's 5 residual blocks and dropout 0.1;
#: ``released`` = 3 residual blocks with ReLU after the sum, no dropout, no activation after the squeeze.
GRATTNET_VARIANTS: dict[str, GRAttNetConfig] = {
    "paper": GRAttNetConfig(),
    "released": GRAttNetConfig(residual_blocks=3, dropout=0.0, squeeze_activation="none", relu_after_sum=True),
}
VARIANTS = tuple(GRATTNET_VARIANTS)
DEFAULT_VARIANT = "paper"


@dataclass(frozen=True)
class GGCNNConfig:
    """GG-CNN hyper-parameters (defaults: the published network)."""

    in_channels: int = 1
    filters: tuple[int, int, int] = (32, 16, 8)
    kernels: tuple[int, int, int] = (9, 5, 3)
    strides: tuple[int, int, int] = (3, 2, 2)
    paddings: tuple[int, int, int] = (3, 2, 1)

    def __post_init__(self) -> None:
        check_in_channels(self.in_channels)

    def scaled(self, width_mult: float) -> "GGCNNConfig":
        return replace(self, filters=tuple(scaled_channels(f, width_mult) for f in self.filters))


@dataclass(frozen=True)
class GGCNN2Config:
    """GG-CNN2 hyper-parameters (defaults: the published network).

    ``filters``: the first two conv pairs, the dilated convs, the convs after upsampling.
    """

    in_channels: int = 1
    filters: tuple[int, int, int, int] = (16, 16, 32, 16)
    dilated_kernel: int = 5
    dilations: tuple[int, int] = (2, 4)

    def __post_init__(self) -> None:
        check_in_channels(self.in_channels)

    def scaled(self, width_mult: float) -> "GGCNN2Config":
        return replace(self, filters=tuple(scaled_channels(f, width_mult) for f in self.filters))


ModelConfig = Union[GRConvNetConfig, GRAttNetConfig, GGCNNConfig, GGCNN2Config]
#: Each architecture's config at its defaults (GR-AttNet: its paper variant); the keys are the architecture names.
BASE_CONFIGS: dict[str, ModelConfig] = {
    "grcnn": GRConvNetConfig(),
    "grattnet": GRATTNET_VARIANTS[DEFAULT_VARIANT],
    "ggcnn": GGCNNConfig(),
    "ggcnn2": GGCNN2Config(),
}
