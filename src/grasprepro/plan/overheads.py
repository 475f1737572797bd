"""Per-job overheads that the FLOP estimate leaves out, from the clocks a run's jobs kept of themselves.

:func:`derive_overheads` reads a jobs CSV (``grasprepro job-times``, with each job's clock,
:mod:`grasprepro.machine.jobclock`) beside the plan of the preset that run used, usually a rehearsal
(``grasprepro rehearsal``), whose job table says what each job is (:mod:`grasprepro.plan.jobs`):

* **process start**, per kind of job (:data:`START_KINDS`: training, evaluation, centre baseline, simulation chunk
  by policy kind): the median of the jobs' set-up, from the process's start to its first unit of work (the
  interpreter, the package and torch imported, inputs and checkpoints or policy loaded), as each job measured it;
* **evaluation per image**, per evaluated dataset's format, for the trained models (which it names) and for the
  centre baseline apart: the median over jobs of their scoring phase's seconds / its images;
* **simulation per trial**, per policy (the heuristic, a trained network) and number of objects: the median over
  chunks of their trials phase's seconds / its trials (each trial builds its scene and starts PyBullet);
* **data loading per training sample** (from ``grasprepro time-training``'s JSON, when given): its time to make
  one batch (crop, augmentation, target maps, on one CPU core) over the batch size. ``grasprepro cost`` sets a
  batch's time beside each step, shared among the training's loader workers (:func:`grasprepro.plan.cost.loading_wait`).
  Labelled an estimate: measured at the bench's input size and applied at every other.

CPU seconds (``cpu_s``) by default: where the run shared its cores, its wall seconds are far above them and CPU
seconds much less so. Every figure keeps its spread (lowest and highest job) and how many jobs it rests on.
:func:`write_overheads` writes the file ``grasprepro cost`` reads, with the command that wrote it.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Mapping, NamedTuple, Sequence

import numpy as np
import pandas as pd

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.plan.jobtimes import CLOCK_COLUMNS
from grasprepro.plan.plan import Plan
from grasprepro.simulation.policy_kinds import HEURISTIC, NETWORK

#: Where a figure comes from: the two labels `grasprepro cost` prints.
MEASURED = "measured on CPU"
ESTIMATE = "estimate"
#: Kinds of job whose process start is measured apart (with the simulation chunks', :func:`simulation_kind`).
TRAINING, EVALUATION, CENTRE_BASELINE = "training", "evaluation", "centre baseline"
COLUMNS = ("cpu_s", "s")
FORMAT_VERSION = 2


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

    process_start: dict[str, Figure]
    evaluation_image: dict[str, Figure]
    baseline_image: dict[str, Figure]
    trial: dict[str, dict[int, Figure]]
    loading_sample: Figure | None = None
    evaluated_models: tuple[str, ...] = ()
    provenance: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict:
        """The JSON form (number-of-object keys as strings)."""
        return {"format_version": FORMAT_VERSION, **self.provenance,
                "process_start_s": {k: asdict(v) for k, v in self.process_start.items()},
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
        return cls({k: Figure(**v) for k, v in data["process_start_s"].items()},
                   {k: Figure(**v) for k, v in data["evaluation_image_s"].items()},
                   {k: Figure(**v) for k, v in data["baseline_image_s"].items()},
                   {policy: {int(n): Figure(**f) for n, f in by_n.items()} for policy, by_n in data["trial_s"].items()},
                   None if data.get("loading_sample_s") is None else Figure(**data["loading_sample_s"]),
                   tuple(data.get("evaluated_models", ())), {k: v for k, v in data.items() if k not in keys})


# --------------------------------------------------------------------------- from the jobs' clocks


def simulation_kind(policy_kind: str) -> str:
    """The process-start kind of a simulation chunk of a policy of `policy_kind` (heuristic or network)."""
    return f"{policy_kind} chunk"


#: Every kind of job whose process start is measured apart, in the order the cost table lists them.
START_KINDS = (TRAINING, EVALUATION, CENTRE_BASELINE, simulation_kind(HEURISTIC), simulation_kind(NETWORK))


class Clock(NamedTuple):
    """One job's clock in one column (CPU or wall seconds): its set-up, its work and the units that work did."""
    set_up: float
    work: float
    units: int


