"""Result files with the shape a preset's workflow run writes: every run, baseline, transfer, timing case and policy.

:func:`write_preset_results` walks a preset (``config/paper.yaml``, or its rehearsal) the way the
rules list their jobs (the plan of the preset: :class:`grasprepro.plan.plan.Plan`, its trainings
:attr:`~grasprepro.plan.preset.Preset.runs`) and writes, through tests/resultfiles.py, the files each job would leave under
``results/<preset>/``: an evaluation summary and per-image CSV per run and scored dataset, the centre
baseline per dataset x split x fold, a metrics.csv per training, a timing JSON per case, the
simulation summary of every policy and number of objects, and the paired trials of its CNN policies.
The numbers are small and fixed (a few images per part); only the shape is the preset's.
"""

from __future__ import annotations

import copy
import itertools
from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping

import resultfiles as rf

from grasprepro.data.splits import SplitSettings
from grasprepro.evaluate.summary import BASELINE
from grasprepro.models.spec import ModelSpec
from grasprepro.plan.plan import Plan

VAL_N, TEST_N = 4, 4
EPOCHS, BEST_EPOCH = 2, 1
CURVE = (0.75, 0.5)  # val accuracy per epoch: the best epoch is BEST_EPOCH
HEURISTIC = "heuristic"


def datasets_of(config: Mapping[str, Any]) -> dict[str, rf.Dataset]:
    """Each dataset of the preset as the results record it: a stand-in's generator count, a real set's stated size."""
    found = {}
    for name, block in config["datasets"].items():
        images = (block["synthetic"]["n_images"] if block["source"] == "synthetic"
                  else block.get("expected_images", block.get("min_images")))
        found[name] = rf.Dataset(name, block["format"], block["source"], int(images), int(block["crop_size"]),
                                 rehearsal=block.get("rehearsal") is True)
    return found


def models_of(config: Mapping[str, Any]) -> dict[str, tuple[ModelSpec, int, int]]:
    """config key -> (spec, parameters at full width, input size), as the training of that key records them."""
    training = config["training"]
    found = {}
    for key, entry in config["models"].items():
        spec = ModelSpec.from_config(entry, training["width_mult"], f"models.{key}")
        found[key] = (spec, spec.full_width_parameters(), int(entry.get("input_size", training["input_size"])))
    return found


def _wrong(parts: Mapping[str, int], fold: int) -> dict[tuple[str, str], tuple[list[int], ...]]:
    """Best checkpoint misses one image of each part, the last epoch two (per fold: rf's design layout)."""
    return {(checkpoint, part): tuple([] for _ in range(fold)) + (list(range(misses)),)
            for part in parts for checkpoint, misses in (("best", 1), ("last", 2))}


def _baseline_wrong(parts: Mapping[str, int], fold: int) -> dict[tuple[str, str], tuple[list[int], ...]]:
    return {("none", part): tuple([] for _ in range(fold)) + (list(range(n - 1)),) for part, n in parts.items()}


def _in_dataset_parts(config: Mapping[str, Any], split: str) -> dict[str, int]:
    """val, and test where the split holds one out."""
    return {"val": VAL_N, **({"test": TEST_N} if config["splits"][split].get("test_fraction", 0) > 0 else {})}


def _evaluate(results: Path, models: Mapping, train: rf.Dataset, evaluated: rf.Dataset, model: str,
              parts: Mapping[str, int], fold: int, seed: int) -> dict:
    if model == BASELINE:
        return rf.write_evaluation(results, BASELINE, train, evaluated, _baseline_wrong(parts, fold), parts, fold=fold,
                                   seed=seed, best_epoch=BEST_EPOCH, epochs=EPOCHS)
    spec, full, size = models[model]
    return rf.write_evaluation(results, model, train, evaluated, _wrong(parts, fold), parts, fold=fold, seed=seed,
                               best_epoch=BEST_EPOCH, epochs=EPOCHS, entry=(spec, full), input_size=size)


def _on_split(dataset: rf.Dataset, config: Mapping[str, Any], split: str) -> rf.Dataset:
    """`dataset` as a run on the preset's split `split` sees it: the split's name, mode, folds and train share."""
    settings = SplitSettings.from_config(split, config["splits"][split])
    return replace(dataset, split=split, split_mode=settings.mode, split_folds=settings.folds,
                   split_train_share=settings.train_share)


