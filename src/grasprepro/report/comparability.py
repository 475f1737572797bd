"""One comparability rule for every data-backed check: a verdict only when every condition of the claim matches.

A claim states its conditions (:class:`grasprepro.paper.claims.Condition`: accepted values, basis,
reason). A result states what it was measured under, as fields read from its files
(:func:`accuracy_measured`, :func:`timing_measured`, :func:`simulation_measured`). :func:`mismatches`
compares the two condition by condition and returns every difference, as a field (the condition's
name) and in words; a condition the result does not record is a difference too ("protocol not
recorded"). Timing also compares the FLOPs of the measured network at the measured size with those
of the claim's network at the claim's size, and refuses a timing whose own figures are marked
invalid. :func:`rests_on` says which of the compared conditions are assumptions, reconstructions, or
left open by the paper, so that a verdict can carry them ("consistent (reconstructed architecture)").
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, Mapping

from grasprepro.models.spec import ModelSpec
from grasprepro.paper.claims import AT_LEAST_CONDITIONS, CLAIM_FORMATS, METRIC_CONDITIONS, Claim, Condition

#: Conditions of real-valued settings: a result matches a value equal to within rounding.
FRACTIONAL_CONDITIONS = ("width", "train_share", "iou_threshold", "angle_limit")
#: A condition in words, as rows name it.
CONDITION_WORDS = {
    "architecture": "architecture", "variant": "variant", "kernels": "kernels", "width": "width",
    "input_size": "input size", "dataset": "dataset", "dataset_images": "dataset size", "data_source": "data source", "split_mode": "split mode",
    "folds": "folds", "train_share": "train share", "iou_threshold": "IoU threshold", "angle_limit": "angle limit",
    "grasps_scored": "grasps scored", "scoring": "scoring", "protocol": "protocol", "weights": "weights", "device_class": "device class", "device_model": "device model",
    "runs": "runs", "simulator": "simulator", "gflop": "FLOPs", "timing_valid": "invalid timing",
    "rehearsal": "rehearsal",
}
#: The condition a rehearsal (``grasprepro rehearsal``) fails whatever it measured, and its words.
REHEARSAL = "rehearsal"
REHEARSAL_WORDS = ("rehearsal: the preset's DAG run on synthetic stand-ins of its datasets at minimal budgets "
                   "(grasprepro rehearsal); it shows the protocol runs end to end, it is never a reproduction of the "
                   "paper's number")
#: Extra comparisons that are not conditions of claims.yaml: timing's FLOPs and its own validity flag.
GFLOP, TIMING_VALID = "gflop", "timing_valid"
#: Relative difference of FLOPs that counts as another network: the same counter on the same network at the same
#: size gives the same count, so anything beyond rounding is a different network or size.
GFLOP_RELATIVE_TOLERANCE = 0.01
HARNESS_SIMULATOR = "harness"
NO_TRAINING_DATA = "none (no training data)"
SIMULATOR_WORDS = ("a different simulator: the harness's PyBullet world (its own gripper, objects and failure rules), "
                   "not the paper's, which is not published; comparable only on the paper's simulator, or on one shown "
                   "to reproduce its scene, gripper, objects and failure rules")


@dataclass(frozen=True)
class Mismatch:
    """One condition on which a result differs from the claim: its name, both values, and the sentence rows show."""

    condition: str
    claimed: str
    measured: str
    words: str


def _shown(value: Any) -> str:
    if isinstance(value, tuple):
        return "+".join(f"{k}x{k}" for k in value)
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _accepts(condition: Condition, value: Any) -> bool:
    if condition.name == "kernels":
        return value is not None and tuple(sorted(value)) in condition.values
    if condition.name in FRACTIONAL_CONDITIONS:
        return value is not None and any(math.isclose(float(value), v, rel_tol=1e-9) for v in condition.values)
    if condition.name == "dataset":
        return value in {CLAIM_FORMATS.get(v, v) for v in condition.values}
    if condition.name in AT_LEAST_CONDITIONS:
        return value >= min(condition.values)
    return value in condition.values


def _words(condition: Condition, measured: Any, detail: str) -> str:
    name = CONDITION_WORDS[condition.name]
    if condition.name == "simulator":
        return SIMULATOR_WORDS
    if measured is None:
        return f"{name} not recorded (the claim: {condition.shown()})"
    wanted = condition.shown()
    if condition.name == "data_source" and measured == "synthetic":
        return ("data source: synthetic (it shows the pipeline runs; it is never a reproduction of the paper's number), "
                f"the claim: {wanted}")
    if condition.name == "dataset":
        wanted = " or ".join(f"{CLAIM_FORMATS.get(v, v)}-format" for v in condition.values)
        return f"dataset: images of a {measured}-format dataset, the claim is about {wanted} images"
    if condition.name == "dataset_images":
        return f"dataset size: {measured:,} images, the claim's dataset has {wanted} ({condition.reason})"
    shown = _shown(measured) + (f" ({detail})" if detail else "")
    return f"{name}: {shown}, the claim: {wanted} ({condition.basis}: {condition.reason})" \
        if condition.name in ("device_class", "runs") else f"{name}: {shown}, the claim: {wanted}"


def rehearsal_label(data: str) -> str:
    """A row's data label in a rehearsal: 'rehearsal (synthetic)' (blank stays blank: a row no data fed)."""
    return f"{REHEARSAL} ({data})" if data else ""