Clocked = Mapping[tuple[str, str], Clock]


def clocked_jobs(jobs: pd.DataFrame, column: str) -> dict[tuple[str, str], Clock]:
    """(stage, job) -> :class:`Clock` of every job of the jobs table that kept its clock."""
    missing = [c for c in CLOCK_COLUMNS if c not in jobs.columns]
    if missing:
        raise GraspReproError(f"the jobs table has no {', '.join(missing)} column: write it with `grasprepro job-times "
                              "--clocks` from a run whose jobs kept their clocks")
    part = jobs.dropna(subset=[f"set_up_{column}", f"work_{column}", "units"])
    return {(stage, job): Clock(float(a), float(b), int(n)) for stage, job, a, b, n in
            zip(part["stage"], part["job"], part[f"set_up_{column}"], part[f"work_{column}"], part["units"])}


def _grouped(items: Sequence[tuple[Any, float]], basis: Callable[[Any, int], str]) -> dict:
    """Figures per key of (key, value) pairs; `basis(key, count)` says what each one is."""
    groups: dict[Any, list[float]] = {}
    for key, value in items:
        groups.setdefault(key, []).append(value)
    return {key: Figure.from_values(values, MEASURED, basis(key, len(values))) for key, values in sorted(groups.items())}


def _kinds(plan: Plan) -> dict[tuple[str, str], str]:
    """(stage, job) -> process-start kind of every training, evaluation and simulation job of the plan."""
    kinds = {(job.stage, job.name): TRAINING for job in plan.training_jobs()}
    kinds.update({("evaluate", job.name): EVALUATION if job.kind == "model" else CENTRE_BASELINE
                  for job in plan.evaluation_jobs()})
    kinds.update({("simulation", job.name): simulation_kind(job.kind) for job in plan.simulation_jobs()})
    return kinds


def process_start(clocked: Clocked, plan: Plan, column: str) -> dict[str, Figure]:
    """Per kind of job (:data:`START_KINDS`), the median of its jobs' set-up seconds."""
    kinds = _kinds(plan)
    items = [(kinds[key], clock.set_up) for key, clock in clocked.items() if key in kinds]
    order = {kind: i for i, kind in enumerate(START_KINDS)}
    figures = _grouped(items, lambda kind, n: f"median over {n} {kind} jobs of their set-up {column}: from the "
                                              "process's start to its first unit of work (each job's clock)")
    return dict(sorted(figures.items(), key=lambda item: order[item[0]]))


def _units(key: tuple[str, str], clocked: Clocked, expected: int, unit: str) -> int:
    """A job's units by its clock; a count other than the preset's means another preset's run: an error naming it."""
    units = clocked[key].units
    if units != expected:
        raise GraspReproError(f"job {key[0]}/{key[1]}: its clock counts {units} {unit}s, the preset {expected} "
                              "(job times of another preset?)")
    return units


def per_image(clocked: Clocked, plan: Plan, kind: str, column: str) -> dict[str, Figure]:
    """Seconds per evaluated image of `kind` (model or baseline) evaluation jobs, per evaluated dataset's format."""
    items = [(job.format, clocked[("evaluate", job.name)].work / _units(("evaluate", job.name), clocked, job.images, "image"))
             for job in plan.evaluation_jobs() if job.kind == kind and ("evaluate", job.name) in clocked]
    return _grouped(items, lambda fmt, n: f"median over {n} {kind} evaluation jobs on {fmt}-format images of their "
                                          f"scoring {column} / images (each job's clock)")


def evaluated_models(clocked: Clocked, plan: Plan) -> tuple[str, ...]:
    """The models whose evaluation jobs kept their clocks (their per-image figures stand for them)."""
    return tuple(sorted({job.model for job in plan.evaluation_jobs() if job.kind == "model" and ("evaluate", job.name) in clocked}))


