"""Hand-made presets for tests: the parts a test states, the rest of a whole preset from config/tiny.yaml.

:func:`complete` fills what a test leaves out so that :meth:`grasprepro.plan.plan.Plan.from_config` reads it: every
dataset, split and model an experiment, transfer, timing case or policy names (a dataset's block completed with a
source, a crop and, for a synthetic one, its generator's seed), the training, evaluation, timing and simulation
blocks' other keys. Only the parts a test states decide what it checks.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Mapping

import yaml

from grasprepro.plan.plan import Plan

TINY = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "tiny.yaml").read_text())


def _dataset(name: str, block: Mapping[str, Any] | None) -> dict:
    out = {"format": "cornell", **(block or {})}
    if "source" not in out:
        out["source"] = "synthetic" if "synthetic" in out else "download"
    out.setdefault("crop_size", 224)
    if out["source"] == "synthetic":
        out["synthetic"] = {"n_images": 8, "seed": 0, **out.get("synthetic", {})}
    else:
        out.setdefault("manifest_name", name)
        if "min_images" not in out:
            out.setdefault("expected_images", 8)
    return out


def complete(parts: Mapping[str, Any]) -> dict:
    """A whole preset: `parts` with every key it leaves out (see the module docstring)."""
    config = copy.deepcopy(dict(parts))
    config.setdefault("preset", "hand-made")
    uses = [*config.get("experiments", []), *config.get("transfer", [])]
    named = {e.get("dataset") for e in uses} | {e.get("train_dataset") for e in uses} | {e.get("evaluate_dataset") for e in uses}
    datasets = config.get("datasets", {})
    config["datasets"] = {name: _dataset(name, datasets.get(name)) for name in [*datasets, *sorted(named - {None} - set(datasets))]}
    splits = config.setdefault("splits", {})
    for exp in uses:
        for split in exp.get("splits", []) + ([exp["split"]] if "split" in exp else []):
            splits.setdefault(split, {"mode": "image", "k": max(2, max(exp["folds"]) + 1), "seed": 0, "test_fraction": 0.0})
    models = config.setdefault("models", {})
    for model in [m for exp in uses for m in exp["models"]]:
        models.setdefault(model, {"name": "grcnn"})
    training = {**TINY["training"], **config.get("training", {})}
    training["resources"] = {**TINY["training"]["resources"], **config.get("training", {}).get("resources", {})}
    config["training"] = training
    config.setdefault("evaluation", copy.deepcopy(TINY["evaluation"]))
    config.setdefault("transfer", [])
    first = config["experiments"][0]
    timing = config.setdefault("timing", {"cases": [{"dataset": first["dataset"], "models": first["models"][:1]}]})
    for key in ("repeats", "device", "targets"):
        timing.setdefault(key, copy.deepcopy(TINY["timing"][key]))
    simulation = config.setdefault("simulation", {})
    for key, value in TINY["simulation"].items():
        simulation.setdefault(key, copy.deepcopy(value))
    return config


def plan_of(parts: Mapping[str, Any]) -> Plan:
    """The plan of the hand-made preset `parts` (completed)."""
    return Plan.from_config(complete(parts))