def mismatches(claim: Claim, check: str, measured: Mapping[str, Any]) -> list[Mismatch]:
    """Every condition of `check` on which `measured` differs from the claim (stated conditions only).

    `measured` maps condition names to the result's value (None or absent: not recorded), plus
    optional ``<name>_detail`` strings shown beside a value (the device's name).
    """
    found = []
    for condition in claim.compared(check):
        if not condition.stated:
            continue
        value = measured.get(condition.name)
        if value is not None and _accepts(condition, value):
            continue
        found.append(Mismatch(condition.name, condition.shown(), "not recorded" if value is None else _shown(value),
                              _words(condition, value, measured.get(f"{condition.name}_detail", ""))))
    return found


def rests_on(claim: Claim, check: str) -> tuple[str, ...]:
    """What a verdict on `check` rests on beyond the paper's statements: reconstructions, assumptions, open conditions."""
    reconstructed, assumed, unstated = [], [], []
    for condition in claim.compared(check):
        words = CONDITION_WORDS[condition.name]
        if not condition.stated:
            unstated.append(words)
        elif condition.basis == "reconstructed":
            reconstructed.append(words)
        elif condition.basis == "assumed":
            assumed.append(words)
    out = []
    if reconstructed:
        out.append("reconstructed architecture" if "architecture" in reconstructed else
                   "reconstructed " + ", ".join(reconstructed))
    if assumed:
        out.append("assumed " + ", ".join(assumed))
    if unstated:
        out.append("unstated " + ", ".join(unstated))
    return tuple(out)


# --------------------------------------------------------------------------- what a result was measured under


def _spec_fields(spec: ModelSpec | None) -> dict:
    if spec is None:
        return {}
    return {"architecture": spec.name, "variant": spec.variant, "kernels": spec.kernels, "width": spec.width_mult}


def _spec(model_spec: str) -> ModelSpec | None:
    return ModelSpec.from_dict(json.loads(model_spec)) if model_spec else None


def _text_or_none(value: Any) -> Any:
    """A CSV cell as a value: blank and NaN read as not recorded."""
    if value is None or (isinstance(value, float) and math.isnan(value)) or value == "":
        return None
    return value


def _metric_fields(metric: Any) -> dict:
    """The rectangle metric's conditions from a group's recorded metric (JSON of ``MetricSettings.metric_dict``)."""
    recorded = json.loads(metric) if isinstance(metric, str) and metric else {}
    return {name: recorded.get(key) for name, key in METRIC_CONDITIONS.items()}


