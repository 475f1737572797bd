"""The job table of a preset: every rule of the workflow, and every job of it, with its files and arguments.

Each :class:`Rule` holds its files as patterns of its wildcards (what Snakemake matches: outputs, log, benchmark),
its threads and priority, and its jobs; each :class:`Job` holds its wildcards, inputs, outputs, the typed arguments of
its command formatted as shell words (:mod:`grasprepro.plan.args`), its threads and resources, its log (and, for the
jobs that keep one, its clock: :mod:`grasprepro.machine.jobclock`), its benchmark file and the work it does (images,
trials, epochs). Every path comes from :mod:`grasprepro.layout`; every log and benchmark file is
``<logs|benchmarks>/<preset>/<stage>/<job>`` (the data jobs': ``<logs|benchmarks>/data/<job>``; the precision and
tables jobs' in the preset's folder itself).

``workflow/rules/*.smk`` read this table through ``PLAN`` (:class:`grasprepro.plan.plan.Plan`), and so do the tools
that count or time a preset's jobs (:mod:`grasprepro.plan.cost`, :mod:`~grasprepro.plan.overheads`,
:mod:`~grasprepro.plan.jobtimes`).
"""

from __future__ import annotations

import glob
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

from grasprepro import layout
from grasprepro.data.record import SYNTHETIC_DESCRIPTION
from grasprepro.models.bf16 import BF16_AUTO
from grasprepro.plan.args import boolean, flag, json_arg
from grasprepro.plan.preset import Chunk, DatasetPlan, Preset, Run
from grasprepro.plan.resources import job_resources, precision_resources
from grasprepro.simulation.policy_kinds import HEURISTIC

#: Data and training are the long chain every evaluation, timing and CNN-policy trial waits for: the scheduler starts
#: them before jobs that could wait (the heuristic's simulation chunks), which then fill the cores training leaves idle.
CRITICAL_PATH = 10
#: The marker files of a dataset folder: verified by ``grasprepro download``; Cornell depth converted.
LAYOUT_MARKER, DEPTH_MANIFEST = "layout.ok", "depth_manifest.csv"
#: The stage folders of the jobs' logs and benchmark files (None: the preset's folder itself).
STAGES = {"synth_dataset": layout.DATA_STAGE, "fetch_dataset": layout.DATA_STAGE, "convert_cornell_depth": layout.DATA_STAGE,
          "dataset_record": "datasets", "splits": "splits", "precision": None, "train": "train", "evaluate": "evaluate",
          "baseline": "evaluate", "collect_accuracy": "evaluate", "time_inference": "timing", "simulate_chunk": "simulation",
          "simulate_summary": "simulation", "simulate_paired": "simulation", "paper_tables": None}
#: The rules whose jobs keep their own clock (``grasprepro --job-clock``) beside their log.
CLOCKED = ("train", "evaluate", "baseline", "simulate_chunk")


@dataclass(frozen=True)
class Shown:
    """How the HTML report (``snakemake --report``) shows an output: its caption (a path from the repository's root),
    category and, where given, subcategory, labels (patterns of the wildcards) and the files of a folder it shows."""

    caption: str
    category: str
    subcategory: str | None = None
    labels: Mapping[str, str] | None = None
    patterns: tuple[str, ...] | None = None

    def options(self) -> dict[str, Any]:
        """The optional keywords of Snakemake's ``report()``, those that are set."""
        given = {"subcategory": self.subcategory, "labels": self.labels,
                 "patterns": None if self.patterns is None else list(self.patterns)}
        return {k: (dict(v) if k == "labels" else v) for k, v in given.items() if v is not None}


@dataclass(frozen=True)
class Output:
    """One output of a rule: its path pattern, whether it is a folder, and how the report shows it (None: not shown)."""

    path: str
    directory: bool = False
    shown: Shown | None = None


@dataclass(frozen=True)
class Job:
    """One job of a rule (see the module docstring); `units` of `unit` is the work its clock counts."""

    rule: str
    wildcards: Mapping[str, str]
    inputs: Mapping[str, str | tuple[str, ...]]
    outputs: Mapping[str, str]
    params: Mapping[str, str]
    threads: int
    resources: Mapping[str, int]
    log: Mapping[str, str]
    benchmark: str
    units: int | None = None
    unit: str | None = None

    @property
    def name(self) -> str:
        """The job's name: the stem of its benchmark file."""
        return Path(self.benchmark).name[: -len(layout.BENCHMARK_SUFFIX)]

    @property
    def stage(self) -> str:
        """The folder of its benchmark file (a stage, ``data``, or the preset's name)."""
        return Path(self.benchmark).parent.name


