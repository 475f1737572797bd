"""The rectangle metric and the protocols it is judged under, as settings (the config's ``evaluation`` block).

:class:`MetricSettings` is parsed here once, from the config's block or a command's ``--metric-json``
(:meth:`MetricSettings.from_json`); :mod:`grasprepro.evaluate.evaluation` applies it. Importing this module imports
nothing beyond the standard library: the plan of a preset (:mod:`grasprepro.plan`) reads it while the workflow builds
its DAG.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Mapping

from grasprepro import GraspReproError, json_object
from grasprepro.evaluate.protocol import PROTOCOLS

#: The rectangle metric's keys of the ``evaluation`` block.
METRIC_KEYS = ("num_grasps", "iou_threshold", "max_angle_deg")
#: Keys of the config's ``evaluation`` block beyond the metric's: the headline protocol and those reported beside it.
PROTOCOL_KEYS = ("protocol", "also_protocols")


def check_protocol(protocol: str, where: str = "protocol") -> str:
    """`protocol` if it is one of :data:`PROTOCOLS`, else an error naming `where`."""
    if protocol not in PROTOCOLS:
        raise GraspReproError(f"{where}: unknown evaluation protocol {protocol!r}; choose one of {', '.join(PROTOCOLS)}")
    return protocol


@dataclass(frozen=True)
class MetricSettings:
    """How grasps are judged: top-k, IoU threshold and angle tolerance (the config's ``evaluation`` block)."""

    num_grasps: int = 1
    iou_threshold: float = 0.25
    max_angle_deg: float = 30.0
    protocol: str = "exact"
    also_protocols: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        check_protocol(self.protocol)
        object.__setattr__(self, "also_protocols", tuple(check_protocol(p) for p in self.also_protocols))
        if self.protocol in self.also_protocols or len(set(self.also_protocols)) != len(self.also_protocols):
            raise GraspReproError(f"also_protocols {list(self.also_protocols)} repeats a protocol (headline {self.protocol!r})")

    @classmethod
    def from_config(cls, block: Mapping[str, Any], where: str = "config: evaluation") -> "MetricSettings":
        """The metric of an ``evaluation`` block: the metric's keys (each required) and the protocol keys
        (``protocol`` required; ``also_protocols`` optional, none by default)."""
        required = (*METRIC_KEYS, "protocol")
        unknown = sorted(set(block) - set(METRIC_KEYS) - set(PROTOCOL_KEYS))
        missing = [k for k in required if k not in block]
        if unknown or missing:
            raise GraspReproError(f"{where}: expected keys {list(required)} and optionally also_protocols "
                                  f"(unknown {unknown}, missing {missing})")
        also = block.get("also_protocols", [])
        if not isinstance(also, (list, tuple)):
            raise GraspReproError(f"{where}: also_protocols must be a list of protocols, got {also!r}")
        try:
            return cls(int(block["num_grasps"]), float(block["iou_threshold"]), float(block["max_angle_deg"]),
                       str(block["protocol"]), tuple(str(p) for p in also))
        except GraspReproError as error:
            raise GraspReproError(f"{where}: {error}") from None

    @classmethod
    def from_json(cls, text: str, option: str = "--metric-json") -> "MetricSettings":
        """The metric of a command's JSON option (the workflow passes :meth:`as_dict`); an error names `option`."""
        return cls.from_config(json_object(text, option), option)

    @property
    def protocols(self) -> tuple[str, ...]:
        """The headline protocol first, then those reported beside it."""
        return (self.protocol, *self.also_protocols)

    def under(self, protocol: str) -> "MetricSettings":
        """The same metric judged under `protocol` alone."""
        return MetricSettings(self.num_grasps, self.iou_threshold, self.max_angle_deg, check_protocol(protocol))

    def as_dict(self) -> dict:
        values = asdict(self)
        values["also_protocols"] = list(self.also_protocols)
        return values

    def metric_dict(self) -> dict:
        """The rectangle metric alone (top-k, IoU threshold, angle), without the protocol."""
        return {k: getattr(self, k) for k in METRIC_KEYS}

    def describe(self) -> str:
        """E.g. "top-1 grasp, IoU > 0.25 with a ground-truth rectangle within 30 degrees"."""
        return (f"top-{self.num_grasps} grasp{'s' if self.num_grasps > 1 else ''}, IoU > {self.iou_threshold:g} with a "
                f"ground-truth rectangle whose angle is within {self.max_angle_deg:g} degrees")
