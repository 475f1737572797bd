"""What a preset costs before it starts: its trainings, an estimate of their GPU-hours from FLOPs, and the overheads.

The estimate counts the training steps only (forward and backward ≈ 3 × the forward FLOPs of
the network at the preset's input size and width, per sample, for epochs × batches × batch
size samples) and divides by an assumed sustained throughput. It is an estimate, stated as
one. :func:`cost_terms` sets beside it what comes on top, from per-unit figures measured on a
CPU (:mod:`grasprepro.plan.overheads`): a process start per job (by its kind), the data loading the GPU waits for
(:func:`loading_wait`), each evaluated image and each simulation trial. Each term says where its figure comes from.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

from grasprepro import GraspReproError
from grasprepro.models.flops import ASSUMED_TFLOPS, training_gflop
from grasprepro.plan.overheads import (
    CENTRE_BASELINE,
    ESTIMATE,
    EVALUATION,
    MEASURED,
    TRAINING,
    Figure,
    Overheads,
    simulation_kind,
)
from grasprepro.plan.plan import EvaluationJob, Plan, SimulationJob
from grasprepro.simulation.policy_kinds import NETWORK, policy_kind


@dataclass(frozen=True)
class PresetCost:
    preset: str
    trainings: int
    training_pflop: float
    gpu_hours: float
    per_model: dict[str, int]
    model_hours: dict[str, float]  # the GPU-hours of each model's trainings, summed


def preset_cost(plan: Plan, tflops: float = ASSUMED_TFLOPS) -> PresetCost:
    """The preset's trainings and the GPU-hours of their training steps at `tflops` sustained (an estimate)."""
    preset = plan.preset
    samples = preset.training.samples
    total, per_model, model_flops = 0.0, {}, {}
    for run in preset.runs:
        model = preset.models[run.model]
        flops = training_gflop(model.spec, model.input_size) * 1e9 * samples
        total += flops
        per_model[run.model] = per_model.get(run.model, 0) + 1
        model_flops[run.model] = model_flops.get(run.model, 0.0) + flops
    hours = {model: flops / (tflops * 1e12) / 3600 for model, flops in model_flops.items()}
    return PresetCost(preset.name, len(preset.runs), total / 1e15, total / (tflops * 1e12) / 3600, per_model, hours)


# --------------------------------------------------------------------------- beside the FLOP estimate

#: The overheads file `grasprepro overheads` wrote from the paper-core rehearsal's job times.
DEFAULT_OVERHEADS = "docs/rehearsal/overheads.json"
#: What each term's work runs on.
GPU, CPU, CPU_GPU_WAITS = "GPU", "CPU", "CPU, GPU waits"
#: Why the data-loading figure is an estimate (its basis in the overheads file says more).
LOADING_REASON = "time-training's batch time at one input size"
#: What the terms leave out.
NOT_COUNTED = ("each epoch's validation inside the trainings", "the timing jobs' repeats",
               "fetching, converting and recording the datasets", "the tables")


@dataclass(frozen=True)
class CostTerm:
    """One line of a preset's cost: what is counted, how many of what, seconds each, hours, where, and its label."""

    term: str
    count: int
    unit: str
    seconds_each: float
    hours: float
    runs_on: str
    source: str


def _label(figures: list[tuple[Figure, str]], where: str) -> str:
    """`measured on CPU (<file>)` when every figure was measured and used as measured, else `estimate (why, <file>)`."""
    reasons = list(dict.fromkeys(part for _, reason in figures for part in reason.split("; ") if part))
    if not reasons and all(figure.source == MEASURED for figure, _ in figures):
        return f"{MEASURED} ({where})"
    return f"{ESTIMATE} ({', '.join([*reasons, where])})"