@dataclass(frozen=True)
class Rule:
    """One rule: its outputs, log and benchmark file as patterns of its wildcards, the names of its command's
    parameters and of its resources, its threads and priority, whether it runs where Snakemake runs, and its jobs."""

    name: str
    outputs: Mapping[str, Output]
    log: Mapping[str, str]
    benchmark: str
    params: tuple[str, ...]
    resources: tuple[str, ...]
    threads: int
    jobs: tuple[Job, ...]
    priority: int = 0
    local: bool = False


# --------------------------------------------------------------------------- building the table


@dataclass
class _Builder:
    """The preset's folders and the helpers every rule's builder shares."""

    preset: Preset
    results: str = field(init=False)
    logs: str = field(init=False)
    benchmarks: str = field(init=False)

    def __post_init__(self) -> None:
        name = self.preset.name
        self.results = f"{layout.RESULTS_DIR}/{name}"
        self.logs = f"{layout.LOGS_DIR}/{name}"
        self.benchmarks = f"{layout.BENCHMARKS_DIR}/{name}"

    def result(self, pattern: layout.Pattern, **fields: Any) -> str:
        """`pattern` under the preset's results folder, its fields filled in (none: left as wildcards)."""
        return f"{self.results}/{pattern.format(**fields) if fields else pattern.template}"

    def run_file(self, pattern: layout.Pattern, run: Run) -> str:
        return self.result(pattern, **run._asdict())

    def job_files(self, rule: str, job: layout.Pattern) -> tuple[dict[str, str], str]:
        """The rule's log (and clock) and benchmark file, as patterns of its job's name."""
        stage = STAGES[rule]
        if stage == layout.DATA_STAGE:
            logs, benchmarks = f"{layout.LOGS_DIR}/{stage}", f"{layout.BENCHMARKS_DIR}/{stage}"
        elif stage is None:
            logs, benchmarks = self.logs, self.benchmarks
        else:
            logs, benchmarks = f"{self.logs}/{stage}", f"{self.benchmarks}/{stage}"
        log = {"job": f"{logs}/{job.template}{layout.LOG_SUFFIX}"}
        if rule in CLOCKED:
            log["clock"] = f"{logs}/{job.template}{layout.CLOCK_SUFFIX}"
        return log, f"{benchmarks}/{job.template}{layout.BENCHMARK_SUFFIX}"

    def rule(self, name: str, job_name: layout.Pattern, outputs: Mapping[str, Output], params: tuple[str, ...],
             threads: int, resources: Mapping[str, int] | tuple[str, ...], jobs: list[tuple], priority: int = 0,
             local: bool = False) -> Rule:
        """A rule and its jobs, each given as (wildcards, inputs, params, its own resources or None, (units, unit));
        `resources` is every job's (a mapping) or the names of those each job gives (a tuple)."""
        log, benchmark = self.job_files(name, job_name)
        same = dict(resources) if isinstance(resources, Mapping) else None
        made = []
        for wildcards, inputs, values, own, (units, unit) in jobs:
            words = {k: str(v) for k, v in wildcards.items()}
            made.append(Job(name, words, inputs, {k: o.path.format(**words) for k, o in outputs.items()},
                            {k: str(values[k]) for k in params}, threads, same if own is None else dict(own),
                            {k: v.format(**words) for k, v in log.items()}, benchmark.format(**words), units, unit))
        return Rule(name, dict(outputs), log, benchmark, params, tuple(same or resources), threads, tuple(made), priority,
                    local)


def _folders(preset: Preset, keep: Callable[[DatasetPlan], bool]) -> list[DatasetPlan]:
    """One dataset per folder of those `keep` selects (a folder serves every dataset that names it)."""
    found: dict[str, DatasetPlan] = {}
    for ds in preset.datasets.values():
        if keep(ds):
            found.setdefault(ds.folder, ds)
    return list(found.values())


