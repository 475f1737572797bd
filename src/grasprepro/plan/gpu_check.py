"""One GPU, one script (``scripts/gpu-check.sh``): what a user with one CUDA GPU runs first, before any GPU-hour.

Three parts, each made of this package's own commands and the workflow, run one after another:

1. **rehearsal on CUDA**: ``grasprepro rehearsal PRESET --device cuda``, then Snakemake with one GPU
   (``--resources gpu=1``, every job forced), then ``grasprepro job-times`` on its benchmark files and its jobs'
   own clocks (set-up apart from images, trials and epochs, :mod:`grasprepro.machine.jobclock`);
2. **timing bench on CUDA**, for every (dataset, model) timing case of the preset at its full width and input size:
   ``grasprepro time-inference --device cuda`` times the kernel with CUDA events, the whole pipeline and the
   re-implemented public evaluation loop, at the preset's repeats;
3. **one timed epoch of full-size training, with 0 and with 3 loader workers**: the CUDA rehearsal's first training
   of one model, with the preset's batches per epoch (its own preset per number of workers,
   ``<preset>-epoch-cuda-w<N>``; Snakemake's benchmark file gives its time, the job's clock its epoch), set beside
   the FLOP estimate of one epoch (:mod:`grasprepro.plan.cost`). While each runs, the GPU's utilisation is sampled
   every :data:`SAMPLE_MS` ms (:func:`utilisation_command`: ``nvidia-smi`` in its loop), and the report gives it
   over the epoch (:func:`epoch_window`, from the job's clock).

:func:`run_check` writes one Markdown report that names the GPU. A part counts as run only when every command of
it exited 0 and every file it should write is there; otherwise it failed, and says why. Without CUDA the report
says so, with the reason, skips every part (none is run, none is reported as run) and lists the commands each
would have run.
"""

from __future__ import annotations

import copy
import datetime as dt
import io
import json
import math
import shlex
import subprocess
import sys
import time
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Callable, ContextManager, Iterator, Mapping, Sequence

import pandas as pd
import yaml

from grasprepro import GraspReproError, layout
from grasprepro.atomic import write_text_atomic
from grasprepro.layout import CLAIMS_FILE, CLOCK_SUFFIX
from grasprepro.machine.jobclock import phase, read_clock
from grasprepro.models.flops import ASSUMED_TFLOPS, training_gflop
from grasprepro.plan.plan import Plan
from grasprepro.plan.rehearsal import rehearsal_config
from grasprepro.yamlfile import read_yaml

RAN, FAILED, SKIPPED = "ran", "failed", "skipped"
REPORT = "gpu-check.md"
EPOCH_SUFFIX = "-epoch-cuda"
#: The numbers of loader workers the timed epoch runs with (training.loader_workers of each epoch preset).
EPOCH_WORKERS = (0, 3)
#: Milliseconds between two samples of the GPU's utilisation.
SAMPLE_MS = 500

#: Runs one command (argv) with its output going to a log; returns the exit status.
Runner = Callable[[list[str], IO[str]], int]
#: Samples the GPU's utilisation into a file while the commands inside it run.
Sampler = Callable[[Path], ContextManager[None]]


@dataclass(frozen=True)
class Cuda:
    """Whether CUDA is there, the GPU's name, why not, and the versions."""

    available: bool
    name: str | None
    reason: str
    torch_version: str
    cuda_version: str | None


def probe_cuda() -> Cuda:
    """What torch says of CUDA on this machine."""
    import torch

    built = torch.version.cuda
    if torch.cuda.is_available():
        return Cuda(True, torch.cuda.get_device_name(0), "", torch.__version__, built)
    why = "torch is built without CUDA" if built is None else f"torch is built for CUDA {built} but finds no GPU"
    return Cuda(False, None, f"torch.cuda.is_available() is False ({why})", torch.__version__, built)


@dataclass(frozen=True)
class Part:
    """One part of the check: its commands, the files it must leave, and a step that writes its inputs first."""

    key: str
    title: str
    commands: list[list[str]]
    outputs: list[Path]
    prepare: Callable[[], None] | None = None
    needs_cuda: bool = True
    sampled: dict[int, Path] = field(default_factory=dict)  # command index -> file of the GPU's utilisation meanwhile


@dataclass(frozen=True)
class Outcome:
    """What became of a part: ran, failed or skipped, in how many seconds, and why."""

    part: Part
    status: str
    seconds: float | None = None
    detail: str = ""