def _term(term: str, unit: str, runs_on: str, parts: list[tuple[int, Figure, str]], where: str) -> CostTerm:
    """A term summed over (count, figure, reason-if-an-estimate) parts."""
    count = sum(n for n, _, _ in parts)
    seconds = sum(n * figure.seconds for n, figure, _ in parts)
    return CostTerm(term, count, unit, seconds / count if count else 0.0, seconds / 3600, runs_on,
                    _label([(figure, reason) for _, figure, reason in parts], where))


def _model_reason(model: str | None, measured: tuple[str, ...]) -> str:
    """Why an evaluation of `model` is an estimate: no job of it was measured ('' when one was, or for a baseline)."""
    if model is None or not measured or model in measured:
        return ""
    return f"models other than {' and '.join(measured)} as those"


#: Checkpoints an evaluation job scores on each image: best.pt and last.pt (the evaluate rule's inputs).
SCORED_CHECKPOINTS = 2
#: Why an evaluation's per-image figure is scaled, and so an estimate: a rehearsal trains one epoch, so its best and
#: last checkpoints are the same weights, which an evaluation scores once (grasprepro.evaluate.scoring.scoring_twins).
CHECKPOINTS_REASON = f"{SCORED_CHECKPOINTS} checkpoints an image, a rehearsal's figure of 1 (its best is its last)"


def _every_checkpoint(figure: Figure, reason: str) -> tuple[Figure, str]:
    """A rehearsal's per-image figure for an evaluation that scores :data:`SCORED_CHECKPOINTS` checkpoints apart."""
    scaled = replace(figure, seconds=figure.seconds * SCORED_CHECKPOINTS)
    return scaled, "; ".join(filter(None, [reason, CHECKPOINTS_REASON]))


def _image_figure(figures: dict[str, Figure], fmt: str, reason: str = "") -> tuple[Figure, str]:
    """The figure of format `fmt`, else the largest measured one (an estimate); `reason`: why it is one already."""
    if not figures:
        raise GraspReproError("the overheads file holds no per-image figure of this kind of evaluation")
    if fmt in figures:
        return figures[fmt], reason
    largest = max(figures, key=lambda k: figures[k].seconds)
    return figures[largest], "; ".join(filter(None, [reason, f"no {fmt}-format job measured: as {largest}"]))


def _trial_figure(trial: dict[str, dict[int, Figure]], policy: str, objects: int) -> tuple[Figure, str]:
    """The figure of `policy` at `objects`; else a measured policy of the same kind, at the nearest number of objects."""
    reason = ""
    measured = policy
    if policy not in trial:
        same = [p for p in trial if policy_kind(p) == policy_kind(policy)]
        if not same:
            raise GraspReproError(f"no simulation job of a {policy_kind(policy)} policy measured (for {policy!r})")
        measured = same[0]
        reason = f"{policy} as {measured}"
    by_n = trial[measured]
    nearest = min(by_n, key=lambda n: (abs(n - objects), n))
    if nearest != objects:
        reason = "; ".join(filter(None, [reason, f"{objects} objects as {nearest}"]))
    return by_n[nearest], reason


#: Why the timing jobs' process start is an estimate.
TIMING_START_REASON = f"timing jobs' start as an {EVALUATION}'s"


def _start_figure(starts: Mapping[str, Figure], kind: str) -> Figure:
    """The process start of jobs of `kind`; an overheads file that measured none is an error naming it."""
    if kind not in starts:
        raise GraspReproError(f"the overheads file measured no {kind} job's process start (it has {', '.join(starts)})")
    return starts[kind]


def start_parts(plan: Plan, trainings: int, evaluations: list[EvaluationJob], chunks: list[SimulationJob],
                starts: Mapping[str, Figure]) -> list[tuple[str, int, tuple[Figure, str]]]:
    """(kind, jobs, (figure, reason if an estimate)) of every kind of job the preset has, timing jobs last."""
    counts = {TRAINING: trainings, EVALUATION: sum(job.kind == "model" for job in evaluations),
              CENTRE_BASELINE: sum(job.kind == "baseline" for job in evaluations)}
    for job in chunks:
        counts[simulation_kind(job.kind)] = counts.get(simulation_kind(job.kind), 0) + 1
    parts = [(kind, n, (_start_figure(starts, kind), "")) for kind, n in counts.items() if n]
    timing = len(plan.rule("time_inference").jobs)
    if timing:
        parts.append(("timing", timing, (_start_figure(starts, EVALUATION), TIMING_START_REASON)))
    return parts