def marker(ds: DatasetPlan) -> str:
    """The file that says a dataset folder holds its data: its generator's description, or the verified layout."""
    return f"{ds.root}/{SYNTHETIC_DESCRIPTION if ds.synthetic else LAYOUT_MARKER}"


def ready(ds: DatasetPlan) -> str:
    """What a dataset's record waits for: converted depth for Cornell-format sets, else the folder's marker."""
    return f"{ds.root}/{DEPTH_MANIFEST}" if ds.format == "cornell" else marker(ds)


def synth_args(ds: DatasetPlan) -> str:
    """`grasprepro synth` options from the dataset's `synthetic` block (the whole block is passed on)."""
    block = ds.block["synthetic"]
    opts = [f"--format {ds.format}", f"--n {block['n_images']}", f"--seed {block['seed']}"]
    for key in ("size", "views_per_object", "min_objects", "max_objects"):
        if key in block:
            opts.append(f"--{key.replace('_', '-')} {block[key]}")
    return " ".join(opts)


def data_rules(b: _Builder) -> list[Rule]:
    """Generation or download of each dataset folder, Cornell depth, the dataset records, the split manifests."""
    p = b.preset
    folder = "resources/datasets/{folder}"
    synth = b.rule("synth_dataset", layout.SYNTH_JOB, {"marker": Output(f"{folder}/{SYNTHETIC_DESCRIPTION}")},
                   ("args", "out"), 2, {"mem_mb": 3000, "runtime": 60},
                   [({"folder": ds.folder}, {}, {"args": synth_args(ds), "out": ds.root}, None, (None, None))
                    for ds in _folders(p, lambda ds: ds.synthetic)], CRITICAL_PATH)
    fetch = b.rule("fetch_dataset", layout.FETCH_JOB, {"marker": Output(f"{folder}/{LAYOUT_MARKER}")}, ("subset",), 1,
                   {"mem_mb": 1000, "runtime": 240},
                   [({"folder": ds.folder}, {}, {"subset": flag("--subset", ds.subset)}, None, (None, None))
                    for ds in _folders(p, lambda ds: not ds.synthetic)], CRITICAL_PATH)
    convert = b.rule("convert_cornell_depth", layout.CONVERT_JOB, {"manifest": Output(f"{folder}/{DEPTH_MANIFEST}")},
                     ("root",), 2, {"mem_mb": 2000, "runtime": 60},
                     [({"folder": ds.folder}, {"marker": marker(ds)}, {"root": ds.root}, None, (None, None))
                      for ds in _folders(p, lambda ds: ds.format == "cornell")], CRITICAL_PATH)
    record = b.rule("dataset_record", layout.RECORD_JOB, {"record": Output(b.result(layout.RECORD))}, ("block", "root"), 1,
                    {"mem_mb": 1000, "runtime": 10},
                    [({"dataset": ds.name}, {"ready": ready(ds)}, {"block": json_arg(ds.block), "root": ds.root}, None,
                      (None, None)) for ds in p.datasets.values()], CRITICAL_PATH)
    pairs = sorted({(run.dataset, run.split) for run in p.runs})
    splits = b.rule("splits", layout.SPLITS_JOB, {"splits": Output(b.result(layout.SPLITS), directory=True)}, ("split",),
                    1, {"mem_mb": 500, "runtime": 5},
                    [({"dataset": ds, "split": split}, {"record": b.result(layout.RECORD, dataset=ds)},
                      {"split": json_arg(p.splits[split].as_config())}, None, (None, None)) for ds, split in pairs],
                    CRITICAL_PATH)
    return [synth, fetch, convert, record, splits]


