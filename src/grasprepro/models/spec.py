"""The one description of a network, from the config to the audit; importing it needs no torch.

A :class:`ModelSpec` names the architecture (one of :data:`ARCHITECTURES`), its GR-AttNet
options and its width multiplier. The same frozen value is built from a config entry
(:meth:`ModelSpec.from_config`), handed to the CLI as JSON (:meth:`ModelSpec.to_json` /
:meth:`ModelSpec.from_json`), stored in every checkpoint, timing file and evaluation summary
(:meth:`ModelSpec.as_dict`), and read back by the tables and the audit. Claims
(``paper_tables/claims.yaml``) name models by the same architecture names, so no name map exists.

:meth:`ModelSpec.config` gives the network's hyper-parameters: one config dataclass per
architecture (:mod:`grasprepro.models.configs`), which :func:`grasprepro.models.build_model` turns into the network.
This module owns the vocabularies of the architectures and a spec's keys; :mod:`~grasprepro.models.configs` those of
GR-AttNet's variants and gates; the config schema and ``claims.py`` are tested against them.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, replace
from functools import lru_cache
from typing import Any, Mapping, Sequence

from grasprepro import GraspReproError, json_object
from grasprepro.models.configs import (
    BASE_CONFIGS,
    DEFAULT_VARIANT,
    GRATTNET_VARIANTS,
    VARIANTS,
    ModelConfig,
    check_choice,
    check_width_mult,
)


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
        return cls._from_values(json_object(text, where, 'a JSON object such as {"name": "grcnn"}'), where)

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
