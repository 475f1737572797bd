"""The preset's key trace: a record of every key of the config that the plan read.

The plan (:meth:`grasprepro.plan.plan.Plan.from_config`) reads the config only through a :class:`ConfigReader`:
``get(*path)`` returns one value (a scalar, or a block a command parses strictly as a whole) and records its path
and every leaf beneath it. With the environment variable ``GRASPREPRO_CONFIG_TRACE`` set to a file, the reader
writes the paths read when the process (Snakemake) exits, and a test compares them with every leaf of each preset:
a key that the plan hands to no job is an error, not a silently ignored setting.
"""

from __future__ import annotations

import atexit
import json
import os
from pathlib import Path
from typing import Any, Iterator, Mapping

from grasprepro import GraspReproError

TRACE_ENV = "GRASPREPRO_CONFIG_TRACE"
#: The config schema the Snakefile validates every preset with, where the workflow starts.
SCHEMA = Path(__file__).resolve().parents[3] / "workflow" / "schemas" / "config.schema.yaml"
Path_ = tuple[str, ...]


def leaf_paths(value: Any, prefix: Path_ = ()) -> Iterator[Path_]:
    """Every leaf of a config: mapping keys and list indices (a list of scalars is one leaf)."""
    if isinstance(value, Mapping):
        if not value:
            yield prefix
        for key, item in value.items():
            yield from leaf_paths(item, prefix + (str(key),))
    elif isinstance(value, list) and any(isinstance(v, (Mapping, list)) for v in value):
        for i, item in enumerate(value):
            yield from leaf_paths(item, prefix + (str(i),))
    else:
        yield prefix


def dotted(path: Path_) -> str:
    return ".".join(path)


class ConfigReader:
    """Read access to the workflow config that remembers which paths were read (see the module docstring)."""

    def __init__(self, config: Mapping[str, Any]) -> None:
        self.config = config
        self.read: set[Path_] = set()
        trace = os.environ.get(TRACE_ENV)
        if trace:
            atexit.register(self.write_trace, trace)

    def _walk(self, path: tuple) -> Any:
        value: Any = self.config
        for i, key in enumerate(path):
            try:
                value = value[key]
            except (KeyError, IndexError, TypeError):
                raise GraspReproError(f"config: key {dotted(tuple(map(str, path[: i + 1])))} missing") from None
        return value

    def has(self, *path) -> bool:
        try:
            self._walk(path)
        except GraspReproError:
            return False
        return True

    def get(self, *path, default: Any = ...) -> Any:
        """One value (a scalar, or a structure used as a whole); records its path and everything beneath."""
        if default is not ... and not self.has(*path):
            self.read.add(tuple(map(str, path)))
            return default
        value = self._walk(path)
        for leaf in leaf_paths(value, tuple(map(str, path))):
            self.read.add(leaf)
        return value

    def keys(self, *path) -> list[str]:
        """The keys of a mapping (reading the keys records nothing: each value must be read)."""
        value = self._walk(path)
        if not isinstance(value, Mapping):
            raise GraspReproError(f"config: {dotted(tuple(map(str, path)))} is not a mapping")
        return list(value)

    def length(self, *path) -> int:
        value = self._walk(path)
        if not isinstance(value, list):
            raise GraspReproError(f"config: {dotted(tuple(map(str, path)))} is not a list")
        return len(value)

    def unread(self) -> list[str]:
        """Leaves of the config not read (nor beneath a block that was read)."""
        return sorted(dotted(p) for p in leaf_paths(self.config) if not self._covered(p))

    def _covered(self, path: Path_) -> bool:
        return any(path[: len(r)] == r for r in self.read)

    def write_trace(self, target: str) -> None:
        with open(target, "w") as handle:
            json.dump({"read": sorted(dotted(p) for p in self.read), "unread": self.unread()}, handle, indent=1)


def validate_preset(config: Mapping[str, Any], where: str) -> None:
    """Check a preset read outside the workflow against the workflow's config schema (the one check of its keys);
    the error names the file and the key."""
    import jsonschema

    from grasprepro.yamlfile import read_yaml

    try:
        jsonschema.validate(config, read_yaml(SCHEMA, "config schema"))
    except jsonschema.ValidationError as error:
        key = ".".join(map(str, error.absolute_path)) or "(top level)"
        raise GraspReproError(f"{where}: {key}: {error.message}") from None
