"""A preset parsed once: its datasets, splits, models, recipe, metric, timing cases, simulation and resources.

:meth:`Preset.from_config` reads a preset (a mapping, as Snakemake's ``config`` or a YAML file gives it) through a
:class:`~grasprepro.plan.trace.ConfigReader`, which records every key it reads, and checks what the schema cannot:
every dataset, split and model an experiment or transfer names is defined, every fold exists, every simulation policy
is the heuristic or a trained model, every timing case has a training to time. The result is typed: each split's
:class:`~grasprepro.data.splits.SplitSettings` (its folds), each model's :class:`~grasprepro.models.spec.ModelSpec`
with its input size and width target, the recipe, the :class:`~grasprepro.evaluate.metric.MetricSettings`, the
timing cases, the simulation's policies and chunks, the training's resources and loader workers. Then the
preset's trainings (:attr:`Preset.runs`), model evaluations and centre baselines, and the images each one reads.

Image counts come from the preset: a dataset's ``synthetic.n_images``, else ``expected_images``, else
``min_images`` (a lower bound); a fold's share follows :func:`grasprepro.data.splits.make_folds`, with an object-wise
split counted as if every object had as many images.

Importing this module does not import torch: the workflow builds its plan (:mod:`grasprepro.plan.plan`) before any
job runs.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, Mapping, NamedTuple

import numpy as np

from grasprepro import GraspReproError, layout
from grasprepro.data.sample_store import cache_mb
from grasprepro.data.splits import SplitSettings
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.models.spec import MODEL_SETTINGS, ModelSpec
from grasprepro.plan.resources import AUTO_WORKERS, RESOURCES_KEY, loader_workers, main_threads, metric_keys, training_device
from grasprepro.plan.trace import ConfigReader
from grasprepro.simulation.policy_kinds import HEURISTIC
from grasprepro.train.recipe import RECIPE_KEYS

#: Where the datasets live, one folder each (from the workflow's working folder).
DATASETS_ROOT = "resources/datasets"


class Run(NamedTuple):
    """One training: dataset, split, model, fold, seed (the fields of :data:`grasprepro.layout.RUN_DIR`)."""

    dataset: str
    split: str
    model: str
    fold: int
    seed: int


class Evaluation(NamedTuple):
    """One evaluation of a training's checkpoints on `eval_dataset` (its own dataset, or a transfer's)."""

    dataset: str
    split: str
    model: str
    fold: int
    seed: int
    eval_dataset: str

    @property
    def run(self) -> Run:
        return Run(*self[:5])


class Baseline(NamedTuple):
    """One centre baseline: beside every evaluated fold of a split, on the evaluated dataset."""

    dataset: str
    split: str
    fold: int
    eval_dataset: str


@dataclass(frozen=True)
class DatasetPlan:
    """One dataset of the preset: its whole config block (what ``grasprepro dataset-record`` checks), its format,
    source, crop, the folder it lives in, whether the preset runs on a subset, and its image count (None: unstated)."""

    name: str
    block: Mapping[str, Any]
    format: str
    source: str
    crop_size: int
    folder: str
    subset: bool
    images: int | None

    @property
    def synthetic(self) -> bool:
        return self.source == "synthetic"

    @property
    def root(self) -> str:
        return f"{DATASETS_ROOT}/{self.folder}"

    def image_count(self) -> int:
        """Its images (synthetic count, expected or minimum); a dataset that states none is an error naming it."""
        if self.images is None:
            raise GraspReproError(f"config: datasets.{self.name}: no image count (synthetic.n_images, expected_images "
                                  "or min_images)")
        return self.images


@dataclass(frozen=True)
class ModelPlan:
    """One model of the preset: its key, its resolved spec, and its input size and width target (its own, else the
    training block's: :data:`grasprepro.models.spec.MODEL_SETTINGS`)."""

    key: str
    spec: ModelSpec
    input_size: int
    width_target: str


@dataclass(frozen=True)
class TrainingPlan:
    """The training block: the recipe (:data:`grasprepro.train.recipe.RECIPE_KEYS` but the width target, which is
    each model's), the width, the decoder's peak distance, the resources of a training job and its loader workers."""

    recipe: Mapping[str, Any]
    width_mult: float
    input_size: int
    peak_distance: str
    resources: Mapping[str, int]
    workers_setting: Any

    @property
    def bf16(self) -> Any:
        return self.recipe["bf16"]

    @property
    def batch_size(self) -> int:
        return int(self.recipe["batch_size"])

    @property
    def steps(self) -> int:
        """Optimisation steps of one training: epochs x batches per epoch."""
        return int(self.recipe["epochs"]) * int(self.recipe["batches_per_epoch"])

    @property
    def samples(self) -> int:
        """Training samples one training draws: its steps x the batch size."""
        return self.steps * self.batch_size

    @property
    def device(self) -> str:
        return training_device(self.resources)

    def recipe_of(self, model: ModelPlan) -> dict:
        """The recipe one model trains with (its own width target)."""
        return {**self.recipe, "width_target": model.width_target}

    def loader_workers(self, threads: int) -> int:
        """The loader workers of a training job granted `threads` (:func:`grasprepro.plan.resources.loader_workers`)."""
        return loader_workers(self.workers_setting, threads)

    def torch_threads(self, threads: int) -> int:
        """torch's threads in the main process of a training job granted `threads`: what its workers leave."""
        return main_threads(threads, self.loader_workers(threads))

    def cache_mb(self, mem_mb: int) -> int:
        """The image cache of a training job granted `mem_mb` (:func:`grasprepro.data.sample_store.cache_mb`)."""
        return cache_mb(mem_mb)


@dataclass(frozen=True)
class TimingPlan:
    """The timing block: the (dataset, model) cases, the repeats, the device and the targets (checked by the bench)."""

    cases: tuple[tuple[str, str], ...]
    repeats: int
    device: str
    targets: Mapping[str, Any]


@dataclass(frozen=True)
class Chunk:
    """One chunk of simulation trials: policy, number of objects, its index, its trials and the first one's index."""

    policy: str
    objects: int
    chunk: int
    trials: int
    first_trial: int


@dataclass(frozen=True)
class SimulationPlan:
    """The simulation block: policies, numbers of objects, trials per number (in chunks), seed and policy scale."""

    policies: tuple[str, ...]
    objects: tuple[int, ...]
    trials: int
    chunk_size: int
    seed: int
    policy_scale: str

    @property
    def n_chunks(self) -> int:
        """Chunks per policy and number of objects (the last may hold fewer trials)."""
        return -(-self.trials // self.chunk_size)

    def chunks(self) -> list[Chunk]:
        """Every chunk: policy x number of objects x chunk."""
        return [Chunk(policy, objects, chunk, min(self.chunk_size, self.trials - chunk * self.chunk_size),
                      chunk * self.chunk_size)
                for policy, objects, chunk in itertools.product(self.policies, self.objects, range(self.n_chunks))]


@dataclass(frozen=True)
class Preset:
    """A preset, parsed (see the module docstring)."""

    name: str
    rehearsal: bool
    datasets: Mapping[str, DatasetPlan]
    splits: Mapping[str, SplitSettings]
    models: Mapping[str, ModelPlan]
    training: TrainingPlan
    metric: MetricSettings
    evaluation_resources: Mapping[str, Any] | None
    experiments: tuple[Mapping[str, Any], ...]
    transfers: tuple[Mapping[str, Any], ...]
    timing: TimingPlan
    simulation: SimulationPlan

    # ------------------------------------------------------------------ parsing

    @classmethod
    def from_config(cls, config: Mapping[str, Any], manifest: Mapping[str, Any] | None = None,
                    reader: ConfigReader | None = None) -> "Preset":
        """Parse `config` (see the module docstring); `manifest` (config/datasets.yaml, loaded) checks a real
        dataset's folder, `reader` records the keys read (a new one by default)."""
        c = reader or ConfigReader(config)
        datasets = {name: _dataset(c, name, manifest) for name in c.keys("datasets")}
        splits = {name: SplitSettings.from_config(name, c.get("splits", name)) for name in c.keys("splits")}
        models = {key: _model(c, key) for key in c.keys("models")}
        training = TrainingPlan({k: c.get("training", k) for k in RECIPE_KEYS if k != "width_target"},
                                float(c.get("training", "width_mult")), int(c.get("training", "input_size")),
                                str(c.get("training", "peak_distance")), dict(c.get("training", "resources")),
                                c.get("training", "loader_workers", default=AUTO_WORKERS))
        training_device(training.resources)  # a bad GPU count or loader_workers is an error here, naming the key
        training.loader_workers(training.resources["threads"])
        metric = MetricSettings.from_config({k: c.get("evaluation", k) for k in metric_keys(c.keys("evaluation"))})
        timing = TimingPlan(
            tuple((c.get("timing", "cases", i, "dataset"), model) for i in range(c.length("timing", "cases"))
                  for model in c.get("timing", "cases", i, "models")),
            int(c.get("timing", "repeats")), str(c.get("timing", "device")), c.get("timing", "targets"))
        simulation = SimulationPlan(tuple(c.get("simulation", "policies")), tuple(int(n) for n in c.get("simulation", "objects")),
                                    int(c.get("simulation", "trials")), int(c.get("simulation", "chunk")),
                                    int(c.get("simulation", "seed")), str(c.get("simulation", "policy_scale")))
        preset = cls(
            name=str(c.get("preset")), rehearsal=bool(c.get("rehearsal", default=False)), datasets=datasets,
            splits=splits, models=models, training=training, metric=metric,
            evaluation_resources=c.get("evaluation", RESOURCES_KEY, default=None),
            experiments=tuple(c.get("experiments", i) for i in range(c.length("experiments"))),
            transfers=tuple(c.get("transfer")) if c.has("transfer") else (),
            timing=timing, simulation=simulation)
        preset.check_references()
        return preset

    def check_references(self) -> None:
        """Every dataset, split, fold and model an experiment or transfer names exists; every policy is the heuristic
        or a trained model; every timing case has a training to time (each error names the key)."""
        named = [(f"experiments[{i}]", e) for i, e in enumerate(self.experiments)]
        named += [(f"transfer[{i}]", e) for i, e in enumerate(self.transfers)]
        for where, exp in named:
            for key in ("dataset", "train_dataset", "evaluate_dataset"):
                if key in exp and exp[key] not in self.datasets:
                    raise GraspReproError(f"config: {where}.{key}: unknown dataset {exp[key]!r}")
            for split in list(exp.get("splits", [])) + ([exp["split"]] if "split" in exp else []):
                if split not in self.splits:
                    raise GraspReproError(f"config: {where}: unknown split {split!r}")
                for fold in exp["folds"]:
                    if fold >= self.splits[split].folds:
                        raise GraspReproError(f"config: {where}.folds: fold {fold} >= the {self.splits[split].folds} "
                                              f"fold(s) of split {split!r}")
            for model in exp["models"]:
                if model not in self.models:
                    raise GraspReproError(f"config: unknown model {model!r}")
        for dataset, model in self.timing.cases:
            self.first_run(model, dataset)
        for policy in self.simulation.policies:
            if policy != HEURISTIC and not any(policy in exp["models"] for exp in self.experiments):
                raise GraspReproError(f"config: simulation.policies: {policy!r} is neither {HEURISTIC!r} nor a model "
                                      "trained by an experiment")

    # ------------------------------------------------------------------ the trainings and evaluations

    @property
    def runs(self) -> list[Run]:
        """Every training the preset asks for, sorted (the workflow's train jobs)."""
        runs = set()
        for exp in self.experiments:
            runs |= _runs(exp)
        for exp in self.transfers:
            runs |= _transfer_runs(exp)
        return sorted(runs)

    @property
    def evaluations(self) -> list[Evaluation]:
        """Every model evaluation: each in-dataset run on its own dataset, each transfer's run on the other dataset."""
        pairs = {Evaluation(*run, run.dataset) for exp in self.experiments for run in _runs(exp)}
        pairs |= {Evaluation(*run, exp["evaluate_dataset"]) for exp in self.transfers for run in _transfer_runs(exp)}
        return sorted(pairs)

    @property
    def baselines(self) -> list[Baseline]:
        """Every centre baseline: one beside each evaluated fold."""
        return sorted({Baseline(e.dataset, e.split, e.fold, e.eval_dataset) for e in self.evaluations})

    def first_run(self, model: str, dataset: str | None = None) -> Run:
        """The first run of `model` (on `dataset` when given): the first experiment that trains it, at that
        experiment's first split, fold and seed (the run the timing and a CNN policy use)."""
        for exp in self.experiments:
            if model in exp["models"] and (dataset is None or exp["dataset"] == dataset):
                return Run(exp["dataset"], exp["splits"][0], model, int(exp["folds"][0]), int(exp["seeds"][0]))
        where = f" on {dataset}" if dataset else ""
        raise GraspReproError(f"config: no experiment trains {model!r}{where}")

    def trainings_per_model(self) -> dict[str, int]:
        """Each model's number of trainings."""
        counts: dict[str, int] = {}
        for run in self.runs:
            counts[run.model] = counts.get(run.model, 0) + 1
        return counts

    # ------------------------------------------------------------------ images

    def evaluated_images(self, dataset: str, split: str, fold: int, eval_dataset: str) -> int:
        """Images one evaluation scores: every image of another dataset, else fold `fold`'s val and test parts."""
        n = self.datasets[eval_dataset].image_count()
        if eval_dataset != dataset:
            return n
        settings = self.splits[split]
        if settings.mode == "ordered":
            return n - int(math.floor(settings.train_fraction * n))
        n_test = int(round(settings.test_fraction * n))
        return len(np.array_split(np.arange(n - n_test), settings.k)[fold]) + n_test

    def training_images(self, dataset: str, split: str, fold: int) -> int:
        """Images of fold `fold`'s training part: those of `dataset` its val and test parts leave."""
        return self.datasets[dataset].image_count() - self.evaluated_images(dataset, split, fold, dataset)


def _dataset(c: ConfigReader, name: str, manifest: Mapping[str, Any] | None) -> DatasetPlan:
    """One dataset of the config, its whole block read (every key of it reaches ``grasprepro dataset-record``)."""
    block = c.get("datasets", name)
    source = block["source"]
    images = None
    for value in ((block.get("synthetic") or {}).get("n_images"), block.get("expected_images"), block.get("min_images")):
        if value is not None:
            images = int(value)
            break
    return DatasetPlan(name, block, block["format"], source, int(block["crop_size"]), _folder(name, block, manifest),
                       bool(block.get("subset", False)), images)


def _folder(name: str, block: Mapping[str, Any], manifest: Mapping[str, Any] | None) -> str:
    """The folder under resources/datasets/: a synthetic set's ``folder`` (default: its own name), or the manifest
    entry's (checked against `manifest` when given)."""
    if block["source"] == "synthetic":
        return str(block.get("folder", name))
    entry = block.get("manifest_name")
    if manifest is not None:
        if entry not in manifest["datasets"]:
            raise GraspReproError(f"config: datasets.{name}.manifest_name: {entry!r} is not in {layout.MANIFEST_FILE}")
        if manifest["datasets"][entry]["target"] != f"datasets/{entry}":
            raise GraspReproError(f"{layout.MANIFEST_FILE}: datasets.{entry}.target must be datasets/{entry} for the workflow")
    return str(entry)


def _model(c: ConfigReader, key: str) -> ModelPlan:
    """One model of the config: its spec (the training block's width unless its entry sets one) and settings."""
    entry = c.get("models", key)
    spec = ModelSpec.from_config(entry, c.get("training", "width_mult"), f"models.{key}")
    settings = {name: entry[name] if name in entry else c.get("training", name) for name in MODEL_SETTINGS}
    return ModelPlan(key, spec, int(settings["input_size"]), str(settings["width_target"]))


def _runs(exp: Mapping[str, Any]) -> set[Run]:
    """The runs of one in-dataset experiment."""
    return {Run(*r) for r in itertools.product([exp["dataset"]], exp["splits"], exp["models"], exp["folds"], exp["seeds"])}


def _transfer_runs(exp: Mapping[str, Any]) -> set[Run]:
    """The trainings one transfer evaluates."""
    return {Run(*r) for r in itertools.product([exp["train_dataset"]], [exp["split"]], exp["models"], exp["folds"],
                                               exp["seeds"])}