@dataclass(frozen=True)
class CheckSettings:
    """The preset to check, where the report and its files go, Snakemake's cores and the model of the timed epoch."""

    preset: Path
    out_dir: Path
    cores: str = "all"
    epoch_model: str | None = None
    python: str = field(default=sys.executable)


# --------------------------------------------------------------------------- the parts


def _grasprepro(settings: CheckSettings, *words: str) -> list[str]:
    return [settings.python, "-m", "grasprepro", *words]


def _snakemake(settings: CheckSettings, configfile: Path, *words: str, targets: Sequence[str] = ()) -> list[str]:
    """Snakemake with one GPU; targets come first (--configfile and --forcerun take every word after them)."""
    return [settings.python, "-m", "snakemake", *targets, "--cores", settings.cores, "--resources", "gpu=1",
            "--configfile", str(configfile), *words]


def rehearsal_part(settings: CheckSettings, config: Mapping[str, Any]) -> Part:
    """Part 1: the preset's rehearsal on CUDA, end to end, and its job times."""
    name = rehearsal_config(config, str(settings.preset), "cuda").config["preset"]
    out = settings.out_dir
    preset_file = out / f"{name}.yaml"
    jobs, stages = out / "rehearsal_jobs.csv", out / "rehearsal_stages.csv"
    return Part("rehearsal", f"rehearsal of {settings.preset} on CUDA", [
        _grasprepro(settings, "rehearsal", str(settings.preset), "--out", str(preset_file), "--device", "cuda"),
        _snakemake(settings, preset_file, "--forceall"),
        _grasprepro(settings, "job-times", f"benchmarks/{name}", "benchmarks/data", "--clocks", f"logs/{name}",
                    "--jobs-out", str(jobs), "--stages-out", str(stages)),
    ], [jobs, stages])


def bench_cases(plan: Plan) -> list[dict]:
    """Every timing case of the preset: dataset, its format and crop, model, spec, input size."""
    preset = plan.preset
    return [{"dataset": dataset, "format": preset.datasets[dataset].format, "crop_size": preset.datasets[dataset].crop_size,
             "model": model, "spec": preset.models[model].spec, "input_size": preset.models[model].input_size}
            for dataset, model in preset.timing.cases]


def bench_part(settings: CheckSettings, config: Mapping[str, Any]) -> Part:
    """Part 2: grasprepro time-inference on CUDA for every timing case, untrained at full size, on bench-written images."""
    commands, outputs = [], []
    plan = Plan.from_config(config)
    timing = plan.preset.timing
    targets = json.dumps(timing.targets, separators=(",", ":"))
    for case in bench_cases(plan):
        out = settings.out_dir / "bench" / f"{case['dataset']}_{case['model']}.json"
        commands.append(_grasprepro(
            settings, "time-inference", "--model-spec", json.dumps(case["spec"].as_dict(), separators=(",", ":")),
            "--device", "cuda", "--size", str(case["input_size"]), "--crop-size", str(case["crop_size"]),
            "--format", case["format"], "--repeats", str(timing.repeats), "--targets-json", targets,
            "--claims", CLAIMS_FILE, "--label", case["model"], "--out", str(out)))
        outputs.append(out)
    return Part("bench", "timing bench on CUDA: kernel (CUDA events), whole pipeline, re-implemented public loop",
                commands, outputs)


def epoch_config(config: Mapping[str, Any], source: str, workers: int) -> dict:
    """The CUDA rehearsal with one epoch of the preset's own batches per epoch, threads and training runtime, its
    batches made by `workers` loader workers."""
    out = copy.deepcopy(rehearsal_config(config, source, "cuda").config)
    out["preset"] = f"{config['preset']}{EPOCH_SUFFIX}-w{workers}"
    out["training"]["epochs"] = 1
    out["training"]["batches_per_epoch"] = config["training"]["batches_per_epoch"]
    out["training"]["loader_workers"] = workers
    for key in ("threads", "runtime"):
        out["training"]["resources"][key] = config["training"]["resources"][key]
    return out


def epoch_model(config: Mapping[str, Any], wanted: str | None) -> str:
    """The model of the timed epoch: `wanted`, else the preset's first GR-AttNet, else its first model."""
    models = Plan.from_config(config).preset.models
    if wanted is not None:
        if wanted not in models:
            raise GraspReproError(f"--epoch-model {wanted!r}: the preset has models {', '.join(models)}")
        return wanted
    return next((key for key, model in models.items() if model.spec.name == "grattnet"), next(iter(models)))