def loading_wait(batch_s: float, workers: int, step_s: float) -> float:
    """Seconds a step waits for its batch: with `workers` processes making batches of `batch_s` seconds each beside
    steps of `step_s`, max(0, batch_s / workers - step_s); without workers the batch is made between two steps, all of
    it waited for."""
    if workers < 0 or batch_s < 0 or step_s < 0:
        raise GraspReproError(f"loading_wait: expected counts and seconds of 0 or more, got {batch_s}, {workers}, {step_s}")
    return batch_s if workers == 0 else max(0.0, batch_s / workers - step_s)


def loading_term(plan: Plan, cost: PresetCost, sample: Figure, where: str) -> CostTerm:
    """The data loading the GPU waits for, a step at a time (:func:`loading_wait`): the batch time is `sample`'s
    seconds x the batch size on one core, the workers those of a training job of the preset (granted its threads),
    the step time that of the FLOP estimate for each model's trainings."""
    training = plan.preset.training
    steps = training.steps
    batch_s, workers = sample.seconds * training.batch_size, training.loader_workers(training.resources["threads"])
    step_s = {model: cost.model_hours[model] * 3600 / (n * steps) for model, n in cost.per_model.items()}
    if workers == 0:
        how = f"a batch's {batch_s:.4g} s a step, made between two steps (no loader workers)"
    else:
        low, high = min(step_s.values()), max(step_s.values())
        shown = f"{low:.4g}" if f"{low:.4g}" == f"{high:.4g}" else f"{low:.4g}-{high:.4g}"
        how = (f"max(0, a batch's {batch_s:.4g} s / {workers} loader workers - a step's {shown} s of the FLOP estimate) "
               "a step")
    parts = [(n * steps, replace(sample, seconds=loading_wait(batch_s, workers, step_s[model])), f"{how}; {LOADING_REASON}")
             for model, n in cost.per_model.items()]
    return _term("data loading", "step", CPU_GPU_WAITS, parts, where)


def cost_terms(plan: Plan, cost: PresetCost, overheads: Overheads, where: str,
               tflops: float = ASSUMED_TFLOPS) -> list[CostTerm]:
    """The FLOP estimate's training steps, then each overhead on top of them (`where`: the overheads file's name)."""
    trainings = cost.trainings
    terms = [CostTerm("training steps", trainings, "training", cost.gpu_hours * 3600 / max(trainings, 1), cost.gpu_hours,
                      GPU, f"{ESTIMATE} (FLOPs at {tflops:g} TFLOP/s)")]
    evaluations, chunks = plan.evaluation_jobs(), plan.simulation_jobs()
    for kind, count, (figure, reason) in start_parts(plan, trainings, evaluations, chunks, overheads.process_start):
        terms.append(_term(f"process start ({kind})", "job", CPU, [(count, figure, reason)], where))
    if overheads.loading_sample is not None:
        terms.append(loading_term(plan, cost, overheads.loading_sample, where))
    for kind, figures in (("model", overheads.evaluation_image), ("baseline", overheads.baseline_image)):
        parts = [(job.images, *_image_figure(figures, job.format, _model_reason(job.model, overheads.evaluated_models)))
                 for job in evaluations if job.kind == kind]
        if kind == "model":
            parts = [(n, *_every_checkpoint(figure, reason)) for n, figure, reason in parts]
        terms.append(_term("evaluation" if kind == "model" else "centre baseline", "image", CPU, parts, where))
    for policy in dict.fromkeys(job.policy for job in chunks):
        parts = [(job.trials, *_trial_figure(overheads.trial, policy, job.objects)) for job in chunks if job.policy == policy]
        suffix = ", network" if policy_kind(policy) == NETWORK else ""
        terms.append(_term(f"simulation ({policy}{suffix})", "trial", CPU, parts, where))
    return terms


