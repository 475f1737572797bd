"""The paper's claims as data: load and validate ``paper_tables/claims.yaml``.

Every claim states, as fields, the conditions it implies (:data:`CONDITIONS`: architecture,
width, input size, dataset, split mode, protocol, weights, device, runs, simulator), each with
its basis (stated by the paper, derived, assumed, or a reconstruction) and its reason; every
number is marked stated (its sentence is ``source``) or derived (with how). A result is judged
against a claim only when every condition the claim's check compares matches
(:mod:`grasprepro.report.comparability`).

Every error names the file, the claim id (or index) and the key at fault.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from grasprepro import GraspReproError
from grasprepro.data.splits import SPLIT_MODES
from grasprepro.evaluate.protocol import PROTOCOLS
from grasprepro.evaluate.summary import SCORINGS
from grasprepro.models.configs import GRATTNET_VARIANTS
from grasprepro.models.spec import ARCHITECTURES
from grasprepro.provenance import WEIGHTS_ORIGINS
from grasprepro.yamlfile import read_yaml

#: The checks of the released evidence (grasprepro.report.audit.released), with the facts each may be asked for (a
#: claim's `fact` key): an accuracy against the authors' training log of its kernels; a ranking of the kernel
#: combinations by a quantity; a protocol fact against the logs and the scripts; a dataset fact against the object list.
RELEASED_FACTS = {
    "log_accuracy": (),
    "log_ranking": ("accuracy", "mean squared error"),
    "log_protocol": ("folds", "runs", "images"),
    "object_list": ("images", "annotations", "objects"),
}
RELEASED_CHECKS = frozenset(RELEASED_FACTS)
CHECKS = frozenset({"params", "wilson", "halfwidth", "bound", "paired", "accuracy", "timing", "simulation"}) | RELEASED_CHECKS
DATA_FREE_CHECKS = frozenset({"params", "wilson", "halfwidth", "bound", "paired"})
#: Claims name models by the architecture names of grasprepro.models.spec ("-" for none: a fact of a dataset or protocol).
NO_MODEL = "-"
MODELS = frozenset(ARCHITECTURES) | {NO_MODEL}
DATASETS = frozenset({"cornell", "jacquard", "multi-cornell", "simulation", "-"})
#: What a timing claim measures: the whole Python pipeline, or the network's kernel (forward) time.
MEASURES = frozenset({"pipeline", "kernel"})
DEVICE_CLASSES = frozenset({"gpu", "cpu"})
UNITS = frozenset({"percent", "ms", "params", "count", "rank"})
#: GR-AttNet variants a claim may name (grasprepro.models.spec owns them).
VARIANTS = frozenset(GRATTNET_VARIANTS)
BOUNDS = frozenset({"lower", "upper"})

REQUIRED_KEYS = ("id", "table", "quantity", "model", "dataset", "claimed", "unit", "source", "checks", "number")
OPTIONAL_KEYS = (
    "interval", "resolution", "kernels", "variants", "trials", "objects", "refs", "factor", "bound", "tolerance",
    "measures", "device_class", "images", "conditions", "fact",
)
#: The conditions a claim can imply, in the order rows list them (one owner: claims.yaml and the comparability rule).
CONDITIONS = ("architecture", "variant", "kernels", "width", "input_size", "dataset", "dataset_images", "data_source",
              "split_mode", "folds", "train_share", "protocol", "iou_threshold", "angle_limit", "grasps_scored", "scoring",
              "weights", "device_class", "device_model", "runs", "simulator")
#: The rectangle metric's conditions and the key of the recorded metric (``MetricSettings.metric_dict``) each reads.
METRIC_CONDITIONS = {"iou_threshold": "iou_threshold", "angle_limit": "max_angle_deg", "grasps_scored": "num_grasps"}
#: Conditions a result meets with a value at least the claim's (the others: one of the claim's values).
AT_LEAST_CONDITIONS = ("dataset_images",)
#: Conditions whose value is a field of the claim itself: claims.yaml gives their basis and reason only.
CLAIM_FIELD_CONDITIONS = {"architecture": "model", "kernels": "kernels", "dataset": "dataset", "device_class": "device_class"}
#: Where a condition's value comes from: the paper states it, it is derived from what the paper states, it is an
#: assumption (the paper is silent), or it rests on a reconstruction (of code the paper's authors did not publish).
CONDITION_BASES = ("stated", "derived", "assumed", "reconstructed")
#: Conditions that apply to GR-AttNet claims only.
GRATTNET_CONDITIONS = ("variant", "kernels")
#: The conditions each data-backed check compares (a claim with the check must state each of them).
CHECK_CONDITIONS = {
    "accuracy": ("architecture", "variant", "kernels", "width", "input_size", "dataset", "dataset_images", "data_source",
                 "split_mode", "folds", "train_share", "protocol", *METRIC_CONDITIONS, "scoring", "weights", "runs"),
    "timing": ("architecture", "variant", "kernels", "width", "input_size", "dataset", "dataset_images", "data_source",
               "weights", "device_class", "device_model"),
    "simulation": ("architecture", "weights", "data_source", "simulator"),
    "params": ("architecture", "kernels", "width"),
    "paired": ("runs",),
}
DATA_SOURCES = ("real", "synthetic")
#: Whose simulator a success rate comes from: the paper's (not published) or the harness's PyBullet world.
SIMULATORS = ("paper", "harness")
ID_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_.\-]*$")


#: The dataset format each claim's dataset name stands for (what a measurement's images must be to compare).
CLAIM_FORMATS = {"cornell": "cornell", "jacquard": "jacquard", "multi-cornell": "multi"}


@dataclass(frozen=True)
class Condition:
    """One condition a claim implies: the accepted values (None: the paper does not state it), basis and reason."""

    name: str
    values: tuple | None
    basis: str
    reason: str

    @property
    def stated(self) -> bool:
        """False where the paper leaves the condition open (nothing to compare)."""
        return self.values is not None

    def shown(self) -> str:
        """The accepted values in words ("1.0", "image or object", "not stated")."""
        if self.values is None:
            return "not stated"
        if self.name in AT_LEAST_CONDITIONS:
            return f"at least {min(self.values):,}"
        return " or ".join(_value_text(v) for v in self.values)


def _value_text(value: Any) -> str:
    if isinstance(value, tuple):
        return "+".join(f"{k}x{k}" for k in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class ImageCount:
    """A number of images a paired check can rest on, with its basis (stated | derived | assumed) and reason."""

    count: int
    basis: str
    reason: str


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
    images: tuple[ImageCount, ...] = ()  # paired: the numbers of images the compared accuracies may rest on
    number: str = "stated"  # the claimed number (and interval): stated in `source`, or derived
    derivation: str | None = None  # how a derived number was obtained
    tolerance_reason: str | None = None  # why the timing tolerance is what it is
    conditions: tuple[Condition, ...] = ()
    fact: str | None = None  # released checks: what the evidence is read for (a value of RELEASED_FACTS[check])

    @property
    def device_basis(self) -> str | None:
        """Timing: why the claim implies its device class (the reason of its device_class condition)."""
        found = self.condition("device_class")
        return found.reason if found else None

    def condition(self, name: str) -> Condition | None:
        """The claim's condition `name` (None when the claim implies none)."""
        return next((c for c in self.conditions if c.name == name), None)

    def compared(self, check: str) -> tuple[Condition, ...]:
        """The conditions `check` compares, in :data:`CONDITIONS` order."""
        return tuple(c for c in self.conditions if c.name in applicable_conditions(check, self.model))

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


