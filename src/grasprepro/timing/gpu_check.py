"""One GPU, one script (``scripts/gpu-check.sh``): what a user with one CUDA GPU runs first, before any GPU-hour.

Three parts, each made of this package's own commands and the workflow, run one after another:

1. **rehearsal on CUDA**: ``grasprepro rehearsal PRESET --device cuda``, then Snakemake with one GPU
   (``--resources gpu=1``, every job forced), then ``grasprepro job-times`` on its benchmark files and its jobs'
   own clocks (set-up apart from images, trials and epochs, :mod:`grasprepro.timing.jobclock`);
2. **timing bench on CUDA**, for every (dataset, model) timing case of the preset at its full width and input size:
   ``grasprepro time-inference --device cuda`` times the kernel with CUDA events, the whole pipeline and the
   re-implemented public evaluation loop, at the preset's repeats;
3. **one timed epoch of full-size training**: the CUDA rehearsal's first training of one model, with the preset's
   batches per epoch (its own preset, ``<preset>-epoch-cuda``; Snakemake's benchmark file gives its time), set
   beside the FLOP estimate of one epoch (:mod:`grasprepro.timing.cost`).

:func:`run_check` writes one Markdown report that names the GPU. A part counts as run only when every command of
it exited 0 and every file it should write is there; otherwise it failed, and says why. Without CUDA the report
says so, with the reason, skips every part (none is run, none is reported as run) and lists the commands each
would have run.
"""

from __future__ import annotations

import copy
import datetime as dt
import json
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Callable, Mapping, Sequence

import pandas as pd
import yaml

from grasprepro import GraspReproError, layout
from grasprepro.atomic import write_text_atomic
from grasprepro.models.spec import ModelSpec
from grasprepro.preset_jobs import first_run, timing_jobs
from grasprepro.rehearsal import rehearsal_config
from grasprepro.yamlfile import read_yaml

RAN, FAILED, SKIPPED = "ran", "failed", "skipped"
REPORT = "gpu-check.md"
CLAIMS = "paper_tables/claims.yaml"
EPOCH_SUFFIX = "-epoch-cuda"

#: Runs one command (argv) with its output going to a log; returns the exit status.
Runner = Callable[[list[str], IO[str]], int]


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


def bench_cases(config: Mapping[str, Any]) -> list[dict]:
    """Every timing case of the preset: dataset, its format and crop, model, spec, input size."""
    cases = []
    for dataset, model in timing_jobs(config):
        entry = config["models"][model]
        spec = ModelSpec.from_config(entry, config["training"]["width_mult"], f"models.{model}")
        block = config["datasets"][dataset]
        cases.append({"dataset": dataset, "format": block["format"], "crop_size": int(block["crop_size"]), "model": model,
                      "spec": spec, "input_size": int(entry.get("input_size", config["training"]["input_size"]))})
    return cases


def bench_part(settings: CheckSettings, config: Mapping[str, Any]) -> Part:
    """Part 2: grasprepro time-inference on CUDA for every timing case, untrained at full size, on bench-written images."""
    commands, outputs = [], []
    targets = json.dumps(config["timing"]["targets"], separators=(",", ":"))
    for case in bench_cases(config):
        out = settings.out_dir / "bench" / f"{case['dataset']}_{case['model']}.json"
        commands.append(_grasprepro(
            settings, "time-inference", "--model-spec", json.dumps(case["spec"].as_dict(), separators=(",", ":")),
            "--device", "cuda", "--size", str(case["input_size"]), "--crop-size", str(case["crop_size"]),
            "--format", case["format"], "--repeats", str(config["timing"]["repeats"]), "--targets-json", targets,
            "--claims", CLAIMS, "--label", case["model"], "--out", str(out)))
        outputs.append(out)
    return Part("bench", "timing bench on CUDA: kernel (CUDA events), whole pipeline, re-implemented public loop",
                commands, outputs)


def epoch_config(config: Mapping[str, Any], source: str) -> dict:
    """The CUDA rehearsal with one epoch of the preset's own batches per epoch, threads and training runtime."""
    out = copy.deepcopy(rehearsal_config(config, source, "cuda").config)
    out["preset"] = f"{config['preset']}{EPOCH_SUFFIX}"
    out["training"]["epochs"] = 1
    out["training"]["batches_per_epoch"] = config["training"]["batches_per_epoch"]
    for key in ("threads", "runtime"):
        out["training"]["resources"][key] = config["training"]["resources"][key]
    return out


def epoch_model(config: Mapping[str, Any], wanted: str | None) -> str:
    """The model of the timed epoch: `wanted`, else the preset's first GR-AttNet, else its first model."""
    models = config["models"]
    if wanted is not None:
        if wanted not in models:
            raise GraspReproError(f"--epoch-model {wanted!r}: the preset has models {', '.join(models)}")
        return wanted
    return next((key for key, entry in models.items() if entry["name"] == "grattnet"), next(iter(models)))