@dataclass(frozen=True)
class EpochFiles:
    """What one timed epoch writes and reads: its preset, job times, stages, utilisation samples and training's clock."""

    workers: int
    preset: Path
    jobs: Path
    stages: Path
    samples: Path
    clock: Path


def epoch_files(settings: CheckSettings, config: Mapping[str, Any], workers: int) -> EpochFiles:
    """The files of the timed epoch with `workers` loader workers (the clock where the train rule's log puts it:
    ``logs/<preset>/<stage>/<job><CLOCK_SUFFIX>``)."""
    name = f"{config['preset']}{EPOCH_SUFFIX}-w{workers}"
    model = epoch_model(config, settings.epoch_model)
    job = layout.TRAIN_JOB.format(**Plan.from_config(config).preset.first_run(model)._asdict())
    out = settings.out_dir
    return EpochFiles(workers, out / f"{name}.yaml", out / f"epoch-w{workers}_jobs.csv", out / f"epoch-w{workers}_stages.csv",
                      out / f"epoch-w{workers}_gpu-utilisation.csv", Path("logs") / name / "train" / f"{job}{CLOCK_SUFFIX}")


def epoch_part(settings: CheckSettings, config: Mapping[str, Any]) -> Part:
    """Part 3: one full-size epoch of one training on CUDA with each of :data:`EPOCH_WORKERS` loader workers, timed by
    Snakemake's benchmark file and the job's clock, the GPU's utilisation sampled meanwhile."""
    model = epoch_model(config, settings.epoch_model)
    run = Plan.from_config(config).preset.first_run(model)
    presets = {w: epoch_config(config, str(settings.preset), w) for w in EPOCH_WORKERS}
    commands, outputs, sampled = [], [], {}
    for workers, epoch in presets.items():
        files, name = epoch_files(settings, config, workers), epoch["preset"]
        target = f"{layout.RESULTS_DIR}/{name}/{layout.BEST.format(**run._asdict())}"
        sampled[len(commands)] = files.samples
        commands += [_snakemake(settings, files.preset, "--forcerun", "train", targets=[target]),
                     _grasprepro(settings, "job-times", f"benchmarks/{name}", "--jobs-out", str(files.jobs),
                                 "--stages-out", str(files.stages))]
        outputs += [files.jobs, files.stages, files.samples]

    def prepare() -> None:
        for workers, epoch in presets.items():
            note = (f"# One timed epoch of {model} for grasprepro gpu-check: the CUDA rehearsal of {settings.preset} with "
                    f"{epoch['training']['batches_per_epoch']} batches of {epoch['training']['batch_size']}, made by "
                    f"{workers} loader workers (written by grasprepro gpu-check; regenerate, do not edit)\n")
            write_text_atomic(epoch_files(settings, config, workers).preset,
                              note + yaml.safe_dump(epoch, sort_keys=False, default_flow_style=None, width=120))

    tr = presets[EPOCH_WORKERS[0]]["training"]
    return Part("epoch", f"one timed epoch of full-size training ({model}, {tr['batches_per_epoch']} batches of "
                         f"{tr['batch_size']} at input {Plan.from_config(config).preset.models[model].input_size}) "
                         f"with {' and '.join(map(str, EPOCH_WORKERS))} loader workers, the GPU's utilisation sampled",
                commands, outputs, prepare, sampled=sampled)


# --------------------------------------------------------------------------- the GPU's utilisation


#: The columns nvidia-smi is asked for, in its order, and what :func:`parse_utilisation` names them.
UTILISATION_QUERY = ("timestamp", "utilization.gpu", "memory.used")
UTILISATION_COLUMNS = ("time_s", "utilisation_percent", "memory_mib")
#: nvidia-smi's time stamps (local time).
TIMESTAMP_FORMAT = "%Y/%m/%d %H:%M:%S.%f"


def utilisation_command(interval_ms: int = SAMPLE_MS, gpu: int = 0) -> list[str]:
    """``nvidia-smi`` printing GPU `gpu`'s time stamp, utilisation (%) and memory used (MiB) every `interval_ms`, one
    CSV line each, until it is stopped."""
    return ["nvidia-smi", f"--id={gpu}", f"--query-gpu={','.join(UTILISATION_QUERY)}", "--format=csv,noheader,nounits",
            f"--loop-ms={interval_ms}"]