def applicable_conditions(check: str, model: str) -> tuple[str, ...]:
    """The conditions a `check` compares for a claim about `model` (variant and kernels: GR-AttNet only)."""
    names = CHECK_CONDITIONS.get(check, ())
    return tuple(n for n in names if model == "grattnet" or n not in GRATTNET_CONDITIONS)


def _condition_value(name: str, value: Any, where: _Where) -> Any:
    """One accepted value of a condition, checked against its vocabulary or type."""
    key = f"conditions.{name}"
    vocabularies = {"variant": VARIANTS, "dataset": DATASETS, "data_source": DATA_SOURCES, "split_mode": SPLIT_MODES,
                    "protocol": PROTOCOLS, "weights": WEIGHTS_ORIGINS, "simulator": SIMULATORS, "scoring": tuple(SCORINGS)}
    if name in vocabularies:
        if value not in vocabularies[name]:
            raise where.error(key, f"expected one of {list(vocabularies[name])}, got {value!r}")
        return value
    if name == "width":
        number = _number(value, where, key)
        if number <= 0:
            raise where.error(key, f"must be positive, got {value!r}")
        return number
    if name in ("input_size", "runs", "dataset_images", "folds", "grasps_scored"):
        return _positive_int(value, where, key)
    if name in ("train_share", "iou_threshold"):
        number = _number(value, where, key)
        if not 0.0 < number < 1.0:
            raise where.error(key, f"expected a fraction between 0 and 1, got {value!r}")
        return number
    if name == "angle_limit":
        number = _number(value, where, key)
        if not 0.0 < number <= 90.0:
            raise where.error(key, f"expected degrees in (0, 90], got {value!r}")
        return number
    return _text(value, where, key)  # architecture, device_model


