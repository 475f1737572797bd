"""Per-job overheads that the FLOP estimate leaves out, derived from a run's measured job times.

:func:`derive_overheads` reads a jobs CSV (``grasprepro job-times``) beside the preset that run used, usually a
rehearsal (``grasprepro rehearsal``), which fixes every job's images and trials (:mod:`grasprepro.preset_jobs`):

* **process start**: the median seconds of the jobs that do little beyond starting up, importing the package
  and torch and reading a few files (the stages in :data:`START_STAGES`: dataset records, splits);
* **evaluation per image**, per evaluated dataset's format, for the trained models (which it names) and for
  the centre baseline apart: the median over jobs of (job - process start) / images. A rehearsal scores 2-4 images a job,
  so the figure carries the job's own set-up (loading both checkpoints) too: an upper bound;
* **simulation per trial**, per policy (the heuristic, a trained network) and number of objects: the median over
  chunks of (job - process start) / trials. With one trial a chunk it carries the chunk's set-up (the policy
  loaded, PyBullet started): an upper bound for chunks of several trials;
* **data loading per training sample** (from ``grasprepro time-training``'s JSON, when given): its time to make
  one batch (crop, augmentation, target maps, on the CPU) over the batch size. The training loop makes each
  batch between two steps, so on a GPU the device waits that long. Labelled an estimate: measured at the
  bench's input size and applied at every other.

CPU seconds (``cpu_s``) by default: where the run shared its cores, its wall seconds are far above them and CPU
seconds much less so. Every figure keeps its spread (lowest and highest job) and how many jobs it rests on.
:func:`write_overheads` writes the file ``grasprepro cost`` reads, with the command that wrote it.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.preset_jobs import evaluation_jobs, simulation_jobs

#: Where a figure comes from: the two labels `grasprepro cost` prints.
MEASURED = "measured on CPU"
ESTIMATE = "estimate"
#: Stages whose jobs do little beyond starting up (`grasprepro dataset-record`, `grasprepro splits`).
START_STAGES = ("datasets", "splits")
COLUMNS = ("cpu_s", "s")
FORMAT_VERSION = 1


@dataclass(frozen=True)
class Figure:
    """Seconds per unit, the jobs it rests on with their lowest and highest value, its label and what it is."""

    seconds: float
    jobs: int
    low: float
    high: float
    source: str
    basis: str

    @classmethod
    def from_values(cls, values: Sequence[float], source: str, basis: str) -> "Figure":
        """The median of `values` (never below 0), with their count and range."""
        values = np.asarray(values, dtype=float)
        return cls(_round(max(0.0, float(np.median(values)))), len(values), _round(values.min()), _round(values.max()),
                   source, basis)


def _round(value: float) -> float:
    """Six significant digits (the job times have two decimals)."""
    return float(f"{float(value):.6g}")


@dataclass(frozen=True)
class Overheads:
    """The figures of one run, and where they come from (the command, its inputs, a note on the machine)."""

    process_start: Figure
    evaluation_image: dict[str, Figure]
    baseline_image: dict[str, Figure]
    trial: dict[str, dict[int, Figure]]
    loading_sample: Figure | None = None
    evaluated_models: tuple[str, ...] = ()
    provenance: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict:
        """The JSON form (number-of-object keys as strings)."""
        return {"format_version": FORMAT_VERSION, **self.provenance,
                "process_start_s": asdict(self.process_start),
                "evaluation_image_s": {k: asdict(v) for k, v in self.evaluation_image.items()},
                "baseline_image_s": {k: asdict(v) for k, v in self.baseline_image.items()},
                "trial_s": {policy: {str(n): asdict(f) for n, f in by_n.items()} for policy, by_n in self.trial.items()},
                "loading_sample_s": None if self.loading_sample is None else asdict(self.loading_sample),
                "evaluated_models": list(self.evaluated_models)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Overheads":
        """Read the JSON form back."""
        keys = {"format_version", "process_start_s", "evaluation_image_s", "baseline_image_s", "trial_s", "loading_sample_s",
                "evaluated_models"}
        return cls(Figure(**data["process_start_s"]),
                   {k: Figure(**v) for k, v in data["evaluation_image_s"].items()},
                   {k: Figure(**v) for k, v in data["baseline_image_s"].items()},
                   {policy: {int(n): Figure(**f) for n, f in by_n.items()} for policy, by_n in data["trial_s"].items()},
                   None if data.get("loading_sample_s") is None else Figure(**data["loading_sample_s"]),
                   tuple(data.get("evaluated_models", ())), {k: v for k, v in data.items() if k not in keys})


# --------------------------------------------------------------------------- from job times


def _seconds(jobs: pd.DataFrame, stage: str, column: str) -> dict[str, float]:
    """Job name -> seconds of the stage's jobs."""
    part = jobs[jobs["stage"] == stage]
    return dict(zip(part["job"], part[column].astype(float)))