def parse_utilisation(text: str, source: str) -> pd.DataFrame:
    """:func:`utilisation_command`'s output as :data:`UTILISATION_COLUMNS` (time in POSIX seconds; a value nvidia-smi
    gives as ``[N/A]`` or ``[Not Supported]`` is NaN); a line of another shape is an error naming `source` and its line."""
    rows = []
    for number, line in enumerate(io.StringIO(text), 1):
        if not line.strip():
            continue
        cells = [cell.strip() for cell in line.split(",")]
        try:
            if len(cells) != len(UTILISATION_QUERY):
                raise ValueError(f"{len(cells)} fields, expected {len(UTILISATION_QUERY)}")
            when = dt.datetime.strptime(cells[0], TIMESTAMP_FORMAT).timestamp()
            rows.append((when, *(math.nan if cell.startswith("[") else float(cell) for cell in cells[1:])))
        except ValueError as error:
            raise GraspReproError(f"{source}, line {number}: not a line of {shown(utilisation_command())} ({error}): "
                                  f"{line.strip()!r}") from None
    return pd.DataFrame(rows, columns=list(UTILISATION_COLUMNS))


@contextmanager
def nvidia_smi_sampling(path: Path) -> Iterator[None]:
    """:func:`utilisation_command` writing into `path` while the block runs, then stopped."""
    with open(path, "w", encoding="utf-8") as out:
        try:
            sampler = subprocess.Popen(utilisation_command(), stdout=out, stderr=subprocess.STDOUT)
        except FileNotFoundError:
            raise GraspReproError("nvidia-smi not found: the GPU's utilisation cannot be sampled") from None
        try:
            yield
        finally:
            sampler.terminate()
            sampler.wait(timeout=30)


def epoch_window(clock_path: Path) -> tuple[float, float]:
    """The POSIX seconds a training's epochs began and ended, from its job clock: the file is written as the process
    ends (its time), and says the seconds after the epochs (``rest``) and those of the epochs (the ``epochs`` phase)."""
    record = read_clock(clock_path)
    epochs = phase(record, "epochs")
    if epochs is None:
        raise GraspReproError(f"{clock_path}: the clock has no epochs phase")
    end = clock_path.stat().st_mtime - float(record["rest"]["wall_s"])
    return end - float(epochs["wall_s"]), end


def utilisation_in(samples: pd.DataFrame, window: tuple[float, float]) -> dict[str, float]:
    """The GPU's utilisation in the samples within `window`: how many, their median and mean, and the share of samples
    at under 50%."""
    inside = samples[(samples["time_s"] >= window[0]) & (samples["time_s"] <= window[1])]["utilisation_percent"].dropna()
    if inside.empty:
        return {"samples": 0, "median": math.nan, "mean": math.nan, "under_50": math.nan}
    return {"samples": int(len(inside)), "median": float(inside.median()), "mean": float(inside.mean()),
            "under_50": float((inside < 50).mean())}


def parts(settings: CheckSettings) -> list[Part]:
    """The three parts for the preset."""
    config = read_yaml(settings.preset, "preset")
    return [rehearsal_part(settings, config), bench_part(settings, config), epoch_part(settings, config)]


# --------------------------------------------------------------------------- running them


def subprocess_runner(argv: list[str], log: IO[str]) -> int:
    """Run `argv` in the current folder, its output appended to `log`."""
    return subprocess.run(argv, stdout=log, stderr=subprocess.STDOUT, check=False).returncode


def run_part(part: Part, cuda: Cuda, log_dir: Path, runner: Runner, sampler: Sampler | None = None) -> Outcome:
    """Run one part's commands in order (the first failure stops it), the GPU's utilisation sampled (`sampler`, by
    default :func:`nvidia_smi_sampling`) during those the part names; skipped where it needs CUDA and there is none."""
    if part.needs_cuda and not cuda.available:
        return Outcome(part, SKIPPED, detail=f"CUDA absent: {cuda.reason}")
    log_dir.mkdir(parents=True, exist_ok=True)
    log_path = log_dir / f"{part.key}.log"
    began = time.perf_counter()
    with open(log_path, "w", encoding="utf-8") as log:
        if part.prepare is not None:
            part.prepare()
        for i, argv in enumerate(part.commands):
            log.write(f"$ {shown(argv)}\n")
            samples = part.sampled.get(i)
            if samples is not None:
                log.write(f"  (meanwhile: {shown(utilisation_command())} > {samples})\n")
            log.flush()
            try:
                with (sampler or nvidia_smi_sampling)(samples) if samples is not None else nullcontext():
                    status = runner(argv, log)
            except GraspReproError as error:
                return Outcome(part, FAILED, time.perf_counter() - began, f"{error} (log: {log_path})")
            if status != 0:
                return Outcome(part, FAILED, time.perf_counter() - began, f"exit {status}: {shown(argv)} (log: {log_path})")
    missing = [str(path) for path in part.outputs if not path.exists()]
    if missing:
        return Outcome(part, FAILED, time.perf_counter() - began, f"every command exited 0 but {', '.join(missing)} "
                                                                  f"is missing (log: {log_path})")
    return Outcome(part, RAN, time.perf_counter() - began, f"log: {log_path}")