def per_trial(clocked: Clocked, plan: Plan, column: str) -> dict[str, dict[int, Figure]]:
    """Seconds per trial of the simulation chunks, per policy and number of objects."""
    chunks = [job for job in plan.simulation_jobs() if ("simulation", job.name) in clocked]
    out: dict[str, dict[int, Figure]] = {}
    for policy in sorted({job.policy for job in chunks}):
        items = [(job.objects, clocked[("simulation", job.name)].work / _units(("simulation", job.name), clocked, job.trials, "trial"))
                 for job in chunks if job.policy == policy]
        out[policy] = _grouped(items, lambda n, count: f"median over {count} chunks of {policy} with {n} objects of "
                                                       f"their trials {column} / trials (each job's clock)")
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


def derive_overheads(jobs: pd.DataFrame, plan: Plan, column: str = "cpu_s",
                     loading: Figure | None = None) -> Overheads:
    """The figures from a jobs table (`grasprepro job-times --clocks`) and the plan of the preset that run used."""
    if column not in COLUMNS:
        raise GraspReproError(f"column must be one of {', '.join(COLUMNS)}, got {column!r}")
    clocked = clocked_jobs(jobs, column)
    models = per_image(clocked, plan, "model", column)
    if not models:
        raise GraspReproError(f"preset {plan.name!r}: none of its evaluation jobs kept a clock in the job times")
    return Overheads(process_start(clocked, plan, column), models, per_image(clocked, plan, "baseline", column),
                     per_trial(clocked, plan, column), loading, evaluated_models(clocked, plan))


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


def command_line(jobs_csv: str, preset: str, training_timing: str | None, column: str, note: str, out: str) -> str:
    """The command that writes this file again (what the file records as written_by)."""
    import shlex

    words = ["grasprepro", "overheads", jobs_csv, "--preset", preset]
    if training_timing:
        words += ["--training-timing", training_timing]
    words += ["--column", column] + (["--note", note] if note else []) + ["--out", out]
    return shlex.join(words)


def overheads_from_run(jobs_csv: str, preset: str, training_timing: str | None, column: str, note: str,
                       out: str) -> list[str]:
    """``grasprepro overheads``: the figures of a run's jobs CSV and the preset it used, written to `out` with the
    command that writes them again; the lines that say what they are."""
    import dataclasses

    from grasprepro.yamlfile import read_yaml

    config = read_yaml(preset, "preset")
    loading = None
    if training_timing:
        with open(training_timing, encoding="utf-8") as handle:
            loading = loading_from_training_timing(json.load(handle), training_timing)
    overheads = derive_overheads(pd.read_csv(jobs_csv), Plan.from_config(config), column, loading)
    provenance = {"written_by": command_line(jobs_csv, preset, training_timing, column, note, out), "jobs_csv": jobs_csv,
                  "preset": preset, "preset_name": config.get("preset"), "training_timing": training_timing,
                  "column": column, "note": note}
    overheads = dataclasses.replace(overheads, provenance=provenance)
    write_overheads(overheads, out)
    lines = ["process start: " + ", ".join(f"{k} {f.seconds:.2f} s ({f.jobs} jobs)" for k, f in overheads.process_start.items())]
    for title, figures in (("evaluation", overheads.evaluation_image), ("centre baseline", overheads.baseline_image)):
        lines.append(f"{title} per image: " + ", ".join(f"{k} {f.seconds:.2f} s ({f.jobs} jobs)" for k, f in figures.items()))
    for policy, by_n in overheads.trial.items():
        lines.append(f"simulation per trial, {policy}: " + ", ".join(f"{n} objects {f.seconds:.2f} s" for n, f in by_n.items()))
    if loading is not None:
        lines.append(f"data loading per training sample {loading.seconds * 1000:.2f} ms ({loading.source})")
    lines.append(f"wrote {out}")
    return lines
