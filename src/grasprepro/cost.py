"""What a preset costs before it starts: its trainings and an estimate of their GPU-hours from FLOPs.

The estimate counts the training steps only (forward and backward ≈ 3 × the forward FLOPs of
the network at the preset's input size and width, per sample, for epochs × batches × batch
size samples) and divides by an assumed sustained throughput. It is an estimate, stated as
one: data loading and augmentation on the CPU, validation after each epoch, evaluation,
timing and simulation come on top (the public GR-ConvNet loader is CPU-bound).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Mapping

import torch

from grasprepro.models.spec import ModelSpec

#: The assumed sustained training throughput: 40% of an NVIDIA A100's 19.5 TFLOP/s (float32).
ASSUMED_TFLOPS = 7.8
BACKWARD_FACTOR = 3.0


@lru_cache(maxsize=None)
def forward_gflop(spec: ModelSpec, input_size: int) -> float:
    """GFLOP of one forward pass at `input_size` (torch's flop counter on the meta device)."""
    from torch.utils.flop_counter import FlopCounterMode

    model = spec.build().to("meta").eval()
    channels = 1 if spec.channels == "depth" else 4
    with FlopCounterMode(display=False) as counter, torch.no_grad():
        model(torch.empty(1, channels, input_size, input_size, device="meta"))
    return counter.get_total_flops() / 1e9


@dataclass(frozen=True)
class PresetCost:
    preset: str
    trainings: int
    training_pflop: float
    gpu_hours: float
    per_model: dict[str, int]


def training_runs(config: Mapping[str, Any]) -> list[tuple[str, str, str, int, int]]:
    """(dataset, split, model, fold, seed) of every training the config asks for (as the workflow lists them)."""
    runs = set()
    for exp in config["experiments"]:
        runs |= set(itertools.product([exp["dataset"]], exp["splits"], exp["models"], exp["folds"], exp["seeds"]))
    for exp in config.get("transfer", []):
        runs |= set(itertools.product([exp["train_dataset"]], [exp["split"]], exp["models"], exp["folds"], exp["seeds"]))
    return sorted(runs)


def preset_cost(config: Mapping[str, Any], tflops: float = ASSUMED_TFLOPS) -> PresetCost:
    training = config["training"]
    samples = training["epochs"] * training["batches_per_epoch"] * training["batch_size"]
    runs = training_runs(config)
    total, per_model = 0.0, {}
    for _, _, model, _, _ in runs:
        spec = ModelSpec.from_config(config["models"][model], training["width_mult"], f"models.{model}")
        input_size = config["models"][model].get("input_size", training["input_size"])  # a model entry may set its own
        total += BACKWARD_FACTOR * forward_gflop(spec, input_size) * 1e9 * samples
        per_model[model] = per_model.get(model, 0) + 1
    return PresetCost(config["preset"], len(runs), total / 1e15, total / (tflops * 1e12) / 3600, per_model)
