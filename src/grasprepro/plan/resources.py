"""What the jobs ask the scheduler for: a training's device and loader workers, the precision rule's and the
evaluation rules' resources (the one owner of these figures; the plan, :mod:`grasprepro.plan.jobs`, applies them).

The config's optional ``evaluation.resources`` block has an entry per rule, ``evaluate`` (a training run's
best and last checkpoints under every protocol) and ``baseline`` (the centre grasp), each with:

* ``mem_mb``: the job's memory. Neither job's memory grows with its images: both read one batch of images
  at a time (:mod:`grasprepro.evaluate.scoring`, ``grasprepro baseline``);
* ``runtime``: minutes for everything but the images (start-up, loading the checkpoints, writing);
* ``s_per_image``: seconds per image the job reads, an allowance set from measured figures
  (``docs/rehearsal/overheads.json``, CPU seconds per image per evaluated format).

The runtime asked for is ``runtime + ceil(images x s_per_image / 60)`` minutes. An evaluation reads the
images it scores (:meth:`grasprepro.plan.preset.Preset.evaluated_images`: the fold's val and test parts, or every
image of another dataset); the baseline reads those and the fold's training images (its opening is their
median). A rule the block leaves out, or a key an entry leaves out, gets :data:`DEFAULTS` (``s_per_image``
0: the fixed runtime the rules asked for before).
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping

from grasprepro import GraspReproError
from grasprepro.models.bf16 import BF16_AUTO


def training_device(resources: Mapping[str, Any]) -> str:
    """The device a preset's trainings run on: ``cuda`` where ``training.resources.gpu`` asks for a GPU, else ``cpu``
    (never chosen by what the machine has: a GPU preset on a node without one is an error, not a CPU run)."""
    gpus = resources["gpu"]
    if isinstance(gpus, bool) or not isinstance(gpus, int) or gpus < 0:
        raise GraspReproError(f"config: training.resources.gpu: expected a count of GPUs (0 or more), got {gpus!r}")
    return "cuda" if gpus > 0 else "cpu"


def precision_resources(bf16: Any, resources: Mapping[str, Any]) -> dict[str, int]:
    """What the ``precision`` rule asks for, from ``training.bf16`` and ``training.resources``: with ``auto`` it times
    training steps, so it asks for a training job's threads, GPU and memory (it runs on a node like the trainings'),
    for at most 30 minutes; a forced
    ``true`` | ``false`` is written without timing: one thread, no GPU, 1000 MB, 10 minutes."""
    if bf16 != BF16_AUTO:
        return {"threads": 1, "gpu": 0, "mem_mb": 1000, "runtime": 10}
    return {"threads": resources["threads"], "gpu": resources["gpu"], "mem_mb": resources["mem_mb"],
            "runtime": min(30, resources["runtime"])}


#: ``training.loader_workers`` when the config leaves it out: the job's threads less the one of its main process.
AUTO_WORKERS = "auto"


def loader_workers(setting: Any, threads: int) -> int:
    """The worker processes that make a training's batches (``grasprepro train --workers``): `setting`, the config's
    ``training.loader_workers`` (a count, or ``auto``: the job's `threads` less one, at least 0)."""
    if setting == AUTO_WORKERS:
        return max(0, int(threads) - 1)
    if isinstance(setting, bool) or not isinstance(setting, int) or setting < 0:
        raise GraspReproError(f"config: training.loader_workers: expected {AUTO_WORKERS!r} or a count (0 or more), "
                              f"got {setting!r}")
    return setting


def main_threads(threads: int, workers: int) -> int:
    """torch's threads in a training's main process (``grasprepro train --threads``): the job's `threads` that its
    `workers` leave, at least 1 (``auto`` workers leave it one: the main process feeds the steps, the workers the
    batches)."""
    return max(1, int(threads) - int(workers))


#: Each rule's allowance when the config's evaluation.resources block does not set it.
DEFAULTS: dict[str, dict[str, float]] = {
    "evaluate": {"mem_mb": 2000, "runtime": 30, "s_per_image": 0.0},
    "baseline": {"mem_mb": 2000, "runtime": 10, "s_per_image": 0.0},
}
#: The key of the evaluation block that holds the scheduler's allowances (not part of the metric).
RESOURCES_KEY = "resources"
#: The rules the block may name, and the keys of each entry.
RULES = tuple(DEFAULTS)
KEYS = ("mem_mb", "runtime", "s_per_image")


def allowance(block: Mapping[str, Any] | None, rule: str) -> dict[str, float]:
    """The rule's ``mem_mb``, ``runtime`` and ``s_per_image``: the block's entry over :data:`DEFAULTS` (the config
    schema has checked the block's rules, keys and ranges; tests/models/test_model_vocabularies.py ties it to RULES and KEYS)."""
    if rule not in DEFAULTS:
        raise GraspReproError(f"evaluation resources: unknown rule {rule!r}; expected one of {list(RULES)}")
    return {**DEFAULTS[rule], **((block or {}).get(rule) or {})}


def job_resources(block: Mapping[str, Any] | None, rule: str, images: int) -> dict[str, int]:
    """``mem_mb`` and ``runtime`` (minutes) of one job of `rule` (``evaluate`` or ``baseline``) that reads `images`
    images; `block` is the config's ``evaluation.resources`` (None when absent)."""
    values = allowance(block, rule)
    seconds = int(images) * float(values["s_per_image"])
    return {"mem_mb": int(values["mem_mb"]), "runtime": int(values["runtime"]) + math.ceil(seconds / 60)}


def metric_keys(evaluation_keys: Iterable[str]) -> list[str]:
    """The keys of an evaluation block that the commands parse as the metric and its protocols
    (:class:`grasprepro.evaluate.evaluation.MetricSettings`): all but the scheduler's :data:`RESOURCES_KEY`."""
    return [key for key in evaluation_keys if key != RESOURCES_KEY]
