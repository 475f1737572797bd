"""The one description of a network, from the config to the audit; importing it needs no torch.

A :class:`ModelSpec` names the architecture (one of :data:`ARCHITECTURES`), its GR-AttNet
options and its width multiplier. The same frozen value is built from a config entry
(:meth:`ModelSpec.from_config`), handed to the CLI as JSON (:meth:`ModelSpec.to_json` /
:meth:`ModelSpec.from_json`), stored in every checkpoint, timing file and evaluation summary
(:meth:`ModelSpec.as_dict`), and read back by the tables and the audit. Claims
(``paper_tables/claims.yaml``) name models by the same architecture names, so no name map exists.

:meth:`ModelSpec.config` gives the network's hyper-parameters: one config dataclass per
architecture (:class:`GRConvNetConfig`, :class:`GRAttNetConfig`, :class:`GGCNNConfig`,
:class:`GGCNN2Config`), which :func:`grasprepro.models.build_model` turns into the network.
GR-AttNet's variants are presets of its config (:data:`GRATTNET_VARIANTS`). This module owns the
vocabularies: architectures, GR-AttNet variants, gates; the config schema and ``claims.py`` are
tested against them.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, replace
from functools import lru_cache
from typing import Any, Mapping, Sequence, Union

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
#: The architectures grasprepro builds (the config schema's enum and claims.py are tested against it).
ARCHITECTURES = tuple(BASE_CONFIGS)
#: How the paper and the tables spell each architecture.
FAMILY_LABELS = {"grcnn": "GR-CNN", "grattnet": "GR-AttNet", "ggcnn": "GG-CNN", "ggcnn2": "GG-CNN2"}
#: The architectures whose public code takes depth alone (the others: depth, R, G, B).
DEPTH_ONLY = frozenset(name for name, config in BASE_CONFIGS.items() if config.in_channels == 1)
#: Options a spec gives GR-AttNet alone.
GRATTNET_OPTIONS = ("kernels", "variant", "gate")
SPEC_KEYS = ("name", *GRATTNET_OPTIONS, "width_mult")
#: Keys a ``models.<key>`` config entry may set beside its spec: training settings of that model alone
#: (its input size, e.g. GG-CNN at 300 as its public code; its width target), overriding the training block's.
MODEL_SETTINGS = ("input_size", "width_target")


def kernels_label(kernels: Sequence[int] | None) -> str:
    """How the tables name a kernel combination: (3, 7) -> "3x3+7x7"; none -> ""."""
    return "+".join(f"{k}x{k}" for k in kernels) if kernels else ""


# ---------------------------------------------------------------- the spec


@dataclass(frozen=True)
class ModelSpec:
    """An architecture: name, GR-AttNet kernels / variant / gate (None for the others), width multiplier."""

    name: str
    kernels: tuple[int, ...] | None = None
    variant: str | None = None
    gate: str | None = None
    width_mult: float = 1.0

    def __post_init__(self) -> None:
        check_choice("model", self.name, ARCHITECTURES)
        check_width_mult(self.width_mult)
        object.__setattr__(self, "width_mult", float(self.width_mult))
        if self.name != "grattnet":
            given = [option for option in GRATTNET_OPTIONS if getattr(self, option) is not None]
            if given:
                raise GraspReproError(f"option(s) {', '.join(given)} apply to grattnet only, not to {self.name}")
            return
        variant = DEFAULT_VARIANT if self.variant is None else self.variant
        check_choice("variant", variant, VARIANTS)
        preset = GRATTNET_VARIANTS[variant]
        object.__setattr__(self, "variant", variant)
        object.__setattr__(self, "kernels", preset.kernels if self.kernels is None else tuple(self.kernels))
        object.__setattr__(self, "gate", preset.gate if self.gate is None else self.gate)
        self.config()  # checks the kernels and the gate

    # -- construction and serialisation --

    @classmethod
    def from_config(cls, entry: Mapping[str, Any], default_width_mult: float = 1.0, where: str = "models") -> "ModelSpec":
        """The spec of one ``models.<key>`` config entry, whose keys the config schema has checked; its own
        ``width_mult`` overrides the default (its MODEL_SETTINGS are training settings, not part of the spec)."""
        kernels = entry.get("kernels")
        try:
            return cls(str(entry["name"]), None if kernels is None else tuple(kernels), entry.get("variant"),
                       entry.get("gate"), float(entry.get("width_mult", default_width_mult)))
        except GraspReproError as error:
            raise GraspReproError(f"config: {where}: {error}") from None

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], where: str = "model spec") -> "ModelSpec":
        """Rebuild from :meth:`as_dict` output (a checkpoint's, a result file's): every key is required, so a width
        or variant is never read from a default (a spec the user writes goes through :meth:`from_json`)."""
        if set(values) != set(SPEC_KEYS):
            raise GraspReproError(f"{where}: not a recorded model spec (keys {sorted(values)}; expected {list(SPEC_KEYS)})")
        return cls._from_values(values, where)

    @classmethod
    def _from_values(cls, values: Mapping[str, Any], where: str) -> "ModelSpec":
        """A spec of `name` and any of the other keys (the rest: the architecture's defaults); unknown keys: an error."""
        unknown = sorted(set(values) - set(SPEC_KEYS))
        if unknown or "name" not in values:
            raise GraspReproError(f"{where}: not a model spec (keys {sorted(values)}; expected {list(SPEC_KEYS)})")
        kernels = values.get("kernels")
        try:
            return cls(str(values["name"]), None if kernels is None else tuple(kernels),
                       values.get("variant"), values.get("gate"), values.get("width_mult", 1.0))
        except GraspReproError as error:
            raise GraspReproError(f"{where}: {error}") from None

    @classmethod
    def from_json(cls, text: str, where: str = "--model-spec") -> "ModelSpec":
        try:
            values = json.loads(text)
        except json.JSONDecodeError as error:
            raise GraspReproError(f"{where}: not valid JSON ({error})") from None
        if not isinstance(values, dict):
            raise GraspReproError(f"{where}: expected a JSON object such as {{\"name\": \"grcnn\"}}")
        return cls._from_values(values, where)

    def as_dict(self) -> dict:
        values = asdict(self)
        values["kernels"] = list(self.kernels) if self.kernels is not None else None
        return values

    def to_json(self) -> str:
        return json.dumps(self.as_dict(), sort_keys=True, separators=(",", ":"))

    # -- what it is --

    def config(self) -> ModelConfig:
        """The network's hyper-parameters: the architecture's config (GR-AttNet: its variant's preset with these
        kernels and gate), every channel count scaled by the width multiplier."""
        base = BASE_CONFIGS[self.name]
        if self.name == "grattnet":
            base = replace(GRATTNET_VARIANTS[self.variant], kernels=self.kernels, gate=self.gate)
        return base.scaled(self.width_mult)

    @property
    def channels(self) -> str:
        """The network input: ``depth`` for GG-CNN and GG-CNN2, ``rgbd`` (depth, R, G, B) for the others."""
        return "depth" if self.name in DEPTH_ONLY else "rgbd"

    @property
    def family(self) -> str:
        """GR-AttNet, GR-CNN, GG-CNN or GG-CNN2."""
        return FAMILY_LABELS[self.name]

    @property
    def kernels_label(self) -> str:
        return kernels_label(self.kernels)

    @property
    def label(self) -> str:
        """E.g. "GR-CNN" or "GR-AttNet-paper 3x3+7x7 (softmax)"."""
        if self.name != "grattnet":
            return self.family
        return f"GR-AttNet-{self.variant} {self.kernels_label} ({self.gate})"

    def at_full_width(self) -> "ModelSpec":
        """The same architecture at width multiplier 1 (what the paper counts)."""
        return replace(self, width_mult=1.0)

    def build(self):
        """The untrained network (torch.nn.Module)."""
        from grasprepro.models import build_model

        return build_model(self.config())

    def parameters(self) -> int:
        """Trainable parameters of this spec."""
        return _count(self)

    def full_width_parameters(self) -> int:
        """Trainable parameters at full width, as the paper counts them."""
        return _count(self.at_full_width())


@lru_cache(maxsize=None)
def _count(spec: ModelSpec) -> int:
    from grasprepro.models import count_parameters

    return int(count_parameters(spec.build()))