def _conditions(entry: Any, claim_fields: dict, where: _Where) -> tuple[Condition, ...]:
    """The `conditions` mapping: name -> {value, basis, reason}; the claim's own fields give the value of
    architecture, kernels, dataset and device_class (claims.yaml gives only their basis and reason)."""
    if not isinstance(entry, dict):
        raise where.error("conditions", f"expected a mapping of condition -> {{value, basis, reason}}, got {entry!r}")
    unknown = sorted(set(entry) - set(CONDITIONS))
    if unknown:
        raise where.error(f"conditions.{unknown[0]}", f"unknown condition; allowed: {list(CONDITIONS)}")
    found = []
    for name in CONDITIONS:
        if name not in entry:
            continue
        spec, key = entry[name], f"conditions.{name}"
        if not isinstance(spec, dict) or not {"basis", "reason"} <= set(spec) or set(spec) - {"value", "basis", "reason"}:
            raise where.error(key, f"expected a mapping with 'basis', 'reason' and (except for {sorted(CLAIM_FIELD_CONDITIONS)}) "
                                   f"'value', got {spec!r}")
        if spec["basis"] not in CONDITION_BASES:
            raise where.error(key, f"basis must be one of {list(CONDITION_BASES)}, got {spec['basis']!r}")
        if name in CLAIM_FIELD_CONDITIONS:
            if "value" in spec:
                raise where.error(key, f"the value is the claim's '{CLAIM_FIELD_CONDITIONS[name]}': give basis and reason only")
            own = claim_fields[CLAIM_FIELD_CONDITIONS[name]]
            values = None if own in (None, (), "-") else (own,)
        else:
            if "value" not in spec:
                raise where.error(key, "missing 'value' (null where the paper does not state it)")
            raw = spec["value"]
            values = None if raw is None else tuple(_condition_value(name, v, where) for v in (raw if isinstance(raw, list) else [raw]))
            if values == ():
                raise where.error(key, "an empty list accepts nothing; use null where the paper does not state it")
        found.append(Condition(name, values, spec["basis"], _text(spec["reason"], where, key)))
    return tuple(found)


def _images(value: Any, where: _Where) -> tuple[ImageCount, ...]:
    """A paired claim's image counts: a list of {count, basis, reason}."""
    if not isinstance(value, list) or not value:
        raise where.error("images", f"expected a non-empty list of {{count, basis, reason}}, got {value!r}")
    counts = []
    for item in value:
        if not isinstance(item, dict) or set(item) != {"count", "basis", "reason"}:
            raise where.error("images", f"expected {{count, basis, reason}}, got {item!r}")
        if item["basis"] not in ("stated", "derived", "assumed"):
            raise where.error("images", f"basis must be stated, derived or assumed, got {item['basis']!r}")
        counts.append(ImageCount(_positive_int(item["count"], where, "images"), item["basis"],
                                 _text(item["reason"], where, "images")))
    return tuple(counts)


def _number_basis(entry: dict, where: _Where) -> tuple[str, str | None]:
    """`number`: 'stated' (the number is printed in `source`) or {derived: how it was derived}."""
    value = entry["number"]
    if value == "stated":
        return "stated", None
    if isinstance(value, dict) and set(value) == {"derived"}:
        return "derived", _text(value["derived"], where, "number")
    raise where.error("number", f"expected 'stated' or {{derived: <how>}}, got {value!r}")