def train_rules(b: _Builder) -> list[Rule]:
    """The run's one precision, then one training per run."""
    p = b.preset
    tr = p.training
    counts = p.trainings_per_model()
    models = [{"key": key, "spec": p.models[key].spec.as_dict(), "input_size": p.models[key].input_size,
               "trainings": n} for key, n in sorted(counts.items())]
    job = precision_resources(tr.bf16, tr.resources)
    precision = b.rule("precision", layout.PRECISION_JOB, {"decision": Output(b.result(layout.PRECISION))},
                       ("bf16", "models", "batch_size", "channels_last", "device"), job["threads"],
                       {k: job[k] for k in ("mem_mb", "runtime", "gpu")},
                       [({}, {}, {"bf16": str(tr.bf16).lower(), "models": json_arg(models), "batch_size": tr.batch_size,
                              "channels_last": boolean(bool(tr.recipe["channels_last"])), "device": tr.device}, None,
                         (None, None))], CRITICAL_PATH, local=tr.bf16 != BF16_AUTO)
    metric = json_arg(p.metric.as_dict())
    shown = Shown("workflow/report/training_metrics.rst", "Training", "{dataset} {split}",
                  {"model": "{model}", "fold": "{fold}", "seed": "{seed}"})
    jobs = []
    for run in p.runs:
        model = p.models[run.model]
        jobs.append((run._asdict(), {"record": b.result(layout.RECORD, dataset=run.dataset),
                                     "splits": b.result(layout.SPLITS, dataset=run.dataset, split=run.split),
                                     "precision": b.result(layout.PRECISION)},
                     {"spec": json_arg(model.spec.as_dict()), "recipe": json_arg(tr.recipe_of(model)),
                      "input_size": model.input_size, "peak_distance": tr.peak_distance, "metric": metric,
                      "out": b.run_file(layout.RUN_DIR, run), "device": tr.device}, None,
                     (int(tr.recipe["epochs"]), "epoch")))
    train = b.rule("train", layout.TRAIN_JOB,
                   {"best": Output(b.result(layout.BEST)), "last": Output(b.result(layout.LAST)),
                    "metrics": Output(b.result(layout.METRICS), shown=shown)},
                   ("spec", "recipe", "input_size", "peak_distance", "metric", "out", "device"), tr.resources["threads"],
                   {k: tr.resources[k] for k in ("mem_mb", "runtime", "gpu")}, jobs, CRITICAL_PATH)
    return [precision, train]


def evaluation_files(b: _Builder) -> list[str]:
    """The summary of every evaluation: in-dataset runs, transfers, and the centre baseline beside them."""
    p = b.preset
    files = [b.result(layout.RUN_SUMMARY, **e._asdict()) for e in p.evaluations]
    files += [b.result(layout.BASELINE_SUMMARY, **e._asdict()) for e in p.baselines]
    return sorted(set(files))


def evaluate_rules(b: _Builder) -> list[Rule]:
    """The rectangle metric on each run's best and last checkpoints, the centre baseline beside them, the table."""
    p = b.preset
    metric = json_arg(p.metric.as_dict())
    block = p.evaluation_resources
    jobs = []
    for e in p.evaluations:
        run, splits = e.run, b.result(layout.SPLITS, dataset=e.dataset, split=e.split)
        images = p.evaluated_images(e.dataset, e.split, e.fold, e.eval_dataset)
        jobs.append((e._asdict(), {"best": b.run_file(layout.BEST, run), "last": b.run_file(layout.LAST, run),
                                   "splits": splits, "record": b.result(layout.RECORD, dataset=e.eval_dataset)},
                     {"images": f"--splits {splits} --fold {e.fold}" if e.eval_dataset == e.dataset else "--all-images",
                      "run": b.run_file(layout.RUN_DIR, run), "metric": metric},
                     job_resources(block, "evaluate", images), (images, "image")))
    evaluate = b.rule("evaluate", layout.EVALUATE_JOB, {"summary": Output(b.result(layout.RUN_SUMMARY)),
                                                        "per_image": Output(b.result(layout.RUN_PER_IMAGE))},
                      ("images", "run", "metric"), 1, ("mem_mb", "runtime"), jobs)
    jobs = []
    for e in p.baselines:
        images = p.evaluated_images(e.dataset, e.split, e.fold, e.eval_dataset)
        read = images + p.training_images(e.dataset, e.split, e.fold)  # its opening is the training images' median
        record = b.result(layout.RECORD, dataset=e.eval_dataset)
        jobs.append((e._asdict(), {"train_record": b.result(layout.RECORD, dataset=e.dataset),
                                   "splits": b.result(layout.SPLITS, dataset=e.dataset, split=e.split), "record": record},
                     {"other": "" if e.eval_dataset == e.dataset else f"--record {record}",
                      "input_size": p.training.input_size, "metric": metric},
                     job_resources(block, "baseline", read), (images, "image")))
    baseline = b.rule("baseline", layout.BASELINE_JOB, {"summary": Output(b.result(layout.BASELINE_SUMMARY)),
                                                        "per_image": Output(b.result(layout.BASELINE_PER_IMAGE))},
                      ("other", "input_size", "metric"), 1, ("mem_mb", "runtime"), jobs)
    collect = b.rule("collect_accuracy", layout.COLLECT_JOB,
                     {"accuracy": Output(b.result(layout.ACCURACY), shown=Shown("workflow/report/accuracy.rst", "Evaluation"))},
                     (), 1, {"mem_mb": 500, "runtime": 5},
                     [({}, {"summaries": tuple(evaluation_files(b))}, {}, None, (None, None))])
    return [evaluate, baseline, collect]