def process_start(jobs: pd.DataFrame, column: str = "cpu_s") -> Figure:
    """The median seconds of the START_STAGES jobs."""
    values = jobs.loc[jobs["stage"].isin(START_STAGES), column].astype(float).dropna()
    if values.empty:
        raise GraspReproError(f"no job of the stages {', '.join(START_STAGES)}: the process start cannot be measured")
    return Figure.from_values(values, MEASURED, f"median {column} of the {', '.join(START_STAGES)} jobs")


def _grouped(items: Sequence[tuple[Any, float]], basis: Callable[[Any, int], str]) -> dict:
    """Figures per key of (key, value) pairs; `basis(key, count)` says what each one is."""
    groups: dict[Any, list[float]] = {}
    for key, value in items:
        groups.setdefault(key, []).append(value)
    return {key: Figure.from_values(values, MEASURED, basis(key, len(values))) for key, values in sorted(groups.items())}


def per_image(jobs: pd.DataFrame, config: Mapping[str, Any], kind: str, start: float, column: str = "cpu_s") -> dict[str, Figure]:
    """Seconds per evaluated image of `kind` (model or baseline) evaluation jobs, per evaluated dataset's format."""
    seconds = _seconds(jobs, "evaluate", column)
    items = [(job.format, (seconds[job.name] - start) / job.images)
             for job in evaluation_jobs(config) if job.kind == kind and job.name in seconds]
    return _grouped(items, lambda fmt, n: f"median over {n} {kind} evaluation jobs on {fmt}-format images of "
                                          f"({column} - process start) / images")


def evaluated_models(jobs: pd.DataFrame, config: Mapping[str, Any]) -> tuple[str, ...]:
    """The models whose evaluation jobs are in the job times (their per-image figures stand for them)."""
    seconds = _seconds(jobs, "evaluate", "s")
    return tuple(sorted({job.model for job in evaluation_jobs(config) if job.kind == "model" and job.name in seconds}))


def per_trial(jobs: pd.DataFrame, config: Mapping[str, Any], start: float, column: str = "cpu_s") -> dict[str, dict[int, Figure]]:
    """Seconds per trial of the simulation chunks, per policy and number of objects."""
    seconds = _seconds(jobs, "simulation", column)
    chunks = [job for job in simulation_jobs(config) if job.name in seconds]
    out: dict[str, dict[int, Figure]] = {}
    for policy in sorted({job.policy for job in chunks}):
        items = [(job.objects, (seconds[job.name] - start) / job.trials) for job in chunks if job.policy == policy]
        out[policy] = _grouped(items, lambda n, count: f"median over {count} chunks of {policy} with {n} objects of "
                                                       f"({column} - process start) / trials")
    return out


def loading_from_training_timing(result: Mapping[str, Any], source: str) -> Figure:
    """Seconds to make one training sample: time-training's batch time over its batch size (its first timed row)."""
    rows = [row for row in result.get("rows", []) if "batch_s_per_step" in row]
    if not rows:
        raise GraspReproError(f"{source}: no row with batch_s_per_step (a time-training JSON of this version?)")
    seconds = _round(float(rows[0]["batch_s_per_step"]) / int(result["batch_size"]))
    return Figure(seconds, 1, seconds, seconds, ESTIMATE,
                  f"time-training's median time to make a batch of {result['batch_size']} ({result['dataset']}, "
                  f"input {result['input_size']}, {result.get('cpu', 'CPU')}) / batch size, in {source}; "
                  "applied at every input size")


def derive_overheads(jobs: pd.DataFrame, config: Mapping[str, Any], column: str = "cpu_s",
                     loading: Figure | None = None) -> Overheads:
    """The figures from a jobs table (`grasprepro job-times`) and the preset that run used."""
    if column not in COLUMNS:
        raise GraspReproError(f"column must be one of {', '.join(COLUMNS)}, got {column!r}")
    start = process_start(jobs, column)
    models = per_image(jobs, config, "model", start.seconds, column)
    if not models:
        raise GraspReproError(f"preset {config.get('preset')!r}: none of its evaluation jobs is in the job times")
    return Overheads(start, models, per_image(jobs, config, "baseline", start.seconds, column),
                     per_trial(jobs, config, start.seconds, column), loading, evaluated_models(jobs, config))


# --------------------------------------------------------------------------- the file


def write_overheads(overheads: Overheads, path: str | os.PathLike) -> None:
    """Write the figures as JSON (atomically)."""
    write_text_atomic(path, json.dumps(overheads.as_dict(), indent=2) + "\n")


def read_overheads(path: str | os.PathLike) -> Overheads:
    """Read a file :func:`write_overheads` wrote."""
    try:
        data = json.loads(open(path, encoding="utf-8").read())
    except FileNotFoundError:
        raise GraspReproError(f"{path}: no overheads file (write one with `grasprepro overheads`)") from None
    if data.get("format_version") != FORMAT_VERSION:
        raise GraspReproError(f"{path}: format_version {data.get('format_version')!r}, expected {FORMAT_VERSION}")
    return Overheads.from_dict(data)
