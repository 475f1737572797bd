"""The results tree: where every artefact of a preset lives under ``results/<preset>/``, in one place.

Each :class:`Pattern` is a path relative to the preset's results folder with ``{field}``
placeholders, the same syntax as a Snakemake wildcard. The plan of a preset (:mod:`grasprepro.plan.jobs`) formats
them (the rules' inputs and outputs), :mod:`grasprepro.report.results` parses and globs them (the tables'
inputs), and the job patterns name each job's log and benchmark file. The names of the tables and figures are the
stems of their files.

Importing this module imports nothing beyond the standard library: building the workflow's DAG
reads it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from grasprepro import GraspReproError

#: Fields that hold whole numbers (fold, seed, number of objects, chunk); the others are names without a slash.
INTEGER_FIELDS = ("fold", "seed", "objects", "chunk")
#: The pattern each field of a path matches (the Snakefile's wildcard constraints say the same; a test compares them).
FIELD_PATTERNS = {"integer": r"\d+", "name": r"[^/]+"}
_FIELD = re.compile(r"\{(\w+)\}")


@dataclass(frozen=True)
class Pattern:
    """A path pattern with ``{field}`` placeholders (relative to the preset's results folder, or a job name)."""

    template: str

    @property
    def fields(self) -> tuple[str, ...]:
        return tuple(_FIELD.findall(self.template))

    def format(self, **values: object) -> str:
        """The path of these field values (every field must be given, and no other)."""
        given, wanted = set(values), set(self.fields)
        if given != wanted:
            raise GraspReproError(f"path pattern {self.template!r}: expected fields {sorted(wanted)}, got {sorted(given)}")
        return self.template.format(**values)

    def glob(self) -> str:
        """The pattern as a glob: each field a ``*``."""
        return _FIELD.sub("*", self.template)

    def regex(self) -> re.Pattern:
        """A regular expression matching the pattern at the end of a path, each field a named group."""
        parts, at = [], 0
        for match in _FIELD.finditer(self.template):
            name = match.group(1)
            kind = "integer" if name in INTEGER_FIELDS else "name"
            parts += [re.escape(self.template[at:match.start()]), f"(?P<{name}>{FIELD_PATTERNS[kind]})"]
            at = match.end()
        parts.append(re.escape(self.template[at:]))
        return re.compile(r"(?:^|/)" + "".join(parts) + "$")

    def parse(self, path: str | Path, what: str | None = None) -> dict:
        """The field values of `path` (integers as int); a path that does not end in the pattern is an error naming it."""
        match = self.regex().search(Path(path).as_posix())
        if match is None:
            raise GraspReproError(f"{path}: not {what or 'a path of this layout'}: expected .../{self.template}")
        return {k: int(v) if k in INTEGER_FIELDS else v for k, v in match.groupdict().items()}

    def join(self, name: str) -> "Pattern":
        """The pattern of `name` inside this folder pattern."""
        return Pattern(f"{self.template}/{name}")


# --------------------------------------------------------------------------- data

RECORD = Pattern("datasets/{dataset}.json")
SPLITS = Pattern("splits/{dataset}/{split}")  # a folder: fold<i>.csv and summary.json

# --------------------------------------------------------------------------- training and evaluation

#: The preset run's one precision (``training.bf16`` decided once: grasprepro.train.precision_decision), which every
#: training and timing job reads.
PRECISION = Pattern("precision.json")
RUN_DIR = Pattern("train/{dataset}/{split}/{model}/fold{fold}/seed{seed}")
#: The files of a run's folder: the best-on-validation checkpoint, the last epoch's, the per-epoch metrics.
BEST_FILE, LAST_FILE, METRICS_FILE = "best.pt", "last.pt", "metrics.csv"
RUN_FILES = (BEST_FILE, LAST_FILE, METRICS_FILE)
BEST = RUN_DIR.join(BEST_FILE)
LAST = RUN_DIR.join(LAST_FILE)
METRICS = RUN_DIR.join(METRICS_FILE)
#: The columns of ``metrics.csv``, one row per epoch (training writes them, the tables read them).
METRICS_COLUMNS = ("epoch", "train_loss", "val_loss", "val_accuracy", "val_correct", "val_n")
BASELINE_DIR = Pattern("baseline/{dataset}/{split}/fold{fold}")
#: An evaluation's summary JSON and, beside it with the same stem, its per-image CSV.
EVALUATION_STEM = "eval-{eval_dataset}"
SUMMARY_SUFFIX, PER_IMAGE_SUFFIX = ".json", ".csv"
RUN_SUMMARY = RUN_DIR.join(EVALUATION_STEM + SUMMARY_SUFFIX)
RUN_PER_IMAGE = RUN_DIR.join(EVALUATION_STEM + PER_IMAGE_SUFFIX)
BASELINE_SUMMARY = BASELINE_DIR.join(EVALUATION_STEM + SUMMARY_SUFFIX)
BASELINE_PER_IMAGE = BASELINE_DIR.join(EVALUATION_STEM + PER_IMAGE_SUFFIX)
ACCURACY = Pattern("evaluate/accuracy.csv")


def summary_of(per_image: str | Path) -> Path:
    """The evaluation summary beside a per-image CSV."""
    return Path(per_image).with_suffix(SUMMARY_SUFFIX)


def per_image_of(summary: str | Path) -> Path:
    """The per-image CSV beside an evaluation summary."""
    return Path(summary).with_suffix(PER_IMAGE_SUFFIX)


# --------------------------------------------------------------------------- timing and simulation

TIMING = Pattern("timing/{dataset}/{model}.json")
CHUNK = "simulation/{policy}/n{objects}/chunk{chunk}"
CHUNK_TRIALS = Pattern(CHUNK + ".csv")
CHUNK_ATTEMPTS = Pattern(CHUNK + ".attempts.csv")
CHUNK_SETUP = Pattern(CHUNK + ".setup.json")
SIMULATION_SUMMARY = Pattern("simulation/summary.csv")
SIMULATION_SCENES = Pattern("simulation/scenes")  # a folder: one figure per scene
SIMULATION_PAIRED = Pattern("simulation/paired.csv")

# --------------------------------------------------------------------------- tables, figures, audit

TABLES_DIR = Pattern("paper_tables")
TABLE_NAMES = ("table2", "table3", "table3_multi", "table4", "table5", "table5_paired", "selection_bias", "paired_tests",
               "protocol_sensitivity", "seeds")
TABLE_CSV = TABLES_DIR.join("{name}.csv")
TABLE_TEX = TABLES_DIR.join("{name}.tex")
TABLE_NOTES = TABLES_DIR.join("{name}.notes.txt")
FIGURES_DIR = Pattern("figures")
FIGURE_NAMES = ("accuracy_kernels", "timing", "simulation", "training_curves")
FIGURE_FORMATS = ("png", "pdf")
FIGURE = FIGURES_DIR.join("{name}.{format}")
AUDIT_CSV = Pattern("audit.csv")
AUDIT_MD = Pattern("audit.md")
#: The audit's summary as reStructuredText: the HTML report's caption of audit.md.
AUDIT_SUMMARY = Pattern("audit_summary.rst")
#: The ``status`` of a table row (or a row of simulation/paired.csv) that was run; other rows say why they were not.
RUN = "run"

# --------------------------------------------------------------------------- the paper's released evidence

#: Records of the paper's released evidence, committed in the repository (paths from its root, not under results/):
#: one per released training log (grasprepro import-log), and the Cornell object list's (grasprepro object-list).
RELEASED_DIR = "paper_tables/released"
RELEASED_LOGS_GLOB = f"{RELEASED_DIR}/logs/*.json"
RELEASED_OBJECT_LIST = f"{RELEASED_DIR}/cgd_objects.json"

#: The paper's claims (grasprepro.paper.claims reads them) and the datasets' manifest, from the repository's root.
CLAIMS_FILE = "paper_tables/claims.yaml"
MANIFEST_FILE = "config/datasets.yaml"

# --------------------------------------------------------------------------- jobs: the stems of their logs and benchmarks

#: Where a preset's workflow writes (``<folder>/<preset>/``): its results, its jobs' logs and their benchmark files.
RESULTS_DIR, LOGS_DIR, BENCHMARKS_DIR = "results", "logs", "benchmarks"
#: The stage folder of the data jobs' logs and benchmarks, beside the presets' folders (shared: a dataset folder
#: serves every preset that names it).
DATA_STAGE = "data"
SYNTH_JOB = Pattern("synth_{folder}")
FETCH_JOB = Pattern("fetch_{folder}")
CONVERT_JOB = Pattern("convert_{folder}")
RECORD_JOB = Pattern("{dataset}")
SPLITS_JOB = Pattern("{dataset}_{split}")
PRECISION_JOB = Pattern("precision")
TRAIN_JOB = Pattern("{dataset}_{split}_{model}_fold{fold}_seed{seed}")
EVALUATE_JOB = Pattern("{dataset}_{split}_{model}_fold{fold}_seed{seed}_{eval_dataset}")
BASELINE_JOB = Pattern("baseline_{dataset}_{split}_fold{fold}_{eval_dataset}")
COLLECT_JOB = Pattern("collect")
TIMING_JOB = Pattern("{dataset}_{model}")
SIMULATE_JOB = Pattern("{policy}_n{objects}_chunk{chunk}")
SIMULATION_SUMMARY_JOB = Pattern("summary")
SIMULATION_PAIRED_JOB = Pattern("paired")
TABLES_JOB = Pattern("paper_tables")
#: A job's log, its own clock (grasprepro --job-clock) beside it, and its benchmark file: ``<stage>/<job><suffix>``.
LOG_SUFFIX, CLOCK_SUFFIX, BENCHMARK_SUFFIX = ".log", ".clock.json", ".tsv"
