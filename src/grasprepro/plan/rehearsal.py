"""A rehearsal of a preset: the same DAG on small synthetic stand-ins, at minimal budgets, at the real width.

:func:`rehearsal_config` turns a preset (``config/paper.yaml``, ``config/paper-core.yaml``) into one
whose Snakemake DAG has the same rules with the same wildcards: the same experiments, models, splits
(``ordered`` and k-fold image/object), folds, seeds, transfer pairs, Jacquard depth kinds, timing
cases and simulation policies, and the same number of simulation chunks. What changes:

* every real dataset becomes a synthetic stand-in of the same name and format (Cornell: PCD files,
  ``z.txt``, ids from pcd0100; Jacquard: object folders with both depth kinds; multi-object
  Cornell), generated into its own folder (``rehearsal-<name>``) so that a rehearsal never writes
  into the folder the real data lives in; each holds enough images, and objects, for every split
  and fold the preset asks of it (:func:`images_needed`);
* checks only the real data can pass (``manifest_name``, ``expected_images``, ``min_images``,
  ``expected_rectangles``, ``subset``, ``metres_per_pixel``) are dropped: the stand-in is checked
  against its own generator's count instead (:mod:`grasprepro.data.record`);
* budgets are minimal (1 epoch of 1 batch, 2 timing repeats on the CPU, 1 trial per simulation
  chunk, 1 thread and no GPU) while width_mult, input_size and every model's own settings stay, so
  that the shapes are those of the real run; on the CPU the one batch holds
  :data:`CPU_BATCH_SIZE` images (a full batch's forward and backward pass at the real width is most
  of a training job there); with ``device="cuda"`` (``scripts/gpu-check.sh``) the batch size stays,
  so that memory is the real run's, the timing stays on CUDA and the trainings keep their GPU request;
* the preset is named ``<original>-rehearsal`` (``-rehearsal-cuda`` on CUDA) and says ``rehearsal: true``, and
  so does each stand-in dataset: every result made from one records it in its provenance (``prov_rehearsal``),
  from which the tables and the audit decide: every row says "rehearsal (synthetic)" and no claim gets a verdict.

The header of the written file lists each change.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.data.splits import SplitSettings
from grasprepro.plan.plan import Plan
from grasprepro.plan.preset import Preset, SimulationPlan
from grasprepro.yamlfile import read_yaml

SUFFIX = "-rehearsal"
#: The devices a rehearsal runs its trainings and timing on, and the name suffix of each one's preset.
DEVICE_SUFFIX = {"cpu": "", "cuda": "-cuda"}
#: Folder prefix under resources/datasets/ of a stand-in (never the real dataset's folder).
FOLDER_PREFIX = "rehearsal-"
#: Dataset keys that check the real data; a synthetic stand-in cannot satisfy them (dataset_record refuses them).
REAL_ONLY_KEYS = ("manifest_name", "expected_images", "min_images", "expected_rectangles", "subset", "metres_per_pixel")
#: Images (or objects, object-wise) every validation fold and every train part gets at least.
MIN_PER_PART = 1
#: Views of one synthetic object (Cornell and Jacquard hold several images of each object).
VIEWS_PER_OBJECT = 2
#: Images of a stand-in that only ever evaluates (a transfer target) or is only timed.
MIN_IMAGES = 4
#: Base of the stand-ins' generator seeds (one per dataset, in the preset's order).
SEED_BASE = 2000
#: What each format's stand-in holds on disk (grasprepro.data.synthetic writes the native layouts).
LAYOUT_WORDS = {
    "cornell": f"PCD files, *cpos/*cneg.txt and z.txt, ids from pcd0100 as the real set's, {VIEWS_PER_OBJECT} views per object",
    "jacquard": f"object folders with RGB, perfect and stereo depth, {VIEWS_PER_OBJECT} views per object",
    "multi": "multi-object scenes in the grasp_multiObject layout: rgbd/ and annotations/",
}
#: The minimal budgets (training recipe and resources, timing, simulation).
TRAINING_BUDGET = {"epochs": 1, "batches_per_epoch": 1}
#: Images in the one batch of a CPU rehearsal's training (a CUDA rehearsal keeps the preset's batch size): one,
#: since each image's forward and backward pass at the real width and input size is most of a training job there.
CPU_BATCH_SIZE = 1
RESOURCES = {"threads": 1, "gpu": 0, "runtime": 60}
TIMING_REPEATS = 2
TIMING_DEVICE = "cpu"
TRIALS_PER_CHUNK = 1


@dataclass
class Rehearsal:
    """The rehearsal preset and the changes it makes, one line each (written as the file's header)."""

    config: dict
    source: str
    changes: list[str] = field(default_factory=list)
    device: str = "cpu"

    def text(self) -> str:
        """The preset as YAML, its header first."""
        return header(self.source, self.config["preset"], self.changes, self.device) + yaml.safe_dump(
            self.config, sort_keys=False, default_flow_style=None, width=120)


# --------------------------------------------------------------------------- sizes of the stand-ins


def _where(source: str, *keys: Any) -> str:
    return f"{source}: {'.'.join(map(str, keys))}"


def ordered_images(train_fraction: float, minimum: int = MIN_PER_PART) -> int:
    """The fewest images an ``ordered`` split cuts at `train_fraction` into ≥ `minimum` train and ≥ `minimum` val."""
    n = 2 * minimum
    while True:
        n_train = int(math.floor(train_fraction * n))
        if n_train >= minimum and n - n_train >= minimum:
            return n
        n += 1


def kfold_units(k: int, test_fraction: float, minimum: int = MIN_PER_PART) -> int:
    """The fewest units (images or objects) for k folds of ≥ `minimum` each, plus a test part of ≥ 1 when asked."""
    n = k * minimum
    while True:
        n_test = int(round(test_fraction * n))
        if n - n_test >= k * minimum and (test_fraction == 0 or n_test >= 1):
            return n
        n += 1


def split_needs(settings: SplitSettings) -> tuple[int, int]:
    """(images, objects) a split needs of a dataset (objects: 0 unless object-wise)."""
    if settings.mode == "ordered":
        return ordered_images(settings.train_fraction), 0
    units = kfold_units(settings.k, settings.test_fraction)
    return (units * VIEWS_PER_OBJECT, units) if settings.mode == "object" else (units, 0)


def images_needed(preset: Preset, dataset: str) -> int:
    """Images the stand-in of `dataset` needs for every split the preset trains it with (at least MIN_IMAGES)."""
    splits = {run.split for run in preset.runs if run.dataset == dataset}
    return max([MIN_IMAGES, *(split_needs(preset.splits[split])[0] for split in splits)])


# --------------------------------------------------------------------------- the parts of the preset


def stand_in(preset: Preset, name: str, index: int) -> tuple[dict, str]:
    """The synthetic stand-in of dataset `name` (same format, crop and depth kind) and the line saying so."""
    block = preset.datasets[name].block
    fmt = block["format"]
    n = images_needed(preset, name)
    synthetic: dict[str, Any] = {"n_images": n, "seed": SEED_BASE + index}
    if fmt in ("cornell", "jacquard"):
        synthetic["views_per_object"] = VIEWS_PER_OBJECT
    if fmt == "jacquard":
        synthetic["size"] = int(block["crop_size"])  # the real images are as large as the crop (1024 px)
    out = {"format": fmt, "source": "synthetic", "folder": FOLDER_PREFIX + name, "crop_size": block["crop_size"],
           "rehearsal": True}
    if "jacquard_depth" in block:
        out["jacquard_depth"] = block["jacquard_depth"]
    out["synthetic"] = synthetic
    dropped = [k for k in REAL_ONLY_KEYS if k in block]
    was = f"source {block.get('source', '?')}" + (f", {', '.join(f'{k} {block[k]}' for k in dropped)} dropped" if dropped else "")
    line = (f"datasets.{name}: synthetic {fmt}-format stand-in of {n} images ({LAYOUT_WORDS[fmt]}) in "
            f"resources/datasets/{out['folder']} (was {was})")
    return out, line


def minimal_training(training: Mapping[str, Any], source: str, device: str = "cpu") -> tuple[dict, list[str]]:
    """The training block at minimal budgets and resources; width and input size kept. On the CPU one batch of
    CPU_BATCH_SIZE images; on CUDA the batch size and the GPU request kept."""
    for key in (*TRAINING_BUDGET, "batch_size", "resources"):
        if key not in training:
            raise GraspReproError(f"{_where(source, 'training', key)} missing")
    out = copy.deepcopy(dict(training))
    lines = []
    for key, value in TRAINING_BUDGET.items():
        lines.append(f"training.{key}: {value} (was {out[key]})")
        out[key] = value
    if device == "cpu" and int(out["batch_size"]) > CPU_BATCH_SIZE:
        lines.append(f"training.batch_size: {CPU_BATCH_SIZE} (was {out['batch_size']}; the memory of a full batch is "
                     "measured on a GPU: scripts/gpu-check.sh)")
        out["batch_size"] = CPU_BATCH_SIZE
    resources = dict(out["resources"])
    for key, value in RESOURCES.items():
        if device == "cuda" and key == "gpu":
            continue
        lines.append(f"training.resources.{key}: {value} (was {resources.get(key)})")
        resources[key] = value
    out["resources"] = resources
    return out, lines


def minimal_timing(timing: Mapping[str, Any], source: str, device: str = "cpu") -> tuple[dict, list[str]]:
    """The timing block with TIMING_REPEATS repeats on TIMING_DEVICE (on CUDA: the original's device kept); the cases
    and targets kept."""
    for key in ("repeats", "device"):
        if key not in timing:
            raise GraspReproError(f"{_where(source, 'timing', key)} missing")
    out = copy.deepcopy(dict(timing))
    lines = [f"timing.repeats: {TIMING_REPEATS} (was {out['repeats']})"]
    out["repeats"] = TIMING_REPEATS
    if device == "cuda":
        lines += [] if out["device"] == "cuda" else [f"timing.device: cuda (was {out['device']})"]
    else:
        lines.append(f"timing.device: {TIMING_DEVICE} (was {out['device']}; the rehearsal's timings say nothing of a GPU)")
    out["device"] = "cuda" if device == "cuda" else TIMING_DEVICE
    return out, lines


def minimal_simulation(simulation: Mapping[str, Any], planned: SimulationPlan, source: str) -> tuple[dict, list[str]]:
    """The simulation block with one trial per chunk and as many chunks as the original (the same jobs)."""
    trials, chunk, chunks = planned.trials, planned.chunk_size, planned.n_chunks
    if trials < 1 or chunk < 1:
        raise GraspReproError(f"{_where(source, 'simulation')}: trials and chunk must be positive, got {trials}, {chunk}")
    out = copy.deepcopy(dict(simulation))
    out["trials"], out["chunk"] = chunks * TRIALS_PER_CHUNK, TRIALS_PER_CHUNK
    lines = [f"simulation.trials: {out['trials']}, chunk: {TRIALS_PER_CHUNK} (was {trials} in chunks of {chunk}: "
             f"the same {chunks} chunk job(s) per policy and number of objects, {TRIALS_PER_CHUNK} trial each)"]
    return out, lines


def header(source: str, preset: str, changes: list[str], device: str = "cpu") -> str:
    """The comment block that opens the rehearsal file: what it is, how to run it, every change."""
    option, resources = ("", "") if device == "cpu" else (f" --device {device}", " --resources gpu=1")
    lines = [
        f"REHEARSAL of {source}, written by `grasprepro rehearsal {source}{option}`: do not edit, regenerate.",
        "The same DAG (rules, wildcards, experiments, models, splits, folds, seeds, transfers, timing cases,",
        "simulation policies and chunks) on small SYNTHETIC stand-ins of the real datasets, at minimal budgets and",
        "at the real width and input size: it shows the protocol runs end to end before GPU-hours are spent on it.",
        "Every number it produces is synthetic; tables and the audit label it 'rehearsal (synthetic)' and give no verdict.",
        f"  snakemake --cores N{resources} --configfile <this file>      (results under results/{preset}/)",
        "Changes from the original:",
        *[f"  - {c}" for c in changes],
    ]
    return "".join(f"# {line}\n" for line in lines)


# --------------------------------------------------------------------------- the whole preset


def rehearsal_config(config: Mapping[str, Any], source: str, device: str = "cpu") -> Rehearsal:
    """The rehearsal of preset `config` (read from `source`, which every error names) for `device` (cpu or cuda)."""
    if device not in DEVICE_SUFFIX:
        raise GraspReproError(f"device must be one of {', '.join(DEVICE_SUFFIX)}, got {device!r}")
    if not isinstance(config, Mapping):
        raise GraspReproError(f"{source}: not a preset (a mapping of keys)")
    for key in ("preset", "datasets", "splits", "training", "experiments", "timing", "simulation"):
        if key not in config:
            raise GraspReproError(f"{_where(source, key)} missing")
    if config.get("rehearsal"):
        raise GraspReproError(f"{_where(source, 'rehearsal')}: already a rehearsal (of a preset, not of a rehearsal)")
    try:
        preset = Plan.from_config(config).preset
    except GraspReproError as error:
        raise GraspReproError(f"{source}: {error}") from None
    out = copy.deepcopy(dict(config))
    out["preset"] = f"{config['preset']}{SUFFIX}{DEVICE_SUFFIX[device]}"
    out["rehearsal"] = True
    changes = [f"preset: {out['preset']} (was {config['preset']}); rehearsal: true"]
    datasets = {}
    for index, name in enumerate(config["datasets"]):
        datasets[name], line = stand_in(preset, name, index)
        changes.append(line)
    out["datasets"] = datasets
    out["training"], lines = minimal_training(config["training"], source, device)
    changes += lines
    out["timing"], lines = minimal_timing(config["timing"], source, device)
    changes += lines
    out["simulation"], lines = minimal_simulation(config["simulation"], preset.simulation, source)
    changes += lines
    kept_batch = ", batch_size" if device == "cuda" else ""
    changes.append("kept: experiments, transfer, splits, models (each one's input_size and width_target), "
                   f"training width_mult, input_size{kept_batch} and recipe, evaluation, timing cases and targets, "
                   "simulation objects, seed and policies")
    return Rehearsal(out, source, changes, device)


def write_rehearsal(preset: str | Path, out: str | Path, device: str = "cpu") -> Rehearsal:
    """Read preset file `preset`, write its rehearsal for `device` to `out` (atomically) and return it."""
    source = str(preset)
    rehearsal = rehearsal_config(read_yaml(preset, "preset"), source, device)
    write_text_atomic(Path(out), rehearsal.text())
    return rehearsal