def timing_rules(b: _Builder) -> list[Rule]:
    """The trained best-on-validation checkpoint of each timing case, on its dataset's own images."""
    p = b.preset
    t = p.timing
    jobs = [({"dataset": ds, "model": model},
             {"checkpoint": b.run_file(layout.BEST, p.first_run(model, ds)), "record": b.result(layout.RECORD, dataset=ds),
              "precision": b.result(layout.PRECISION), "claims": layout.CLAIMS_FILE},
             {"repeats": t.repeats, "device": t.device, "targets": json_arg(t.targets)}, None, (None, None))
            for ds, model in t.cases]
    shown = Shown("workflow/report/timing.rst", "Timing", labels={"dataset": "{dataset}", "model": "{model}"})
    return [b.rule("time_inference", layout.TIMING_JOB, {"timing": Output(b.result(layout.TIMING), shown=shown)},
                   ("repeats", "device", "targets"), 2, {"mem_mb": 4000, "runtime": 30, "gpu": int(t.device == "cuda")},
                   jobs)]


def policy_checkpoint(b: _Builder, policy: str) -> str | None:
    """The checkpoint a CNN policy uses (best.pt of the first run of that model); None for the heuristic."""
    return None if policy == HEURISTIC else b.run_file(layout.BEST, b.preset.first_run(policy))


def chunk_files(b: _Builder, pattern: layout.Pattern) -> tuple[str, ...]:
    """Every chunk's file of `pattern` (layout.CHUNK_TRIALS, CHUNK_ATTEMPTS or CHUNK_SETUP)."""
    return tuple(b.result(pattern, policy=c.policy, objects=c.objects, chunk=c.chunk) for c in b.preset.simulation.chunks())


def simulation_rules(b: _Builder) -> list[Rule]:
    """Grasp trials per policy x number of objects x chunk, then their summary and their paired tests."""
    s = b.preset.simulation

    def chunk_job(c: Chunk) -> tuple:
        checkpoint = policy_checkpoint(b, c.policy)
        return ({"policy": c.policy, "objects": c.objects, "chunk": c.chunk},
                {} if checkpoint is None else {"checkpoint": checkpoint},
                {"policy": checkpoint or HEURISTIC, "scale": s.policy_scale, "seed": s.seed, "trials": c.trials,
                 "first": c.first_trial}, None, (c.trials, "trial"))

    chunk = b.rule("simulate_chunk", layout.SIMULATE_JOB,
                   {"trials": Output(b.result(layout.CHUNK_TRIALS)), "attempts": Output(b.result(layout.CHUNK_ATTEMPTS)),
                    "setup": Output(b.result(layout.CHUNK_SETUP))},
                   ("policy", "scale", "seed", "trials", "first"), 1, {"mem_mb": 2000, "runtime": 60},
                   [chunk_job(c) for c in s.chunks()])
    chunks = {"trials": chunk_files(b, layout.CHUNK_TRIALS), "attempts": chunk_files(b, layout.CHUNK_ATTEMPTS),
              "setups": chunk_files(b, layout.CHUNK_SETUP)}
    checkpoints = tuple(c for c in (policy_checkpoint(b, policy) for policy in s.policies) if c is not None)
    summary = b.rule("simulate_summary", layout.SIMULATION_SUMMARY_JOB,
                     {"summary": Output(b.result(layout.SIMULATION_SUMMARY),
                                        shown=Shown("workflow/report/simulation.rst", "Simulation")),
                      "figures": Output(b.result(layout.SIMULATION_SCENES), directory=True,
                                        shown=Shown("workflow/report/simulation_scene.rst", "Simulation",
                                                    patterns=("{name}.png",)))},
                     (), 1, {"mem_mb": 2000, "runtime": 30}, [({}, {"checkpoints": checkpoints, **chunks}, {}, None,
                                                               (None, None))])
    paired = b.rule("simulate_paired", layout.SIMULATION_PAIRED_JOB, {"paired": Output(b.result(layout.SIMULATION_PAIRED))},
                    (), 1, {"mem_mb": 1000, "runtime": 10}, [({}, dict(chunks), {}, None, (None, None))])
    return [chunk, summary, paired]