def shown(argv: Sequence[str]) -> str:
    """A command as the report shows it (this interpreter as `python`)."""
    return shlex.join(["python" if word == sys.executable else word for word in argv])


def run_check(settings: CheckSettings, cuda: Cuda | None = None, runner: Runner | None = None,
              sampler: Sampler | None = None) -> tuple[list[Outcome], Path]:
    """Run (or skip) every part and write the report; returns the outcomes and the report's path.

    `cuda` defaults to :func:`probe_cuda`'s answer, `runner` to :func:`subprocess_runner`, `sampler` to
    :func:`nvidia_smi_sampling` (tests pass stand-ins)."""
    cuda = probe_cuda() if cuda is None else cuda
    runner = subprocess_runner if runner is None else runner
    sampler = nvidia_smi_sampling if sampler is None else sampler
    settings.out_dir.mkdir(parents=True, exist_ok=True)
    outcomes = [run_part(part, cuda, settings.out_dir / "logs", runner, sampler) for part in parts(settings)]
    path = settings.out_dir / REPORT
    write_text_atomic(path, report(settings, cuda, outcomes))
    return outcomes, path


# --------------------------------------------------------------------------- the report


def report(settings: CheckSettings, cuda: Cuda, outcomes: Sequence[Outcome]) -> str:
    """The Markdown report: the GPU, each part's status, what it measured, and the commands."""
    gpu = cuda.name if cuda.available else "none (CUDA absent)"
    lines = [f"# GPU check of {settings.preset}: {gpu}", "",
             f"Written by `scripts/gpu-check.sh` (`grasprepro gpu-check`) on {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC.",
             "", cuda_line(cuda), "", "| part | status | seconds | detail |", "|---|---|---|---|"]
    for i, o in enumerate(outcomes, 1):
        seconds = "" if o.seconds is None else f"{o.seconds:.0f}"
        lines.append(f"| {i}. {o.part.title} | {o.status} | {seconds} | {o.detail} |")
    ran = [o.part.key for o in outcomes if o.status == RAN]
    lines += ["", f"Parts run: {len(ran)} of {len(outcomes)}" + ("" if ran else "; nothing ran on a GPU.")]
    for i, o in enumerate(outcomes, 1):
        lines += ["", f"## {i}. {o.part.title}: {o.status}", ""]
        if o.status == RAN:
            lines += summary(o.part, settings) + [""]
        lines += ["Commands" + (" (not run)" if o.status == SKIPPED else "") + ":", "", "```"]
        for i, argv in enumerate(o.part.commands):
            lines.append(shown(argv))
            if i in o.part.sampled:
                lines.append(f"# meanwhile: {shown(utilisation_command())} > {o.part.sampled[i]}")
        lines += ["```"]
    return "\n".join(lines) + "\n"


def cuda_line(cuda: Cuda) -> str:
    """What the report says of CUDA."""
    if cuda.available:
        return f"CUDA: present. GPU: **{cuda.name}**; torch {cuda.torch_version}, CUDA {cuda.cuda_version}."
    return (f"CUDA: **absent**: {cuda.reason}; torch {cuda.torch_version}. Every part below needs CUDA and was "
            "skipped: none of them ran, and no figure here comes from a GPU.")


def _stages_table(path: Path) -> list[str]:
    """A stages CSV (grasprepro job-times) as a Markdown table."""
    stages = pd.read_csv(path)
    lines = ["| " + " | ".join(stages.columns) + " |", "|" + "---|" * len(stages.columns)]
    lines += ["| " + " | ".join(f"{v:.1f}" if isinstance(v, float) else str(v) for v in row) + " |"
              for row in stages.itertuples(index=False)]
    return lines