def accuracy_measured(group: Mapping[str, Any], scoring: str) -> dict:
    """The conditions one accuracy group (a row of :attr:`LoadedResults.protocols`) was measured under, scored as
    `scoring` (a key of ``SCORINGS``: which checkpoint on which part)."""
    return {
        **_metric_fields(group.get("metric")),
        "folds": _text_or_none(group.get("split_folds")),
        "train_share": _text_or_none(group.get("split_train_share")),
        "scoring": scoring,
        **_spec_fields(_spec(group.get("model_spec", ""))),
        "input_size": _text_or_none(group.get("input_size")),
        "dataset": group["eval_format"],
        "dataset_images": _text_or_none(group.get("eval_images")),
        "data_source": "synthetic" if group["synthetic"] else "real",
        "split_mode": _text_or_none(group.get("split_mode")),
        "protocol": _text_or_none(group.get("protocol")),
        "weights": _text_or_none(group.get("weights_origins")),
        "runs": _text_or_none(group.get(f"{scoring}_seeds")),
    }


def timing_measured(t: Mapping[str, Any]) -> dict:
    """The conditions one timing (a row of :attr:`LoadedResults.timing`) was measured under."""
    return {
        **_spec_fields(_spec(t["model_spec"])),
        "input_size": _text_or_none(t.get("input_size")),
        "dataset": t["images_format"] or None,
        "dataset_images": _text_or_none(t.get("images_count")) or None,
        "data_source": "synthetic" if t["synthetic"] else "real",
        "weights": _text_or_none(t.get("weights_origin")),
        "device_class": t["device_class"],
        "device_class_detail": t.get("device_name", ""),
        "device_model": t.get("device_name") or None,
    }


def simulation_measured(s: Mapping[str, Any]) -> dict:
    """The conditions one simulation summary row (a policy at one number of objects) was measured under."""
    return {
        "architecture": s["policy_architecture"],
        "weights": _text_or_none(s.get("weights_origin")),
        "data_source": "synthetic" if s["prov_synthetic"] else ("real" if s.get("prov_train_datasets") else NO_TRAINING_DATA),
        "simulator": HARNESS_SIMULATOR,
    }


# --------------------------------------------------------------------------- timing's extra comparisons


def claim_gflop(claim: Claim, measured_spec: ModelSpec, measured_size: int) -> tuple[float, int]:
    """FLOPs of the claim's network (its width, input size and, where it names them, kernels and variant; the
    measured network's otherwise) per forward pass, and that input size."""
    from dataclasses import replace

    from grasprepro.models.flops import forward_gflop

    def wanted(name: str, default: Any) -> Any:
        condition = claim.condition(name)
        if condition is None or not condition.stated:
            return default
        measured = {"width": measured_spec.width_mult, "variant": measured_spec.variant, "kernels": measured_spec.kernels,
                    "input_size": measured_size}[name]
        return measured if measured in condition.values else condition.values[0]

    spec = replace(measured_spec, width_mult=float(wanted("width", measured_spec.width_mult)))
    if spec.name == "grattnet":
        spec = replace(spec, variant=wanted("variant", spec.variant), kernels=tuple(wanted("kernels", spec.kernels)))
    size = int(wanted("input_size", measured_size))
    return forward_gflop(spec, size), size


def timing_mismatches(claim: Claim, t: Mapping[str, Any]) -> list[Mismatch]:
    """Every difference between a timing's conditions and the claim's: the conditions, the FLOPs, the timing's validity."""
    measured = timing_measured(t)
    found = mismatches(claim, "timing", measured)
    spec, size = _spec(t["model_spec"]), measured.get("input_size")
    if spec is not None and spec.name == claim.model and size:
        wanted, wanted_size = claim_gflop(claim, spec, int(size))
        got = float(t["gflop"])
        if abs(got - wanted) > GFLOP_RELATIVE_TOLERANCE * wanted:
            found.append(Mismatch(GFLOP, f"{wanted:.1f}", f"{got:.1f}",
                                  f"FLOPs: {got:.1f} GFLOP per forward pass at {size} px, the claim's network "
                                  f"{wanted:.1f} GFLOP at {wanted_size} px"))
    if t.get("valid") is False:
        reasons = t.get("invalid_reasons") or "no reason given"  # the loader joins them with "; "
        found.append(Mismatch(TIMING_VALID, "valid", "invalid", f"invalid timing: {reasons}"))
    return found