def table_outputs(b: _Builder) -> dict[str, Output]:
    """Each table's CSV (shown, captioned by workflow/report/<name>.rst) and LaTeX, every table's notes, each figure's
    PNG (shown) and PDF, and the audit (its Markdown captioned by its own summary, a file the rule writes)."""
    outputs = {}
    for name in layout.TABLE_NAMES:
        outputs[name] = Output(b.result(layout.TABLE_CSV, name=name), shown=Shown(f"workflow/report/{name}.rst", "Paper tables"))
        outputs[f"{name}_tex"] = Output(b.result(layout.TABLE_TEX, name=name))
    outputs.update({f"{name}_notes": Output(b.result(layout.TABLE_NOTES, name=name)) for name in layout.TABLE_NAMES})
    for name in layout.FIGURE_NAMES:
        for fmt in layout.FIGURE_FORMATS:
            shown = Shown(f"workflow/report/fig_{name}.rst", "Figures") if fmt == layout.FIGURE_FORMATS[0] else None
            outputs[f"{name}_{fmt}"] = Output(b.result(layout.FIGURE, name=name, format=fmt), shown=shown)
    outputs["audit_csv"] = Output(b.result(layout.AUDIT_CSV), shown=Shown("workflow/report/audit.rst", "Audit"))
    outputs["audit_md"] = Output(b.result(layout.AUDIT_MD), shown=Shown(b.result(layout.AUDIT_SUMMARY), "Audit"))
    outputs["audit_summary"] = Output(b.result(layout.AUDIT_SUMMARY))
    return outputs


def tables_rules(b: _Builder) -> list[Rule]:
    """Tables 2-5, the figures and the audit, from the result files alone (never the config)."""
    p = b.preset
    inputs = {"accuracy": b.result(layout.ACCURACY), "metrics": tuple(b.run_file(layout.METRICS, run) for run in p.runs),
              "timing": tuple(b.result(layout.TIMING, dataset=ds, model=m) for ds, m in p.timing.cases),
              "per_image": tuple(str(layout.per_image_of(f)) for f in evaluation_files(b)),
              "simulation": b.result(layout.SIMULATION_SUMMARY), "simulation_paired": b.result(layout.SIMULATION_PAIRED),
              "claims": layout.CLAIMS_FILE, "released_logs": tuple(sorted(glob.glob(layout.RELEASED_LOGS_GLOB))),
              "object_list": layout.RELEASED_OBJECT_LIST}
    return [b.rule("paper_tables", layout.TABLES_JOB, table_outputs(b), ("out", "rehearsal"), 1,
                   {"mem_mb": 1500, "runtime": 10},
                   [({}, inputs, {"out": b.results, "rehearsal": flag("--rehearsal", p.rehearsal)}, None, (None, None))])]


def build_rules(preset: Preset) -> dict[str, Rule]:
    """Every rule of the workflow for `preset`, by name, in the order of the rule files."""
    b = _Builder(preset)
    rules = [*data_rules(b), *train_rules(b), *evaluate_rules(b), *timing_rules(b), *simulation_rules(b), *tables_rules(b)]
    return {rule.name: rule for rule in rules}


def targets(preset: Preset) -> list[str]:
    """What ``rule all`` asks for: the accuracy table, the simulation summary, every timing file and the audit."""
    b = _Builder(preset)
    return [b.result(layout.ACCURACY), b.result(layout.SIMULATION_SUMMARY),
            *(b.result(layout.TIMING, dataset=ds, model=m) for ds, m in preset.timing.cases), b.result(layout.AUDIT_MD)]
