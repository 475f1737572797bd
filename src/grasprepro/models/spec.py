"""The one description of a network architecture, used from the config to the audit.

A :class:`ModelSpec` names the architecture (``grcnn``, ``grattnet``, ``ggcnn`` or ``ggcnn2``), its
GR-AttNet options and its width multiplier. The same frozen value is built from a
config entry (:meth:`ModelSpec.from_config`), handed to the CLI as JSON
(:meth:`ModelSpec.to_json` / :meth:`ModelSpec.from_json`), stored in every checkpoint,
timing file and evaluation summary (:meth:`ModelSpec.as_dict`), and read back by the
tables and the audit. Claims (``paper_tables/claims.yaml``) name models by the same
architecture names, so no name map exists anywhere.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, replace
from functools import lru_cache
from typing import Any, Mapping, Sequence

from grasprepro import GraspReproError

#: The architectures grasprepro builds (grasprepro.models builds them; the config schema's enum repeats them).
ARCHITECTURES = ("grcnn", "grattnet", "ggcnn", "ggcnn2")
#: How the paper and the tables spell each architecture.
FAMILY_LABELS = {"grcnn": "GR-CNN", "grattnet": "GR-AttNet", "ggcnn": "GG-CNN", "ggcnn2": "GG-CNN2"}
#: The architectures whose public code takes depth alone (the others: depth, R, G, B).
DEPTH_ONLY = frozenset({"ggcnn", "ggcnn2"})
SPEC_KEYS = ("name", "kernels", "variant", "gate", "width_mult")
#: Keys a ``models.<key>`` config entry may set beside its spec: training settings of that model alone
#: (its input size, e.g. GG-CNN at 300 as its public code; its width target), overriding the training block's.
MODEL_SETTINGS = ("input_size", "width_target")


def kernels_label(kernels: Sequence[int] | None) -> str:
    """How the tables name a kernel combination: (3, 7) -> "3x3+7x7"; none -> ""."""
    return "+".join(f"{k}x{k}" for k in kernels) if kernels else ""


@dataclass(frozen=True)
class ModelSpec:
    """An architecture: name, GR-AttNet kernels / variant / gate (None for the others), width multiplier."""

    name: str
    kernels: tuple[int, ...] | None = None
    variant: str | None = None
    gate: str | None = None
    width_mult: float = 1.0

    def __post_init__(self) -> None:
        from grasprepro.models import check_width_mult, resolve_options

        kernels, variant, gate = resolve_options(self.name, self.kernels, self.variant, self.gate)
        check_width_mult(self.width_mult)
        if self.name == "grattnet":
            object.__setattr__(self, "kernels", tuple(int(k) for k in kernels))
            object.__setattr__(self, "variant", variant)
            object.__setattr__(self, "gate", gate)
        object.__setattr__(self, "width_mult", float(self.width_mult))

    # -- construction and serialisation --

    @classmethod
    def from_config(cls, entry: Mapping[str, Any], default_width_mult: float = 1.0, where: str = "models") -> "ModelSpec":
        """The spec of one ``models.<key>`` config entry; its own ``width_mult`` overrides the default
        (its MODEL_SETTINGS are training settings, not part of the architecture)."""
        if not isinstance(entry, Mapping) or "name" not in entry:
            raise GraspReproError(f"config: {where}: expected a mapping with a 'name'")
        unknown = sorted(set(entry) - set(SPEC_KEYS) - set(MODEL_SETTINGS))
        if unknown:
            raise GraspReproError(f"config: {where}: unknown key(s) {unknown}; a model has {list(SPEC_KEYS)} "
                                  f"and optionally {list(MODEL_SETTINGS)}")
        kernels = entry.get("kernels")
        try:
            return cls(str(entry["name"]), None if kernels is None else tuple(kernels), entry.get("variant"),
                       entry.get("gate"), float(entry.get("width_mult", default_width_mult)))
        except GraspReproError as error:
            raise GraspReproError(f"config: {where}: {error}") from None

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], where: str = "model spec") -> "ModelSpec":
        """Rebuild from :meth:`as_dict` output (a checkpoint's, a JSON file's); unknown keys are an error."""
        unknown = sorted(set(values) - set(SPEC_KEYS))
        if unknown or "name" not in values:
            raise GraspReproError(f"{where}: not a model spec (keys {sorted(values)}; expected {list(SPEC_KEYS)})")
        kernels = values.get("kernels")
        return cls(str(values["name"]), None if kernels is None else tuple(int(k) for k in kernels),
                   values.get("variant"), values.get("gate"), float(values.get("width_mult", 1.0)))

    @classmethod
    def from_json(cls, text: str, where: str = "--model-spec") -> "ModelSpec":
        try:
            values = json.loads(text)
        except json.JSONDecodeError as error:
            raise GraspReproError(f"{where}: not valid JSON ({error})") from None
        if not isinstance(values, dict):
            raise GraspReproError(f"{where}: expected a JSON object")
        return cls.from_dict(values, where)

    def as_dict(self) -> dict:
        values = asdict(self)
        values["kernels"] = list(self.kernels) if self.kernels is not None else None
        return values

    def to_json(self) -> str:
        return json.dumps(self.as_dict(), sort_keys=True, separators=(",", ":"))

    # -- what it is --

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

        options = {"kernels": self.kernels, "variant": self.variant, "gate": self.gate} if self.name == "grattnet" else {}
        return build_model(self.name, width_mult=self.width_mult, in_channels=1 if self.channels == "depth" else 4, **options)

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
