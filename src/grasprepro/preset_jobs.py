"""The jobs of a preset and their sizes, as the workflow lists them: trainings, evaluations, simulation chunks.

:mod:`grasprepro.timing.cost` counts them, and :mod:`grasprepro.timing.overheads` matches them with a run's measured job times
by name. The names are the stems of the rules' ``benchmark:`` files (``workflow/rules/evaluate.smk``,
``simulate.smk``); ``tests/test_overheads.py`` checks them against every evaluation and simulation job of the
committed rehearsal run (``docs/rehearsal/paper-core-rehearsal_jobs.csv``).

Image counts come from the preset: a dataset's ``synthetic.n_images``, else ``expected_images``, else
``min_images`` (a lower bound); a fold's share follows :func:`grasprepro.data.splits.make_folds`, with an object-wise
split counted as if every object had as many images.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from grasprepro import GraspReproError, layout
from grasprepro.data.splits import SplitSettings

#: The policy of simulation trials that runs no network.
HEURISTIC = "heuristic"
#: The kind of every other policy (a trained network of the preset).
NETWORK = "network"


@dataclass(frozen=True)
class EvaluationJob:
    """One evaluation job: its benchmark name, kind (``model`` or ``baseline``), evaluated dataset, images and model."""

    name: str
    kind: str
    eval_dataset: str
    format: str
    images: int
    model: str | None = None


@dataclass(frozen=True)
class SimulationJob:
    """One simulation chunk: its benchmark name, policy, number of objects and trials."""

    name: str
    policy: str
    objects: int
    trials: int

    @property
    def kind(self) -> str:
        return policy_kind(self.policy)


def policy_kind(policy: str) -> str:
    """``heuristic`` or ``network``."""
    return HEURISTIC if policy == HEURISTIC else NETWORK


def _runs(exp: Mapping[str, Any]) -> set[tuple[str, str, str, int, int]]:
    """(dataset, split, model, fold, seed) of one in-dataset experiment."""
    return set(itertools.product([exp["dataset"]], exp["splits"], exp["models"], exp["folds"], exp["seeds"]))


def _transfer_runs(exp: Mapping[str, Any]) -> set[tuple[str, str, str, int, int]]:
    """(dataset, split, model, fold, seed) of the trainings one transfer evaluates."""
    return set(itertools.product([exp["train_dataset"]], [exp["split"]], exp["models"], exp["folds"], exp["seeds"]))


def _transfers(config: Mapping[str, Any]) -> list:
    return config.get("transfer", []) or []


def training_runs(config: Mapping[str, Any]) -> list[tuple[str, str, str, int, int]]:
    """(dataset, split, model, fold, seed) of every training the config asks for (the workflow's train jobs)."""
    runs = set()
    for exp in config["experiments"]:
        runs |= _runs(exp)
    for exp in _transfers(config):
        runs |= _transfer_runs(exp)
    return sorted(runs)


def model_evaluations(config: Mapping[str, Any]) -> list[tuple[str, str, str, int, int, str]]:
    """(dataset, split, model, fold, seed, evaluated dataset) of every model evaluation: each in-dataset run on its
    own dataset, each transfer's run on the other dataset."""
    pairs = {(*run, run[0]) for exp in config["experiments"] for run in _runs(exp)}
    pairs |= {(*run, exp["evaluate_dataset"]) for exp in _transfers(config) for run in _transfer_runs(exp)}
    return sorted(pairs)


def baseline_evaluations(config: Mapping[str, Any]) -> list[tuple[str, str, int, str]]:
    """(dataset, split, fold, evaluated dataset) of every centre baseline: one beside each evaluated fold."""
    return sorted({(ds, split, fold, ev) for ds, split, _, fold, _, ev in model_evaluations(config)})


def first_run(config: Mapping[str, Any], model: str, dataset: str | None = None) -> tuple[str, str, str, int, int]:
    """(dataset, split, model, fold, seed) of the first run of `model` (on `dataset` when given): the first experiment
    that trains it, at that experiment's first split, fold and seed (the run the timing and a CNN policy use)."""
    for exp in config["experiments"]:
        if model in exp["models"] and (dataset is None or exp["dataset"] == dataset):
            return exp["dataset"], exp["splits"][0], model, int(exp["folds"][0]), int(exp["seeds"][0])
    where = f" on {dataset}" if dataset else ""
    raise GraspReproError(f"config: no experiment trains {model!r}{where}")


def dataset_images(config: Mapping[str, Any], name: str) -> int:
    """Images of dataset `name`: its synthetic count, else expected_images, else min_images."""
    block = config["datasets"][name]
    for value in ((block.get("synthetic") or {}).get("n_images"), block.get("expected_images"), block.get("min_images")):
        if value is not None:
            return int(value)
    raise GraspReproError(f"config: datasets.{name}: no image count (synthetic.n_images, expected_images or min_images)")


def evaluated_images(config: Mapping[str, Any], dataset: str, split: str, fold: int, eval_dataset: str) -> int:
    """Images one evaluation scores: every image of another dataset, else fold `fold`'s val and test parts."""
    n = dataset_images(config, eval_dataset)
    if eval_dataset != dataset:
        return n
    settings = SplitSettings.from_config(split, config["splits"][split])
    if settings.mode == "ordered":
        return n - int(math.floor(settings.train_fraction * n))
    n_test = int(round(settings.test_fraction * n))
    return len(np.array_split(np.arange(n - n_test), settings.k)[fold]) + n_test


def training_images(config: Mapping[str, Any], dataset: str, split: str, fold: int) -> int:
    """Images of fold `fold`'s training part: those of `dataset` its val and test parts leave."""
    return dataset_images(config, dataset) - evaluated_images(config, dataset, split, fold, dataset)


def evaluation_jobs(config: Mapping[str, Any]) -> list[EvaluationJob]:
    """Every model evaluation and centre baseline the workflow runs (``evaluation_summaries`` in common.smk), named
    as their benchmark files (:data:`grasprepro.layout.EVALUATE_JOB`, :data:`~grasprepro.layout.BASELINE_JOB`)."""
    jobs: dict[str, EvaluationJob] = {}
    for ds, split, model, fold, seed, ev in model_evaluations(config):
        images = evaluated_images(config, ds, split, fold, ev)
        fmt = config["datasets"][ev]["format"]
        name = layout.EVALUATE_JOB.format(dataset=ds, split=split, model=model, fold=fold, seed=seed, eval_dataset=ev)
        jobs[name] = EvaluationJob(name, "model", ev, fmt, images, model)
        baseline = layout.BASELINE_JOB.format(dataset=ds, split=split, fold=fold, eval_dataset=ev)
        jobs[baseline] = EvaluationJob(baseline, "baseline", ev, fmt, images)
    return [jobs[name] for name in sorted(jobs)]


def simulation_jobs(config: Mapping[str, Any]) -> list[SimulationJob]:
    """Every simulation chunk: policy x number of objects x chunk (the last chunk may hold fewer trials)."""
    block = config["simulation"]
    trials, size = int(block["trials"]), int(block["chunk"])
    return [SimulationJob(layout.SIMULATE_JOB.format(policy=policy, objects=objects, chunk=chunk), policy, int(objects),
                          min(size, trials - chunk * size))
            for policy, objects, chunk in itertools.product(block["policies"], block["objects"], range(-(-trials // size)))]


def timing_jobs(config: Mapping[str, Any]) -> list[tuple[str, str]]:
    """(dataset, model) of every timing job."""
    return [(case["dataset"], model) for case in config["timing"]["cases"] for model in case["models"]]


def training_samples(config: Mapping[str, Any]) -> int:
    """Training samples one training draws: epochs x batches per epoch x batch size."""
    training = config["training"]
    return int(training["epochs"]) * int(training["batches_per_epoch"]) * int(training["batch_size"])
