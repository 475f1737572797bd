"""The paper's claims as data: load and validate ``paper_tables/claims.yaml``.

Every error names the file, the claim id (or index) and the key at fault.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from grasprepro import GraspReproError
from grasprepro.yamlfile import read_yaml

CHECKS = frozenset({"params", "wilson", "halfwidth", "bound", "paired", "accuracy", "timing", "simulation"})
DATA_FREE_CHECKS = frozenset({"params", "wilson", "halfwidth", "bound", "paired"})
#: Claims name models by the architecture names of grasprepro.models.spec ("-" for none).
MODELS = frozenset({"grattnet", "grcnn", "ggcnn"})
DATASETS = frozenset({"cornell", "jacquard", "multi-cornell", "simulation", "-"})
#: What a timing claim measures: the whole Python pipeline, or the network's kernel (forward) time.
MEASURES = frozenset({"pipeline", "kernel"})
DEVICE_CLASSES = frozenset({"gpu", "cpu"})
UNITS = frozenset({"percent", "ms", "params", "count"})
VARIANTS = frozenset({"paper", "released"})
BOUNDS = frozenset({"lower", "upper"})

REQUIRED_KEYS = ("id", "table", "quantity", "model", "dataset", "claimed", "unit", "source", "checks")
OPTIONAL_KEYS = (
    "interval", "resolution", "kernels", "variants", "trials", "objects", "refs", "factor", "bound", "tolerance",
    "measures", "device_class", "device_basis", "images", "images_basis",
)
ID_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_.\-]*$")


#: The dataset format each claim's dataset name stands for (what a measurement's images must be to compare).
CLAIM_FORMATS = {"cornell": "cornell", "jacquard": "jacquard", "multi-cornell": "multi"}


@dataclass(frozen=True)
class Claim:
    """One number the paper claims, with what is needed to check it."""

    id: str
    table: str
    quantity: str
    model: str
    dataset: str
    claimed: float | None
    unit: str
    source: str
    checks: tuple[str, ...]
    interval: tuple[float, float] | None = None
    resolution: float | None = None
    kernels: tuple[int, ...] = ()
    variants: tuple[str, ...] = ()
    trials: int | None = None
    objects: int | None = None
    refs: tuple[str, ...] = ()
    factor: int | None = None
    bound: str | None = None
    tolerance: float | None = None
    measures: str | None = None  # timing: pipeline | kernel
    device_class: str | None = None  # timing: the device the claim implies (gpu | cpu)
    device_basis: str | None = None  # timing: why that device class
    images: int | None = None  # paired: the number of images the compared accuracies rest on
    images_basis: str | None = None  # paired: where that number comes from (stated or assumed)

    @property
    def decimals(self) -> int:
        """Decimal places the claim is printed to (from `resolution`; 0.1 -> 1, 1 -> 0)."""
        if self.resolution is None:
            raise GraspReproError(f"claim {self.id}: key 'resolution' is needed for this check")
        return max(0, -int(math.floor(math.log10(self.resolution) + 1e-9)))


class _Where:
    """Formats error messages that name the file, claim and key."""

    def __init__(self, path: Path, label: str) -> None:
        self.path, self.label = path, label

    def error(self, key: str, problem: str) -> GraspReproError:
        return GraspReproError(f"{self.path}: claim {self.label}: key '{key}': {problem}")


def _number(value: Any, where: _Where, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise where.error(key, f"expected a finite number, got {value!r}")
    return float(value)


def _positive_int(value: Any, where: _Where, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise where.error(key, f"expected a positive integer, got {value!r}")
    return value


def _text(value: Any, where: _Where, key: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise where.error(key, f"expected a non-empty string, got {value!r}")
    return value


def _string_list(value: Any, where: _Where, key: str, allowed: Iterable[str] | None = None) -> tuple[str, ...]:
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise where.error(key, f"expected a non-empty list of strings, got {value!r}")
    if allowed is not None:
        allowed = frozenset(allowed)
        unknown = [v for v in value if v not in allowed]
        if unknown:
            raise where.error(key, f"unknown value(s) {unknown}; allowed: {sorted(allowed)}")
    if len(set(value)) != len(value):
        raise where.error(key, f"repeated values in {value!r}")
    return tuple(value)


def _interval(value: Any, where: _Where) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise where.error("interval", f"expected [lo, hi], got {value!r}")
    lo, hi = (_number(v, where, "interval") for v in value)
    if lo > hi:
        raise where.error("interval", f"lower end {lo} is above upper end {hi}")
    return lo, hi


def _kernels(value: Any, where: _Where) -> tuple[int, ...]:
    if not isinstance(value, list) or not value:
        raise where.error("kernels", f"expected a non-empty list of odd kernel sizes, got {value!r}")
    sizes = tuple(_positive_int(v, where, "kernels") for v in value)
    if any(k % 2 == 0 for k in sizes):
        raise where.error("kernels", f"kernel sizes must be odd, got {list(sizes)}")
    return sizes


def _claim_from_mapping(entry: Any, index: int, path: Path) -> Claim:
    """Validate one YAML mapping and build its Claim."""
    where = _Where(path, f"#{index + 1}")
    if not isinstance(entry, dict):
        raise where.error("-", f"expected a mapping, got {type(entry).__name__}")
    if isinstance(entry.get("id"), str):
        where = _Where(path, entry["id"])
    for key in REQUIRED_KEYS:
        if key not in entry:
            raise where.error(key, "missing")
    unknown = sorted(set(entry) - set(REQUIRED_KEYS) - set(OPTIONAL_KEYS))
    if unknown:
        raise where.error(unknown[0], f"unknown key; allowed: {list(REQUIRED_KEYS + OPTIONAL_KEYS)}")
    claim_id = _text(entry["id"], where, "id")
    if not ID_PATTERN.match(claim_id):
        raise where.error("id", f"{claim_id!r} must be lower case letters, digits, '.', '-' or '_'")
    unit = _text(entry["unit"], where, "unit")
    if unit not in UNITS:
        raise where.error("unit", f"unknown unit {unit!r}; allowed: {sorted(UNITS)}")
    interval = _interval(entry["interval"], where) if "interval" in entry else None
    claimed = None if entry["claimed"] is None else _number(entry["claimed"], where, "claimed")
    if claimed is None and interval is None:
        raise where.error("claimed", "null is allowed only when an 'interval' is given")
    resolution = _number(entry["resolution"], where, "resolution") if "resolution" in entry else None
    if resolution is not None and resolution <= 0:
        raise where.error("resolution", f"must be positive, got {resolution}")
    tolerance = _number(entry["tolerance"], where, "tolerance") if "tolerance" in entry else None
    if tolerance is not None and tolerance < 0:
        raise where.error("tolerance", f"must not be negative, got {tolerance}")
    bound = entry.get("bound")
    if bound is not None and bound not in BOUNDS:
        raise where.error("bound", f"expected one of {sorted(BOUNDS)}, got {bound!r}")
    model = _text(entry["model"], where, "model")
    if model not in MODELS:
        raise where.error("model", f"expected an architecture name, one of {sorted(MODELS)}, got {model!r}")
    dataset = _text(entry["dataset"], where, "dataset")
    if dataset not in DATASETS:
        raise where.error("dataset", f"expected one of {sorted(DATASETS)}, got {dataset!r}")
    measures = entry.get("measures")
    if measures is not None and measures not in MEASURES:
        raise where.error("measures", f"expected one of {sorted(MEASURES)}, got {measures!r}")
    device_class = entry.get("device_class")
    if device_class is not None and device_class not in DEVICE_CLASSES:
        raise where.error("device_class", f"expected one of {sorted(DEVICE_CLASSES)}, got {device_class!r}")
    claim = Claim(
        id=claim_id,
        table=_text(entry["table"], where, "table"),
        quantity=_text(entry["quantity"], where, "quantity"),
        model=model,
        dataset=dataset,
        claimed=claimed,
        unit=unit,
        source=_text(entry["source"], where, "source"),
        checks=_string_list(entry["checks"], where, "checks", CHECKS),
        interval=interval,
        resolution=resolution,
        kernels=_kernels(entry["kernels"], where) if "kernels" in entry else (),
        variants=_string_list(entry["variants"], where, "variants", VARIANTS) if "variants" in entry else (),
        trials=_positive_int(entry["trials"], where, "trials") if "trials" in entry else None,
        objects=_positive_int(entry["objects"], where, "objects") if "objects" in entry else None,
        refs=_string_list(entry["refs"], where, "refs") if "refs" in entry else (),
        factor=_positive_int(entry["factor"], where, "factor") if "factor" in entry else None,
        bound=bound,
        tolerance=tolerance,
        measures=measures,
        device_class=device_class,
        device_basis=_text(entry["device_basis"], where, "device_basis") if "device_basis" in entry else None,
        images=_positive_int(entry["images"], where, "images") if "images" in entry else None,
        images_basis=_text(entry["images_basis"], where, "images_basis") if "images_basis" in entry else None,
    )
    _check_requirements(claim, where)
    return claim


def _require(claim: Claim, where: _Where, check: str, keys: Iterable[str]) -> None:
    for key in keys:
        value = getattr(claim, key)
        if value is None or value == ():
            raise where.error(key, f"needed by check '{check}'")


def _check_requirements(claim: Claim, where: _Where) -> None:
    """Each check needs certain keys; say which one is missing."""
    for check in claim.checks:
        if check == "params":
            _require(claim, where, check, ("claimed", "resolution", "variants"))
            if claim.unit != "params":
                raise where.error("unit", "check 'params' needs unit 'params'")
        elif check == "wilson":
            _require(claim, where, check, ("interval", "resolution", "trials"))
            if claim.unit != "percent":
                raise where.error("unit", "check 'wilson' needs unit 'percent'")
        elif check == "halfwidth":
            _require(claim, where, check, ("claimed", "resolution", "refs", "factor"))
        elif check == "bound":
            _require(claim, where, check, ("claimed", "bound", "refs"))
        elif check == "timing":
            if claim.unit != "ms":
                raise where.error("unit", "check 'timing' needs unit 'ms'")
            _require(claim, where, check, ("measures", "device_class", "device_basis"))
            if claim.bound is None:
                _require(claim, where, check, ("claimed", "tolerance"))
        elif check == "paired":
            _require(claim, where, check, ("refs", "images", "images_basis"))
            if len(claim.refs) != 2:
                raise where.error("refs", "check 'paired' compares exactly two accuracy claims")
        elif check in ("accuracy", "simulation"):
            if claim.bound is None and claim.claimed is None and claim.interval is None:
                raise where.error("claimed", f"check '{check}' needs a claimed value or interval")


def load_claims(path: str | Path) -> list[Claim]:
    """Read and validate a claims file; ids must be unique and every `refs` entry must exist."""
    path = Path(path)
    document = read_yaml(path, "claims file")
    if not isinstance(document, dict) or not isinstance(document.get("claims"), list) or not document["claims"]:
        raise GraspReproError(f"{path}: key 'claims': expected a non-empty list of claims")
    claims = [_claim_from_mapping(entry, i, path) for i, entry in enumerate(document["claims"])]
    seen: set[str] = set()
    for claim in claims:
        if claim.id in seen:
            raise GraspReproError(f"{path}: claim {claim.id}: key 'id': duplicate id")
        seen.add(claim.id)
    for claim in claims:
        for ref in claim.refs:
            if ref not in seen:
                raise GraspReproError(f"{path}: claim {claim.id}: key 'refs': unknown claim id {ref!r}")
            if ref == claim.id:
                raise GraspReproError(f"{path}: claim {claim.id}: key 'refs': a claim cannot refer to itself")
    return claims


def normalise_whitespace(text: str) -> str:
    """Collapse every run of whitespace to one space."""
    return " ".join(text.split())


def claims_missing_from_text(claims: Iterable[Claim], paper_text: str) -> list[str]:
    """Ids of the claims whose `source` sentence does not occur in the paper text (whitespace normalised)."""
    haystack = normalise_whitespace(paper_text)
    return [c.id for c in claims if normalise_whitespace(c.source) not in haystack]