def epoch_part(settings: CheckSettings, config: Mapping[str, Any]) -> Part:
    """Part 3: one full-size epoch of one training on CUDA, timed by Snakemake's benchmark file."""
    epoch = epoch_config(config, str(settings.preset))
    model = epoch_model(config, settings.epoch_model)
    dataset, split, _, fold, seed = first_run(config, model)
    name, out = epoch["preset"], settings.out_dir
    preset_file, jobs, stages = out / f"{name}.yaml", out / "epoch_jobs.csv", out / "epoch_stages.csv"
    target = f"results/{name}/{layout.BEST.format(dataset=dataset, split=split, model=model, fold=fold, seed=seed)}"

    def prepare() -> None:
        note = (f"# One timed epoch of {model} for grasprepro gpu-check: the CUDA rehearsal of {settings.preset} with "
                f"{epoch['training']['batches_per_epoch']} batches of {epoch['training']['batch_size']} (written by "
                "grasprepro gpu-check; regenerate, do not edit)\n")
        write_text_atomic(preset_file, note + yaml.safe_dump(epoch, sort_keys=False, default_flow_style=None, width=120))

    tr = epoch["training"]
    return Part("epoch", f"one timed epoch of full-size training ({model}, {tr['batches_per_epoch']} batches of "
                         f"{tr['batch_size']} at input {config['models'][model].get('input_size', tr['input_size'])})",
                [_snakemake(settings, preset_file, "--forcerun", "train", targets=[target]),
                 _grasprepro(settings, "job-times", f"benchmarks/{name}", "--jobs-out", str(jobs), "--stages-out", str(stages))],
                [jobs, stages], prepare)


def plan(settings: CheckSettings) -> list[Part]:
    """The three parts for the preset."""
    config = read_yaml(settings.preset, "preset")
    return [rehearsal_part(settings, config), bench_part(settings, config), epoch_part(settings, config)]


# --------------------------------------------------------------------------- running them


def subprocess_runner(argv: list[str], log: IO[str]) -> int:
    """Run `argv` in the current folder, its output appended to `log`."""
    return subprocess.run(argv, stdout=log, stderr=subprocess.STDOUT, check=False).returncode


def run_part(part: Part, cuda: Cuda, log_dir: Path, runner: Runner) -> Outcome:
    """Run one part's commands in order (the first failure stops it); skipped where it needs CUDA and there is none."""
    if part.needs_cuda and not cuda.available:
        return Outcome(part, SKIPPED, detail=f"CUDA absent: {cuda.reason}")
    log_dir.mkdir(parents=True, exist_ok=True)
    log_path = log_dir / f"{part.key}.log"
    began = time.perf_counter()
    with open(log_path, "w", encoding="utf-8") as log:
        if part.prepare is not None:
            part.prepare()
        for argv in part.commands:
            log.write(f"$ {shown(argv)}\n")
            log.flush()
            status = runner(argv, log)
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


def run_check(settings: CheckSettings, cuda: Cuda | None = None, runner: Runner | None = None) -> tuple[list[Outcome], Path]:
    """Run (or skip) every part and write the report; returns the outcomes and the report's path.

    `cuda` defaults to :func:`probe_cuda`'s answer, `runner` to :func:`subprocess_runner` (tests pass stand-ins)."""
    cuda = probe_cuda() if cuda is None else cuda
    runner = subprocess_runner if runner is None else runner
    parts = plan(settings)
    settings.out_dir.mkdir(parents=True, exist_ok=True)
    outcomes = [run_part(part, cuda, settings.out_dir / "logs", runner) for part in parts]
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
        lines += [shown(argv) for argv in o.part.commands] + ["```"]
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
    """The timed epoch's wall seconds beside the FLOP estimate of one epoch."""
    from grasprepro.timing.cost import ASSUMED_TFLOPS, BACKWARD_FACTOR, forward_gflop

    config = read_yaml(settings.preset, "preset")
    model = epoch_model(config, settings.epoch_model)
    jobs = pd.read_csv(part.outputs[0])
    train = jobs[jobs["stage"] == "train"]
    if train.empty:
        return [f"no training job in {part.outputs[0]}"]
    seconds = float(train["s"].iloc[0])
    tr, entry = config["training"], config["models"][model]
    spec = ModelSpec.from_config(entry, tr["width_mult"], f"models.{model}")
    samples = int(tr["batches_per_epoch"]) * int(tr["batch_size"])
    flops = BACKWARD_FACTOR * forward_gflop(spec, int(entry.get("input_size", tr["input_size"]))) * 1e9 * samples
    estimate = flops / (ASSUMED_TFLOPS * 1e12)
    return [f"One epoch ({samples} samples) took {seconds:.1f} s wall, the process start, data loading and the "
            f"epoch's validation included (`{part.outputs[0]}`). The FLOP estimate of `grasprepro cost` gives "
            f"{estimate:.1f} s for its training steps at {ASSUMED_TFLOPS:g} TFLOP/s; "
            f"{int(tr['epochs'])} epochs at this pace: {seconds * int(tr['epochs']) / 3600:.2f} h per training."]


SUMMARIES: dict[str, Callable[[Part, CheckSettings], list[str]]] = {
    "rehearsal": rehearsal_summary, "bench": bench_summary, "epoch": epoch_summary}


def summary(part: Part, settings: CheckSettings) -> list[str]:
    """What a part that ran measured; a file it cannot read is said, not hidden."""
    try:
        return SUMMARIES[part.key](part, settings)
    except (OSError, ValueError, KeyError, TypeError) as error:
        return [f"its files could not be summarised: {type(error).__name__}: {error}"]