def rehearsal_summary(part: Part, settings: CheckSettings) -> list[str]:
    """Jobs and seconds per stage of the CUDA rehearsal."""
    jobs = pd.read_csv(part.outputs[0])
    return [f"{len(jobs)} benchmark files (the preset's jobs and the shared data jobs), {jobs['s'].sum():.0f} job "
            f"seconds in all; per stage (`{part.outputs[1]}`):", "", *_stages_table(part.outputs[1])]


def bench_summary(part: Part, settings: CheckSettings) -> list[str]:
    """One row per timing case: device, kernel, pipeline and public-loop medians, speed-up, validity."""
    lines = ["| case | device | kernel (CUDA events) ms | pipeline ms | public loop ms | speed-up | valid |",
             "|---|---|---|---|---|---|---|"]
    for path in part.outputs:
        r = json.loads(path.read_text())
        cells = [path.stem, r["provenance"]["device_name"]] + [_ms(r.get(key)) for key in (
            "forward_ms_median", "pipeline_ms_median", "reference_pipeline_ms_median")]
        speedup = r.get("speedup_vs_reference")
        cells += ["" if speedup is None else f"{speedup:.2f}x", "yes" if r.get("valid") else
                  "no: " + "; ".join(r.get("invalid_reasons", []))]
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    return lines


def _ms(value: float | None) -> str:
    return "" if value is None else f"{value:.2f}"


def epoch_summary(part: Part, settings: CheckSettings) -> list[str]:
    """Each timed epoch's wall seconds beside the FLOP estimate of one epoch, and the GPU's utilisation during it."""
    config = read_yaml(settings.preset, "preset")
    model = epoch_model(config, settings.epoch_model)
    tr, planned = config["training"], Plan.from_config(config).preset.models[model]
    samples = int(tr["batches_per_epoch"]) * int(tr["batch_size"])
    flops = training_gflop(planned.spec, planned.input_size) * 1e9 * samples
    lines = [f"One epoch: {samples} samples. The FLOP estimate of `grasprepro cost` gives {flops / (ASSUMED_TFLOPS * 1e12):.1f} s "
             f"for its training steps at {ASSUMED_TFLOPS:g} TFLOP/s. The job's seconds include the process start and the "
             "epoch's validation; the epoch's are its clock's (`epochs` phase, its validation included), over which the GPU's "
             f"utilisation (nvidia-smi every {SAMPLE_MS} ms) is given.", "",
             "| loader workers | job s (benchmark) | epoch s (job clock) | GPU utilisation in the epoch: median % | mean % | "
             "samples under 50% | samples | epochs of the preset at this pace, h per training |",
             "|---|---|---|---|---|---|---|---|"]
    for workers in EPOCH_WORKERS:
        files = epoch_files(settings, config, workers)
        jobs = pd.read_csv(files.jobs)
        train = jobs[jobs["stage"] == "train"]
        if train.empty:
            lines.append(f"| {workers} | no training job in {files.jobs} | | | | | | |")
            continue
        seconds = float(train["s"].iloc[0])
        measured = parse_utilisation(files.samples.read_text(encoding="utf-8"), str(files.samples))
        try:
            window = epoch_window(files.clock)
        except (GraspReproError, OSError) as error:
            lines.append(f"| {workers} | {seconds:.1f} | no clock ({error}) | | | | {len(measured)} in all | |")
            continue
        busy = utilisation_in(measured, window)
        epoch_s = window[1] - window[0]
        lines.append(f"| {workers} | {seconds:.1f} | {epoch_s:.1f} | {busy['median']:.0f} | {busy['mean']:.0f} | "
                     f"{100 * busy['under_50']:.0f}% | {busy['samples']} | {epoch_s * int(tr['epochs']) / 3600:.2f} |")
    return lines


SUMMARIES: dict[str, Callable[[Part, CheckSettings], list[str]]] = {
    "rehearsal": rehearsal_summary, "bench": bench_summary, "epoch": epoch_summary}


def summary(part: Part, settings: CheckSettings) -> list[str]:
    """What a part that ran measured; a file it cannot read is said, not hidden."""
    try:
        return SUMMARIES[part.key](part, settings)
    except (OSError, ValueError, KeyError, TypeError) as error:
        return [f"its files could not be summarised: {type(error).__name__}: {error}"]