def _tolerance(value: Any, where: _Where) -> tuple[float, str]:
    """`tolerance`: {value: relative tolerance, reason: why}."""
    if not isinstance(value, dict) or set(value) != {"value", "reason"}:
        raise where.error("tolerance", f"expected {{value, reason}}, got {value!r}")
    number = _number(value["value"], where, "tolerance")
    if number < 0:
        raise where.error("tolerance", f"must not be negative, got {number}")
    return number, _text(value["reason"], where, "tolerance")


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
    tolerance, tolerance_reason = _tolerance(entry["tolerance"], where) if "tolerance" in entry else (None, None)
    number, derivation = _number_basis(entry, where)
    bound = entry.get("bound")
    if bound is not None and bound not in BOUNDS:
        raise where.error("bound", f"expected one of {sorted(BOUNDS)}, got {bound!r}")
    model = _text(entry["model"], where, "model")
    if model not in MODELS:
        raise where.error("model", f"expected an architecture name or '-', one of {sorted(MODELS)}, got {model!r}")
    dataset = _text(entry["dataset"], where, "dataset")
    if dataset not in DATASETS:
        raise where.error("dataset", f"expected one of {sorted(DATASETS)}, got {dataset!r}")
    measures = entry.get("measures")
    if measures is not None and measures not in MEASURES:
        raise where.error("measures", f"expected one of {sorted(MEASURES)}, got {measures!r}")
    device_class = entry.get("device_class")
    if device_class is not None and device_class not in DEVICE_CLASSES:
        raise where.error("device_class", f"expected one of {sorted(DEVICE_CLASSES)}, got {device_class!r}")
    kernels = _kernels(entry["kernels"], where) if "kernels" in entry else ()
    fields = {"model": model, "kernels": tuple(sorted(kernels)) or None, "dataset": dataset, "device_class": device_class}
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
        kernels=kernels,
        variants=_string_list(entry["variants"], where, "variants", VARIANTS) if "variants" in entry else (),
        trials=_positive_int(entry["trials"], where, "trials") if "trials" in entry else None,
        objects=_positive_int(entry["objects"], where, "objects") if "objects" in entry else None,
        refs=_string_list(entry["refs"], where, "refs") if "refs" in entry else (),
        factor=_positive_int(entry["factor"], where, "factor") if "factor" in entry else None,
        bound=bound,
        tolerance=tolerance,
        measures=measures,
        device_class=device_class,
        images=_images(entry["images"], where) if "images" in entry else (),
        number=number,
        derivation=derivation,
        tolerance_reason=tolerance_reason,
        conditions=_conditions(entry["conditions"], fields, where) if "conditions" in entry else (),
        fact=_text(entry["fact"], where, "fact") if "fact" in entry else None,
    )
    _check_requirements(claim, where)
    _check_conditions(claim, where)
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
            _require(claim, where, check, ("measures", "device_class"))
            if claim.bound is None:
                _require(claim, where, check, ("claimed", "tolerance"))
        elif check == "paired":
            _require(claim, where, check, ("refs", "images"))
            if len(claim.refs) != 2:
                raise where.error("refs", "check 'paired' compares exactly two accuracy claims")
        elif check in ("accuracy", "simulation"):
            if claim.bound is None and claim.claimed is None and claim.interval is None:
                raise where.error("claimed", f"check '{check}' needs a claimed value or interval")
        elif check in RELEASED_CHECKS:
            _check_released(claim, where, check)
    released = [c for c in claim.checks if c in RELEASED_CHECKS and RELEASED_FACTS[c]]
    if claim.fact is not None and not released:
        raise where.error("fact", "only a claim with a released check that reads a fact "
                                  f"({', '.join(c for c, f in RELEASED_FACTS.items() if f)}) names one")


def _check_released(claim: Claim, where: _Where, check: str) -> None:
    """A released check's needs: a claimed number; an accuracy its kernels and percent; a ranking its kernels, a rank
    and what it ranks by; a protocol or dataset fact its `fact`."""
    _require(claim, where, check, ("claimed",))
    facts = RELEASED_FACTS[check]
    if check in ("log_accuracy", "log_ranking"):
        _require(claim, where, check, ("kernels",))
    if check == "log_accuracy" and claim.unit != "percent":
        raise where.error("unit", "check 'log_accuracy' needs unit 'percent'")
    if check == "log_ranking" and claim.unit != "rank":
        raise where.error("unit", "check 'log_ranking' needs unit 'rank' (1: the highest, or for an error the lowest)")
    if facts and claim.fact not in facts:
        raise where.error("fact", f"check '{check}' needs one of {list(facts)}, got {claim.fact!r}")


def _check_conditions(claim: Claim, where: _Where) -> None:
    """Every condition a data-backed check compares must be stated (a null value says the paper leaves it open)."""
    stated = {c.name for c in claim.conditions}
    for check in claim.checks:
        for name in applicable_conditions(check, claim.model):
            if name not in stated:
                raise where.error(f"conditions.{name}", f"needed by check '{check}' (null value where the paper does not state it)")
    if claim.model != "grattnet":
        extra = [c.name for c in claim.conditions if c.name in GRATTNET_CONDITIONS]
        if extra:
            raise where.error(f"conditions.{extra[0]}", f"applies to GR-AttNet claims only, this claim is about {claim.model}")


def load_claims(path: str | Path) -> list[Claim]:
    """Read and validate a claims file; ids must be unique and every `refs` entry must exist."""
    path = Path(path)
    document = read_yaml(path, "claims file")
    if not isinstance(document, dict) or not isinstance(document.get("claims"), list) or not document["claims"]:
        raise GraspReproError(f"{path}: key 'claims': expected a non-empty list of claims")
    unknown = sorted(set(document) - {"claims", "shared"})
    if unknown:
        raise GraspReproError(f"{path}: key {unknown[0]!r}: unknown top-level key (a claims file has 'claims' and 'shared')")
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