def cost_report(preset_files: list[str], tflops: float = ASSUMED_TFLOPS, overheads_file: str | None = DEFAULT_OVERHEADS) -> list[str]:
    """``grasprepro cost``: each preset's trainings and the GPU-hours of their steps, then (with `overheads_file`) the
    table of terms beside the FLOP estimate."""
    from grasprepro.plan.overheads import read_overheads
    from grasprepro.plan.trace import validate_preset
    from grasprepro.yamlfile import read_yaml

    overheads = None if overheads_file is None else read_overheads(overheads_file)
    plans = []
    for path in preset_files:
        config = read_yaml(path, "preset")
        validate_preset(config, path)
        plans.append(Plan.from_config(config))
    costs = [preset_cost(plan, tflops) for plan in plans]
    lines = [f"{'preset':12s} {'trainings':>9s} {'PFLOP':>9s} {'GPU-hours (est.)':>17s}  per model"]
    for cost in costs:
        models = ", ".join(f"{k} {v}" for k, v in sorted(cost.per_model.items()))
        lines.append(f"{cost.preset:12s} {cost.trainings:9d} {cost.training_pflop:9.1f} {cost.gpu_hours:17.1f}  {models}")
    lines.append(f"estimate: training steps only (3 x forward FLOPs per sample) at {tflops:g} TFLOP/s sustained; "
                 "data loading, validation, evaluation, timing and simulation come on top")
    if overheads is not None:
        lines += ["", *overhead_lines(plans, costs, overheads, overheads_file, tflops)]
    return lines


def overhead_lines(plans: list[Plan], costs: list[PresetCost], overheads: Overheads, where: str,
                   tflops: float) -> list[str]:
    """The table of terms per preset (the FLOP estimate first), their sums, and what they leave out."""
    provenance = overheads.provenance
    lines = [f"beside the FLOP estimate: overheads per job, image, sample and trial from {where} "
             f"({provenance.get('column', '?')} of the {provenance.get('preset_name', '?')} jobs in "
             f"{provenance.get('jobs_csv', '?')}; {provenance.get('note') or 'no note on the machine'})",
             f"{'preset':12s} {'term':36s} {'count':>10s} {'unit':8s} {'s each':>8s} {'hours':>8s}  {'on':15s} source"]
    for plan, cost in zip(plans, costs):
        terms = cost_terms(plan, cost, overheads, where, tflops)
        for t in terms:
            each = f"{t.seconds_each:8.4f}" if t.seconds_each < 1 else f"{t.seconds_each:8.1f}"
            lines.append(f"{cost.preset:12s} {t.term:36s} {t.count:10d} {t.unit:8s} {each} {t.hours:8.1f}  {t.runs_on:15s} {t.source}")
        gpu = sum(t.hours for t in terms if t.runs_on == GPU)
        waits = sum(t.hours for t in terms if t.runs_on not in (GPU, CPU))
        cpu = sum(t.hours for t in terms if t.runs_on == CPU)
        lines.append(f"{cost.preset:12s} {'total':36s} {'':10s} {'':8s} {'':8s} {gpu + waits + cpu:8.1f}  "
                     f"GPU jobs {gpu + waits:.1f} (steps {gpu:.1f} + the GPU waiting on data loading {waits:.1f}) "
                     f"+ CPU jobs {cpu:.1f} core-hours")
    lines.append("not counted: " + "; ".join(NOT_COUNTED))
    lines.append("process start, per image and per trial: each job's own clock, its set-up (to its first unit of work) "
                 "apart from its images or trials; each figure's basis and spread: " + where)
    return lines