def write_evaluations(results: Path, config: Mapping[str, Any]) -> list[dict]:
    """Every in-dataset evaluation, transfer evaluation and centre baseline of the preset, with each run's metrics."""
    datasets, models = datasets_of(config), models_of(config)
    summaries, baselines = [], set()
    in_dataset = {(e["dataset"], s, m, f, sd) for e in config["experiments"]
                  for s, m, f, sd in itertools.product(e["splits"], e["models"], e["folds"], e["seeds"])}
    for dataset, split, model, fold, seed in Plan.from_config(config).preset.runs:
        train = _on_split(datasets[dataset], config, split)
        rf.write_metrics(results, train, model, fold, seed, n=VAL_N, curve=CURVE)
        if (dataset, split, model, fold, seed) in in_dataset:
            parts = _in_dataset_parts(config, split)
            summaries.append(_evaluate(results, models, train, train, model, parts, fold, seed))
            baselines.add((dataset, split, fold, dataset))
    for t in config.get("transfer", []):
        train = _on_split(datasets[t["train_dataset"]], config, t["split"])
        for model, fold, seed in itertools.product(t["models"], t["folds"], t["seeds"]):
            summaries.append(_evaluate(results, models, train, datasets[t["evaluate_dataset"]], model,
                                       {"test": TEST_N}, fold, seed))
            baselines.add((t["train_dataset"], t["split"], fold, t["evaluate_dataset"]))
    for dataset, split, fold, evaluated in sorted(baselines):
        train = _on_split(datasets[dataset], config, split)
        parts = _in_dataset_parts(config, split) if evaluated == dataset else {"test": TEST_N}
        summaries.append(_evaluate(results, models, train, datasets[evaluated] if evaluated != dataset else train,
                                   BASELINE, parts, fold, 0))
    return summaries


def _first_run(config: Mapping[str, Any], model: str, dataset: str | None = None) -> rf.Dataset:
    """The training dataset (and split) of `model`'s first run (on `dataset` when given), as the rules' first_run."""
    datasets = datasets_of(config)
    for e in config["experiments"]:
        if model in e["models"] and dataset in (None, e["dataset"]):
            split = e["splits"][0]
            return _on_split(datasets[e["dataset"]], config, split)
    raise KeyError(f"no experiment trains {model!r}")


def write_timings(results: Path, config: Mapping[str, Any]) -> None:
    """One bench JSON per timing case: the model's first run on the case's dataset, timed on its images."""
    datasets, models = datasets_of(config), models_of(config)
    device = config["timing"]["device"]
    for i, case in enumerate(config["timing"]["cases"]):
        images = datasets[case["dataset"]]
        for j, model in enumerate(case["models"]):
            spec, full, size = models[model]
            train = _first_run(config, model, case["dataset"])
            forward = 10.0 + i + j
            rf.write_timing(results, model, forward, 10 * forward, 15 * forward, images=images, train=train,
                            device=device, spec=spec, parameters=full, input_size=size)


def write_simulations(results: Path, config: Mapping[str, Any]) -> None:
    """The simulation summary of every policy and number of objects, and the paired trials of the first two CNNs."""
    models = models_of(config)
    trials = config["simulation"]["trials"]
    rows = [(n, trials, trials // 2, 3 * trials, 2 * trials) for n in config["simulation"]["objects"]]
    policies = {}
    for policy in config["simulation"]["policies"]:
        if policy == HEURISTIC:
            policies[policy] = rf.policy_record(HEURISTIC, None)
        else:
            spec = models[policy][0]
            policies[policy] = rf.policy_record(spec.name, _first_run(config, policy), policy, spec=spec)
    rf.write_simulation(results, policies, rows)
    cnns = {p: r for p, r in policies.items() if p != HEURISTIC}
    if len(cnns) >= 2:
        rf.write_simulation_paired(results, dict(list(cnns.items())[:2]))


def one_run_per_row(config: Mapping[str, Any]) -> dict:
    """The preset with every experiment and transfer cut to its first fold and seed: the same rows (dataset x split x
    model, transfer pairs, timing cases, policies x objects), one run each instead of folds x seeds."""
    cut = copy.deepcopy(dict(config))
    for entry in cut["experiments"] + cut.get("transfer", []):
        entry["folds"], entry["seeds"] = entry["folds"][:1], entry["seeds"][:1]
    return cut


def write_preset_results(root: Path, config: Mapping[str, Any]) -> Path:
    """``root/results/<preset>`` holding every result file the preset's workflow writes before its tables."""
    results = root / "results" / config["preset"]
    rf.write_accuracy(results, write_evaluations(results, config))
    write_timings(results, config)
    write_simulations(results, config)
    return results
