"""Tables 2–5 of the paper, rebuilt from the loaded results, with the claimed values beside.

Every table row that rests on a dataset carries that dataset's name, source and image count,
and ``data`` (synthetic | real; none for a simulation policy no dataset fed) from the results'
provenance fields
(:mod:`grasprepro.report.results`); the centre-grasp baseline is a row of every accuracy table.
Accuracies are in percent: mean ± std of the per-run accuracy and a pooled Wilson 95% interval (image sampling
only); the verdict interval beside it counts runs (:class:`grasprepro.report.seeds.RunVerdict`).
The paper's protocol reports the best-on-validation checkpoint scored on the validation fold
that selected it; the tables also show the last epoch and the held-out test part.

Notes that state a finding are generated from the audit rows they summarise (and name them);
notes that describe a setting are read from the results (the metric each evaluation used, the
device each timing ran on). Groups a preset did not run appear as rows whose ``status`` is
"not run in this preset".

:data:`PAPER_ROW_FIELDS` and :data:`PAPER_COLUMNS` say where a table's CSV holds the rows and columns of the
paper's own tables (``paper_tables/structure.yaml``; :mod:`grasprepro.report.paper_structure` compares the two).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import pandas as pd

from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.evaluate.accuracy import BASELINE_ARCHITECTURE
from grasprepro.evaluate.summary import SCORINGS
from grasprepro.layout import RUN, TABLE_CSV, TABLE_NAMES, TABLE_NOTES, TABLE_TEX
from grasprepro.models.spec import FAMILY_LABELS
from grasprepro.paper.claims import CLAIM_FORMATS, Claim
from grasprepro.report.audit.data_backed import NOT_RUN, claim_matches, rows_of, run_verdict, spec_of
from grasprepro.report.audit.paired import PairedRow
from grasprepro.report.audit.rows import (
    ARCHITECTURE,
    ARITHMETIC,
    BACK_SOLVED,
    CONSISTENT,
    INCONSISTENT,
    MEASURED,
    NO_BASIS,
    NOT_COMPARABLE,
    SCENE,
    STATED_N,
    TRIAL,
    AuditRow,
)
from grasprepro.report.comparability import rehearsal_label
from grasprepro.report.paired_images import POWER
from grasprepro.report.results import GROUP_KEYS, SEED_SUMMARY_FIELDS, LoadedResults
from grasprepro.report.seeds import SPREAD_FLAG, SPREAD_RULE
from grasprepro.uncertainty import ALPHA, WILSON_ATTEMPTS_WORDS

INVALID = "invalid timing"  # the bench's figures contradicted each other (timing.timing_problems)
SYNTHETIC = "synthetic"
REAL = "real"
NO_DATA = "none"  # a row that no dataset fed: the geometric heuristic's simulation trials
REHEARSAL_NOTE = (
    "REHEARSAL: these rows come from a rehearsal of a preset (grasprepro rehearsal): its DAG on synthetic stand-ins "
    "of the datasets at minimal budgets. They show the protocol runs end to end; the audit gives them no verdict."
)
#: Where a table's CSV holds what tells the paper's rows apart (paper_tables/structure.yaml names the rows by these
#: claim fields: the architecture as claims.yaml names it, the kernel label, the dataset, the number of objects).
PAPER_ROW_FIELDS = {"model": "network", "kernels": "kernels", "dataset": "eval_dataset", "objects": "objects"}
#: Where a table's CSV holds each column of the paper's tables (paper_tables/structure.yaml names them by these ids).
PAPER_COLUMNS = {
    "accuracy": ("val_best_mean_pct",),  # the paper's protocol: best-on-validation, scored on that validation fold
    "parameters": ("parameters_full_width",),
    "validation_loss": ("val_loss_best_mean",),  # Table 2's "mean squared error", read as the validation loss
    "time_pipeline": ("pipeline_ms",),
    "time_kernel": ("forward_ms",),
    "trials": ("trials",),
    "attempts": ("attempts",),
    "slippage": ("slippage",),
    "occlusion": ("occlusion",),
    "recognition": ("recognition",),
    "success_rate": ("success_rate_pct",),
    "interval": ("ci95_lo_pct", "ci95_hi_pct"),
}
SYNTHETIC_NOTE = (
    "SYNTHETIC DATA: rows marked 'synthetic' (their provenance names a synthetic dataset) show that the pipeline "
    "runs; they are not a reproduction of any number in the paper."
)


# --------------------------------------------------------------------------- formatting


def latex_escape(text: str) -> str:
    """Escape LaTeX's special characters in plain text."""
    replacements = {
        "\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
        "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
    }
    return "".join(replacements.get(ch, ch) for ch in text)


def _missing(value: Any) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def fmt_number(value: Any, decimals: int = 1) -> str:
    return "" if _missing(value) else f"{float(value):.{decimals}f}"


def fmt_count(value: Any) -> str:
    return "" if _missing(value) else f"{int(value):,}"


def fmt_params(value: Any) -> str:
    """2,864,516 -> '2.86M'; small counts in thousands; 0 (the baseline) blank."""
    if _missing(value) or value == 0:
        return ""
    value = float(value)
    return f"{value / 1e6:.2f}M" if value >= 1e5 else f"{value / 1e3:.1f}k"


def fmt_mean_std(mean: Any, std: Any, runs: Any) -> str:
    if _missing(mean):
        return ""
    if _missing(std):
        return f"{mean:.1f} ({int(runs)} run)" if not _missing(runs) else f"{mean:.1f}"
    return f"{mean:.1f} ± {std:.1f}"


def fmt_interval(lo: Any, hi: Any) -> str:
    return "" if _missing(lo) or _missing(hi) else f"[{lo:.1f}, {hi:.1f}]"


def fmt_accuracy(record: dict, protocol: str) -> str:
    """'mean ± std [pooled Wilson lo, hi]' of one protocol column."""
    main = fmt_mean_std(record.get(f"{protocol}_mean_pct"), record.get(f"{protocol}_std_pct"), record.get(f"{protocol}_runs"))
    ci = fmt_interval(record.get(f"{protocol}_ci95_lo_pct"), record.get(f"{protocol}_ci95_hi_pct"))
    return f"{main} {ci}".strip()


def fmt_seed_spread(record: dict, prefix: str = "") -> str:
    """'3 seeds: mean 97.1, sd 1.2, range 95.8-98.3' (+ the flag) from the SEED_SUMMARY_FIELDS under `prefix`."""
    seeds = record.get(f"{prefix}seeds")
    if _missing(seeds) or _missing(record.get(f"{prefix}seed_mean_pct")):
        return ""
    if int(seeds) < 2:
        return "1 seed"
    text = (f"{int(seeds)} seeds: mean {record[f'{prefix}seed_mean_pct']:.1f}, sd {record[f'{prefix}seed_sd_pct']:.1f}, "
            f"range {record[f'{prefix}seed_min_pct']:.1f}-{record[f'{prefix}seed_max_pct']:.1f}")
    return text + (f" ({SPREAD_FLAG})" if bool(record.get(f"{prefix}seed_spread_exceeds")) else "")


def data_label(synthetic: Any, datasets: Any = None) -> str:
    """'synthetic' or 'real' from the provenance flag; ``NO_DATA`` where ``datasets`` is given and empty."""
    if _missing(synthetic) or synthetic == "":
        return ""
    if datasets is not None and (_missing(datasets) or str(datasets).strip() == ""):
        return NO_DATA
    return SYNTHETIC if bool(synthetic) else REAL


# --------------------------------------------------------------------------- the table object


@dataclass(frozen=True)
class Column:
    """One displayed column: its header, whether it shows a reproduced number, and how a CSV row becomes text."""

    header: str
    render: Callable[[dict], str]
    reproduced: bool = False


@dataclass(frozen=True)
class PaperTable:
    """A table: the CSV frame (numbers) and what the LaTeX shows (text), with caption and notes."""

    name: str
    caption: str
    frame: pd.DataFrame
    columns: tuple[Column, ...]
    notes: tuple[str, ...] = ()
    rehearsal: bool = False  # from a rehearsal (grasprepro rehearsal): every mark says so

    @property
    def synthetic_rows(self) -> pd.Series:
        if "data" not in self.frame:
            return pd.Series(False, index=self.frame.index)
        return self.frame["data"].isin([SYNTHETIC, rehearsal_label(SYNTHETIC)])

    @property
    def marker(self) -> str:
        """What a reproduced cell or header carries: "(synthetic)", or "(rehearsal, synthetic)"."""
        return "(rehearsal, synthetic)" if self.rehearsal else "(synthetic)"

    def display(self) -> pd.DataFrame:
        """The LaTeX's text cells. Reproduced columns say "(synthetic)" in the header when every run
        row is synthetic, else in each synthetic cell."""
        synthetic = self.synthetic_rows
        run_rows = self.frame["status"] == RUN if "status" in self.frame else pd.Series(True, index=self.frame.index)
        all_synthetic = bool(run_rows.any() and synthetic[run_rows].all())
        records = self.frame.to_dict("records")
        data = {}
        for column in self.columns:
            header = column.header + (f" {self.marker}" if column.reproduced and all_synthetic else "")
            cells = []
            for record, syn in zip(records, synthetic):
                text = column.render(record)
                if column.reproduced and syn and not all_synthetic and text:
                    text += f" {self.marker}"
                cells.append(text)
            data[header] = cells
        return pd.DataFrame(data)

    def all_notes(self) -> list[str]:
        precision = training_precision_note(self.frame)
        return (([REHEARSAL_NOTE] if self.rehearsal else []) + list(self.notes) + ([precision] if precision else [])
                + ([SYNTHETIC_NOTE] if self.synthetic_rows.any() else []))

    def latex(self) -> str:
        """A booktabs table (pandas Styler), caption and notes escaped."""
        shown = self.display()
        styler = shown.style.hide(axis="index").format(escape="latex").format_index(escape="latex", axis=1)
        caption = ("REHEARSAL. " if self.rehearsal else "") + ("SYNTHETIC DATA. " if self.synthetic_rows.any() else "") \
            + self.caption
        text = styler.to_latex(
            hrules=True, caption=latex_escape(caption), label=f"tab:{self.name}", environment="table",
            position_float="centering", column_format="l" * len(shown.columns),
        )
        notes = self.all_notes()
        if notes:
            block = "\\par\\smallskip\n{\\footnotesize " + " ".join(latex_escape(n) for n in notes) + "\\par}\n"
            text = text.replace("\\end{table}", block + "\\end{table}")
        return text.replace("±", "$\\pm$")


MIXED_PRECISIONS = "MIXED TRAINING PRECISIONS"


def training_precision_note(frame: pd.DataFrame) -> str | None:
    """In which dtype the networks of a table's rows trained (``train_dtypes``, from each checkpoint), and how it was
    chosen (``train_precisions``: the setting before each ':'); a table whose rows mix dtypes says so first. None
    where no row rests on a network trained here."""
    if "train_dtypes" not in frame:
        return None
    models: dict[str, set[str]] = {}
    settings: set[str] = set()
    for record in frame.to_dict("records"):
        value = record["train_dtypes"]
        dtypes = [] if _missing(value) else [d for d in str(value).split("; ") if d]
        for dtype in dtypes:
            models.setdefault(dtype, set()).add(str(record.get("model") or record.get("policy") or ""))
        precisions = record.get("train_precisions")
        if dtypes and isinstance(precisions, str):
            settings |= {p.split(":", 1)[0] for p in precisions.split("; ") if p}
    if not models:
        return None
    asked = f"; training.bf16: {', '.join(sorted(settings))}" if settings else ""
    if len(models) == 1:
        return (f"Training precision, from each checkpoint: every network here trained in {next(iter(models))} "
                f"(column train_dtypes; how it was chosen: train_precisions{asked}).")
    listed = "; ".join(f"{dtype}: {', '.join(sorted(m for m in names if m))}" for dtype, names in sorted(models.items()))
    return (f"{MIXED_PRECISIONS}: the networks of these rows trained in different dtypes ({listed}; columns "
            f"train_dtypes and train_precisions{asked}), so their numbers do not all come from one recipe.")


def _whole_numbers_as_integers(frame: pd.DataFrame) -> pd.DataFrame:
    """Float columns holding only whole numbers as nullable integers, so the CSV reads 2800000 rather than 2.8e+06."""
    out = frame.copy()
    for column in out.columns:
        values = out[column]
        if pd.api.types.is_float_dtype(values) and values.notna().any():
            present = values.dropna()
            if (present % 1 == 0).all() and (present.abs() < 2**53).all():
                out[column] = values.astype("Int64")
    return out


def write_table(table: PaperTable, root: str | Path) -> tuple[Path, Path]:
    """Write the table's CSV, LaTeX and notes under the results folder `root` (:data:`grasprepro.layout.TABLE_CSV`,
    ``TABLE_TEX``, ``TABLE_NOTES``: ``paper_tables/<name>.*``); return the CSV's and the LaTeX's paths."""
    root = Path(root)
    csv_path, tex_path = root / TABLE_CSV.format(name=table.name), root / TABLE_TEX.format(name=table.name)
    frame = _whole_numbers_as_integers(table.frame)
    with atomic_path(csv_path) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.6g")
    write_text_atomic(tex_path, table.latex())
    write_text_atomic(root / TABLE_NOTES.format(name=table.name), "\n".join(table.all_notes()) + "\n")
    return csv_path, tex_path


# --------------------------------------------------------------------------- notes from results and audit rows


def accuracy_note(results: LoadedResults) -> str:
    from grasprepro.evaluate.metric import MetricSettings

    metric = MetricSettings(**results.metric)
    return (f"Accuracy: rectangle metric ({metric.describe()}; exact polygon IoU), percent; mean ± std over trainings "
            "(folds x seeds), then the pooled Wilson 95% interval in brackets, which counts image sampling only (val "
            "folds added; repeated scores of the same test images averaged, never rounded). " + VERDICT_NOTE + " The paper's protocol reports the best-on-validation checkpoint scored on the "
            "fold that selected it; 'gap' = that minus the same checkpoint on the held-out test split (the selection "
            "bias). The centre baseline is one horizontal grasp at the crop's centre (the crop is centred on the "
            f"ground truth), its opening the median of the fold's training rectangles. {width_target_note(results)}")


VERDICT_NOTE = ("Verdict interval (columns verdict_lo, verdict_hi, verdict_rule; the run is the unit): a run is one "
                "seed of the whole protocol, its folds pooled; from the mean m and sd s (ddof = 1) of the r run "
                "accuracies, the prediction interval for another mean of r_p runs, m ± t(0.975, r - 1) * s * sqrt(1/r + 1/r_p), "
                "r_p from the runs condition of the claim about the row (claims.yaml; 1 where it states none, or "
                "without a claim); none from one run. The audit judges a claimed accuracy by it.")
SEED_NOTE = ("Across seeds (column 'across seeds'): each seed's accuracy is its folds pooled; mean and sd (ddof = 1) "
             "and range (min-max) of those per-seed accuracies, percent; the per-seed values and their Wilson 95% "
             f"intervals are in the table 'seeds'. Flag '{SPREAD_FLAG}': {SPREAD_RULE}.")


def seed_note(results: LoadedResults) -> str:
    """The across-seed definition, and which groups' spread exceeds the binomial interval (read from the results)."""
    flagged = results.seeds[results.seeds["seed_spread_exceeds"].astype(bool)] if not results.seeds.empty else results.seeds
    found = sorted({f"{r['model']} on {r['eval_dataset']} ({r['scoring']})" for r in flagged.to_dict("records")})
    return SEED_NOTE + (f" Flagged here: {'; '.join(found)}." if found else " No group is flagged here.")


WIDTH_TARGET_MEANINGS = {
    "public": "clip(length, 0, size/2) / (size/2), as GR-ConvNet's data code trains it",
    "scale150": "length / 150 (not the public code's: its post-processing's x150 then gives the opening in pixels)",
}


def width_target_note(results: LoadedResults) -> str:
    """Which width target the trained models used (``training.width_target``, from each run's checkpoint)."""
    used = sorted({str(w) for w in results.accuracy["width_target"] if isinstance(w, str) and w})
    if not used:
        return "Width target: no trained model in these results."
    return "Width target (training.width_target): " + "; ".join(
        f"{w} = {WIDTH_TARGET_MEANINGS.get(w, 'unknown setting')}" for w in used) + "."


def _verdict_summary(rows: Sequence[AuditRow]) -> str:
    counts = {v: sum(r.verdict == v for r in rows) for v in (CONSISTENT, INCONSISTENT, NOT_COMPARABLE)}
    return ", ".join(f"{n} {v}" for v, n in counts.items() if n) or "no verdict"


def params_note(audit: Sequence[AuditRow], table: str) -> str:
    """What the audit found about the parameter counts this table's claims print."""
    prefix = {"table2": "t2.", "table3": "t3.", "table4": "t4."}[table]
    rows = [r for r in rows_of(audit, prefix) if r.basis == ARCHITECTURE]
    found = "; ".join(f"{r.quantity}: {r.reproduced:,.0f} vs the printed {r.claimed:,.0f}, {r.verdict}" for r in rows)
    return ("Parameters: of the architecture at full width, as the paper counts them ('trained': the models this preset "
            f"trained). Audit ({', '.join(sorted({r.claim_id for r in rows}))}): {found}." if rows else
            "Parameters: of the architecture at full width, as the paper counts them.")


def timing_note(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow], table: str) -> str:
    """The devices timed on, and what the audit found about this table's timing claims."""
    devices = sorted(set(results.timing["device_name"] + " (" + results.timing["device"] + ")")) if not results.timing.empty else []
    timing_ids = {c.id for c in claims if "timing" in c.checks and c.bound is None and c.table == table}
    timing_rows = [r for r in audit if r.claim_id in timing_ids and r.basis == MEASURED]
    measured = f"measured on {', '.join(devices)}" if devices else "no timing in this preset"
    return (f"Time per image, median over repeats, {measured}, of the best-on-validation checkpoint on its dataset's own "
            "images: forward = the network alone (kernel time); pipeline = files to rectangles; re-implemented public loop = "
            f"a re-implementation of the public evaluation loop, timed the way that loop times itself. Audit of this table's timing claims "
            f"({', '.join(sorted(timing_ids)) or 'none'}): {_verdict_summary(timing_rows)}.")


SIMULATION_RATE_NOTE = (
    "Success rate = successful attempts over all attempts. Its interval counts trials: a bootstrap over trials (whole "
    "trials resampled with all their attempts; columns attempt_ci_lo, attempt_ci_hi, attempt_ci_method, percent), "
    "because the attempts of one trial are sequential on one scene, a failed attempt leaves the scene as it was and "
    "five successive failures end the trial. The Wilson 95% interval over attempts stands beside it (ci95_lo_pct, "
    f"ci95_hi_pct): it {WILSON_ATTEMPTS_WORDS}. The share of trials cleared has its Wilson interval over trials.")


def simulation_note(audit: Sequence[AuditRow]) -> str:
    """What the audit found about Table 5's intervals (the Wilson rows at the stated n and back-solved)."""
    stated = [r for r in rows_of(audit, "t5.sim.") if r.hypothesis == STATED_N]
    solved = [r for r in rows_of(audit, "t5.sim.") if r.hypothesis == BACK_SOLVED]
    if not stated:
        return SIMULATION_RATE_NOTE
    ok = sum(r.verdict == CONSISTENT for r in stated)
    return (f"{SIMULATION_RATE_NOTE} Audit of the paper's Table 5 (the paper's per-attempt Wilson intervals assume "
            f"independent attempts): {ok} of its {len(stated)} printed intervals are consistent with its stated number of trials "
            f"({', '.join(r.claim_id for r in stated)}); back-solved, {sum(r.verdict == CONSISTENT for r in solved)} of "
            f"{len(solved)} fit some number of attempts (see the audit's 'why' for each).")


# --------------------------------------------------------------------------- rows


def _provenance_fields(group: dict) -> dict:
    return {"data": data_label(group["synthetic"]), "train_source": group["train_source"],
            "train_images": group["train_images"], "eval_source": group["eval_source"], "eval_images": group["eval_images"],
            "eval_crop_size": group["eval_crop_size"], "input_size": group["input_size"],
            "width_target": group["width_target"], "devices": group["devices"], "commits": group["commits"],
            "weights": group["weights"], "dtypes": group["dtypes"], "torch_versions": group["torch_versions"],
            "harness_versions": group["harness_versions"], "train_dtypes": group["train_dtypes"],
            "train_precisions": group["train_precisions"]}


ACCURACY_CSV_FIELDS = [f"{p}_{s}" for p in SCORINGS for s in ("mean_pct", "std_pct", "runs", "n", "ci95_lo_pct", "ci95_hi_pct")]


def _accuracy_row(group: dict) -> dict:
    spec = spec_of(group)
    row = {
        **_provenance_fields(group), "status": RUN, "train_dataset": group["train_dataset"],
        "eval_dataset": group["eval_dataset"], "format": group["eval_format"], "split": group["split"],
        "split_mode": group["split_mode"], "model": group["model"], "network": group["architecture"],
        "architecture": group["description"] if spec is None
        else spec.label, "kernels": spec.kernels_label if spec else "", "trainings": group["runs"],
        "parameters_full_width": group["parameters_full_width"], "parameters_trained": group["parameters_trained"],
        "protocol": group["protocol"],
    }
    row.update({key: group[key] for key in ACCURACY_CSV_FIELDS})
    row["selection_gap_pct"] = group["selection_gap_pct"]
    return row


#: The verdict block of an accuracy row (the run as the unit): runs (r), their mean and sd, the prediction interval for a
#: mean of r_p runs, and the rule in words (:class:`grasprepro.report.seeds.RunVerdict`).
VERDICT_FIELDS = ("runs", "mean_pct", "between_run_sd_pct", "verdict_lo", "verdict_hi", "verdict_rule")


def _verdict_claim(claims: Sequence[Claim]) -> Claim | None:
    """The claim whose runs condition sets r_p: the first naming one number of runs, else the first, else none."""
    for claim in claims:
        runs = claim.condition("runs")
        if runs is not None and runs.values is not None and len(runs.values) == 1:
            return claim
    return claims[0] if claims else None


def verdict_fields(group: dict, scoring: str, claims: Sequence[Claim]) -> dict:
    """:data:`VERDICT_FIELDS` of one group scored one way, r_p from the claims about it (:func:`_verdict_claim`),
    with the scoring and the claim they rest on."""
    claim = _verdict_claim(claims)
    if _missing(group.get(f"{scoring}_seeds")):
        return {"verdict_scoring": scoring, "verdict_claim": "", **dict.fromkeys(VERDICT_FIELDS[:-1], math.nan),
                "verdict_rule": NOT_RUN}
    verdict = run_verdict(claim, group, scoring)
    lo, hi = verdict.interval or (math.nan, math.nan)
    return {"verdict_scoring": scoring, "verdict_claim": claim.id if claim else "", "runs": verdict.runs,
            "mean_pct": verdict.mean_pct, "between_run_sd_pct": verdict.sd_pct, "verdict_lo": lo, "verdict_hi": hi,
            "verdict_rule": verdict.rule}


def _verdict_column() -> Column:
    return Column("verdict interval (runs as units), %", lambda r: fmt_interval(r.get("verdict_lo"), r.get("verdict_hi"))
                  or ("one run: none" if r.get("runs") == 1 else ""), reproduced=True)


def _seed_fields(group: dict, protocols: Sequence[str]) -> dict:
    """The across-seed columns of `protocols` (``<protocol>_seeds``, ``<protocol>_<SEED_SUMMARY_FIELDS>``) and
    ``seed_note``: the flag of every protocol whose spread exceeds the binomial interval."""
    fields = {f"{p}_{name}": group[f"{p}_{name}"] for p in protocols for name in ("seeds", *SEED_SUMMARY_FIELDS)}
    flagged = [p for p in protocols if bool(group[f"{p}_seed_spread_exceeds"])]
    fields["seed_note"] = "; ".join(f"{p}: {SPREAD_FLAG}" for p in flagged)
    return fields


def _seed_column(protocols: Sequence[str]) -> Column:
    """The displayed across-seed summary of `protocols`, one part per protocol."""
    short = {"val_best": "val", "val_last": "val, last", "test_best": "test", "test_last": "test, last"}

    def render(r: dict) -> str:
        parts = [(short[p], fmt_seed_spread(r, f"{p}_")) for p in protocols]
        return "; ".join(f"{name}: {text}" for name, text in parts if text)
    return Column("across seeds, %", render, reproduced=True)


def _not_run_row(**fields: Any) -> dict:
    return {"data": "", "status": NOT_RUN, **fields}


def _claims_for(claims: Sequence[Claim], group: dict, check: str, table: str | None, dataset: str | None) -> list[Claim]:
    spec = spec_of(group)
    return [c for c in claims if check in c.checks and claim_matches(c, spec) and (table is None or c.table == table)
            and (dataset is None or c.dataset == dataset)]


def _first_claimed(claims: Sequence[Claim]) -> float:
    values = [c.claimed for c in claims if c.claimed is not None]
    return float(values[0]) if values else math.nan


def _ids(claims: Iterable[Claim]) -> str:
    return "; ".join(c.id for c in claims)


def _accuracy_columns(protocols: Sequence[str]) -> list[Column]:
    headers = {"val_best": "best-on-val, val (paper protocol)", "val_last": "last epoch, val",
               "test_best": "best-on-val, test", "test_last": "last epoch, test"}
    return [Column(headers[p] + ", %", lambda r, p=p: fmt_accuracy(r, p), reproduced=True) for p in protocols]


def _status_or(render: Callable[[dict], str]) -> Callable[[dict], str]:
    """Show the status in place of a value on a 'not run' row."""
    return lambda r: r.get("status", RUN) if r.get("status") == NOT_RUN else render(r)


def _dataset_cell(r: dict) -> str:
    if not r.get("eval_dataset"):
        return f"({r['format']} format)"
    return f"{r['eval_dataset']} ({fmt_count(r.get('eval_images'))} images)"


def _in_format(results: LoadedResults, fmt: str, transfer: bool = False) -> pd.DataFrame:
    p = results.protocols
    if p.empty:
        return p
    return p[(p["transfer"] == transfer) & (p["eval_format"] == fmt)]


# --------------------------------------------------------------------------- the tables


VAL_LOSS_NOTE = ("Val loss: the training's validation loss (GR-ConvNet's loss: smooth-L1 on each of the four maps, "
                 "summed, averaged over the validation fold) at the best-on-validation epoch, mean over runs. The paper's "
                 "Table 2 compares a 'mean squared error' that its text does not define; read as this loss (see "
                 "paper_tables/structure.yaml), which is not a mean squared error.")


def best_epoch_val_loss(results: LoadedResults, group: dict) -> float:
    """Mean over the group's runs of the validation loss at the epoch of its best-on-validation checkpoint (from the
    runs' metrics.csv); NaN where no run's curve holds that epoch (the baseline, a preset without metrics)."""
    acc, curves = results.accuracy, results.curves
    if curves.empty or acc.empty:
        return math.nan
    same = (acc[GROUP_KEYS] == pd.Series({k: group[k] for k in GROUP_KEYS})).all(axis=1)
    best = acc.loc[same & (acc["checkpoint"] == "best") & (acc["part"] == "val"), ["fold", "seed", "epoch"]].drop_duplicates()
    runs = curves[(curves["dataset"] == group["train_dataset"]) & (curves["split"] == group["split"])
                  & (curves["model"] == group["model"])]
    found = runs.merge(best, on=["fold", "seed", "epoch"])["val_loss"]
    return float(found.mean()) if len(found) else math.nan


def table2(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow]) -> PaperTable:
    """GR-AttNet kernel pairs on the Cornell- and Jacquard-format datasets, with the baseline beside."""
    rows = []
    for fmt in ("cornell", "jacquard"):
        part = _in_format(results, fmt)
        part = part[part["architecture"].isin(["grattnet", BASELINE_ARCHITECTURE])] if not part.empty else part
        if part.empty or not (part["architecture"] == "grattnet").any():
            rows.append(_not_run_row(format=fmt, architecture="GR-AttNet (any kernel pair)"))
            continue
        for group in part.to_dict("records"):
            acc = _claims_for(claims, group, "accuracy", "Table 2", fmt)
            params = _claims_for(claims, group, "params", "Table 2", None)
            rows.append({**_accuracy_row(group), **verdict_fields(group, "val_best", acc),
                         "val_loss_best_mean": best_epoch_val_loss(results, group),
                         "claimed_accuracy_pct": _first_claimed(acc), "claimed_parameters": _first_claimed(params),
                         "claim_ids": _ids(acc + params)})
    columns = [
        Column("data", lambda r: r["data"]),
        Column("dataset", _dataset_cell),
        Column("split", _status_or(lambda r: f"{r['split']} ({r['split_mode']})")),
        Column("model", lambda r: r.get("kernels") or r.get("architecture", "")),
        Column("runs", lambda r: fmt_count(r.get("runs"))),
        Column("params", lambda r: fmt_params(r.get("parameters_full_width"))),
        Column("claimed params", lambda r: fmt_params(r.get("claimed_parameters"))),
        *_accuracy_columns(["val_best", "val_last", "test_best"]),
        _verdict_column(),
        Column("gap", lambda r: fmt_number(r.get("selection_gap_pct")), reproduced=True),
        Column("claimed, %", lambda r: fmt_number(r.get("claimed_accuracy_pct"))),
        Column("val loss, best epoch", lambda r: fmt_number(r.get("val_loss_best_mean"), 4), reproduced=True),
    ]
    notes = (accuracy_note(results), params_note(audit, "table2"), VAL_LOSS_NOTE)
    return PaperTable("table2", "Table 2: attention kernel pairs of GR-AttNet on the Cornell- and Jacquard-format datasets.",
                      _frame(rows), tuple(columns), notes)


def _timing_fields(results: LoadedResults, dataset: str, model: str) -> dict:
    t = results.timing
    match = t[(t["dataset"] == dataset) & (t["model"] == model)] if not t.empty else t
    if match.empty:
        return {"timing_status": NOT_RUN}
    row = match.iloc[0]
    if not row["valid"]:
        return {"timing_status": INVALID, "timing_invalid_reasons": row["invalid_reasons"]}
    return {"timing_status": RUN, "timing_device": f"{row['device_name']} ({row['device']}, {row['dtype']})",
            "timing_weights": row["weights"], "forward_ms": row["forward_ms_median"], "pipeline_ms": row["pipeline_ms_median"],
            "reference_pipeline_ms": row["reference_pipeline_ms_median"], "gflop": row["gflop"]}


def comparison_table(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow], fmt: str, name: str,
                     table: str) -> PaperTable:
    """Tables 3 and 4: every model (and the baseline) on the `fmt`-format datasets: accuracy, parameters, time."""
    part = _in_format(results, fmt)
    dataset = {"cornell": "cornell", "jacquard": "jacquard"}[fmt]
    rows = []
    if part.empty:
        rows.append(_not_run_row(format=fmt, architecture="any model"))
    for group in part.to_dict("records"):
        acc = _claims_for(claims, group, "accuracy", table, dataset)
        params = _claims_for(claims, group, "params", table, None)
        timing = _claims_for(claims, group, "timing", table, dataset)
        kernel = [c for c in timing if c.measures == "kernel"]
        pipeline = [c for c in timing if c.measures == "pipeline" and c.bound is None]
        rows.append({**_accuracy_row(group), **verdict_fields(group, "val_best", acc),
                     **_seed_fields(group, ("val_best", "test_best")),
                     **_timing_fields(results, group["eval_dataset"], group["model"]), **_label_free_fields(results, group),
                     "claimed_accuracy_pct": _first_claimed(acc), "claimed_parameters": _first_claimed(params),
                     "claimed_kernel_ms": _first_claimed(kernel), "claimed_pipeline_ms": _first_claimed(pipeline),
                     "claim_ids": _ids(acc + params + timing)})

    def timing_cell(key: str, say_not_run: bool = False) -> Callable[[dict], str]:
        def render(r: dict) -> str:
            if r.get("timing_status") == NOT_RUN:
                return NOT_RUN if say_not_run and r.get("parameters_full_width") else ""
            if r.get("timing_status") == INVALID:
                return INVALID if say_not_run else ""
            return fmt_number(r.get(key))
        return render

    def claimed_times(r: dict) -> str:
        cells = [fmt_number(r.get(k), 0) for k in ("claimed_kernel_ms", "claimed_pipeline_ms")]
        return " / ".join(c or "-" for c in cells) if any(cells) else ""

    columns = [
        Column("data", lambda r: r["data"]),
        Column("dataset", _dataset_cell),
        Column("split", _status_or(lambda r: f"{r['split']} ({r['split_mode']})")),
        Column("model", lambda r: r.get("architecture", "")),
        Column("runs", lambda r: fmt_count(r.get("runs"))),
        Column("params", lambda r: fmt_params(r.get("parameters_full_width"))),
        Column("claimed params", lambda r: fmt_params(r.get("claimed_parameters"))),
        *_accuracy_columns(["val_best", "test_best"]),
        _verdict_column(),
        _label_free_column(),
        _seed_column(("val_best", "test_best")),
        Column("claimed, %", lambda r: fmt_number(r.get("claimed_accuracy_pct"))),
        Column("forward ms", timing_cell("forward_ms", say_not_run=True)),
        Column("pipeline ms", timing_cell("pipeline_ms")),
        Column("re-implemented public loop ms", timing_cell("reference_pipeline_ms")),
        Column("claimed kernel / pipeline ms", claimed_times),
    ]
    titles = {"table3": "Table 3: the Cornell comparison.", "table4": "Table 4: the Jacquard comparison."}
    notes = (accuracy_note(results), params_note(audit, name), timing_note(results, claims, audit, table), LABEL_FREE_NOTE,
             seed_note(results))
    return PaperTable(name, titles[name], _frame(rows), tuple(columns), notes)


def multi_table(results: LoadedResults, claims: Sequence[Claim]) -> PaperTable:
    """Models trained on one dataset, scored on every image of a multi-object dataset, with the baseline."""
    part = _in_format(results, "multi", transfer=True)
    rows = []
    if part.empty:
        rows.append(_not_run_row(format="multi", architecture="any model"))
    for group in part.to_dict("records"):
        acc = _claims_for(claims, group, "accuracy", None, "multi-cornell")
        rows.append({**_accuracy_row(group), **verdict_fields(group, "test_best", acc),
                     **_seed_fields(group, ("test_best", "test_last")),
                     **_label_free_fields(results, group), "claimed_accuracy_pct": _first_claimed(acc),
                     "claim_ids": _ids(acc)})
    columns = [
        Column("data", lambda r: r["data"]),
        Column("trained on", _status_or(lambda r: f"{r['train_dataset']} ({r['split']}, {fmt_count(r['train_images'])} images)")),
        Column("scored on", _dataset_cell),
        Column("view", lambda r: f"crop {r['eval_crop_size']} -> {r['input_size']}" if r.get("eval_crop_size") else ""),
        Column("model", lambda r: r.get("architecture", "")),
        Column("runs", lambda r: fmt_count(r.get("runs"))),
        *_accuracy_columns(["test_best", "test_last"]),
        _verdict_column(),
        _label_free_column(),
        _seed_column(("test_best", "test_last")),
        Column("claimed, %", lambda r: fmt_number(r.get("claimed_accuracy_pct"))),
    ]
    note = ("Every image of the multi-object set is scored ('test') at that set's own crop (column 'view'), resized to the "
            "network's input; the checkpoint is the best on the training set's own validation fold, so no selection "
            "looks at these images. " + accuracy_note(results))
    return PaperTable("table3_multi", "Multi-object Cornell: models trained on a Cornell-format set, scored on a "
                      "multi-object set.", _frame(rows), tuple(columns), (note, LABEL_FREE_NOTE, seed_note(results)))


def _simulation_claims(claims: Sequence[Claim], objects: int) -> list[Claim]:
    return [c for c in claims if "simulation" in c.checks and c.objects == objects and c.interval is not None]


def table5(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow]) -> PaperTable:
    """PyBullet grasp trials per policy and number of objects, Wilson intervals beside the paper's."""
    rows = []
    if results.simulation is None:
        rows.append(_not_run_row(objects=math.nan))
    else:
        for s in results.simulation.to_dict("records"):
            matched = _simulation_claims(claims, int(s["objects"]))
            claim = matched[0] if matched else None
            rows.append({
                "data": data_label(s["prov_synthetic"], s["prov_train_datasets"]), "status": RUN, "objects": s["objects"], "policy": s["policy"],
                "policy_architecture": s["policy_architecture"], "network": s["policy_architecture"],
                "policy_scale": s["policy_scale"],
                "trained_on": s["prov_train_datasets"], "weights": s["prov_weights"],
                "train_dtypes": s["prov_train_dtype"], "train_precisions": s["prov_train_precision"],
                "device": f"{s['prov_device_name']} ({s['prov_device']})", "torch": s["prov_torch"],
                "commit": s["prov_commit"], "trials": s["trials"],
                "attempts": s["attempts"], "successes": s["successes"], "trial_successes": s["trial_successes"],
                "trial_success_rate_pct": 100.0 * s["trial_success_rate"], "success_rate_pct": s["success_rate_pct"],
                "attempt_ci_lo": s["attempt_ci_lo_pct"], "attempt_ci_hi": s["attempt_ci_hi_pct"],
                "attempt_ci_method": s["attempt_ci_method"],
                "ci95_lo_pct": s["ci95_lo_pct"], "ci95_hi_pct": s["ci95_hi_pct"], "ci95_method": s["ci_method"],
                **{c: s[c] for c in ("slippage", "occlusion", "recognition")},
                "claimed_trials": claim.trials if claim else math.nan,
                "claimed_rate_pct": claim.claimed if claim and claim.claimed is not None else math.nan,
                "claimed_ci95_lo_pct": claim.interval[0] if claim else math.nan,
                "claimed_ci95_hi_pct": claim.interval[1] if claim else math.nan,
                "claim_ids": _ids(matched),
            })
    columns = [
        Column("data", lambda r: r["data"]),
        Column("objects", _status_or(lambda r: fmt_count(r["objects"]))),
        Column("policy", lambda r: r.get("policy", "")),
        Column("trained on", lambda r: "" if _missing(r.get("trained_on")) else str(r.get("trained_on") or "")),
        Column("trials", lambda r: fmt_count(r.get("trials"))),
        Column("attempts", lambda r: fmt_count(r.get("attempts"))),
        Column("successes", lambda r: fmt_count(r.get("successes"))),
        Column("success, % [bootstrap over trials]", lambda r: f"{fmt_number(r.get('success_rate_pct'))} "
               f"{fmt_interval(r.get('attempt_ci_lo'), r.get('attempt_ci_hi'))}".strip(), reproduced=True),
        Column("Wilson 95% over attempts (assumes independent attempts)",
               lambda r: fmt_interval(r.get("ci95_lo_pct"), r.get("ci95_hi_pct")), reproduced=True),
        Column("slippage", lambda r: fmt_count(r.get("slippage"))),
        Column("occlusion", lambda r: fmt_count(r.get("occlusion"))),
        Column("recognition", lambda r: fmt_count(r.get("recognition"))),
        Column("claimed trials", lambda r: fmt_count(r.get("claimed_trials"))),
        Column("claimed, % [95%]", lambda r: f"{fmt_number(r.get('claimed_rate_pct'))} "
               f"{fmt_interval(r.get('claimed_ci95_lo_pct'), r.get('claimed_ci95_hi_pct'))}".strip()),
    ]
    return PaperTable("table5", "Table 5: simulated grasping (PyBullet) per policy and number of objects.", _frame(rows),
                      tuple(columns), (simulation_note(audit),))


def _fmt_p(value: Any) -> str:
    return "" if _missing(value) else f"{float(value):.3g}"


def _comparison_claims(claims: Sequence[Claim]) -> list[Claim]:
    """Simulation claims about GR-CNN (a GR-AttNet-beats-GR-CNN claim would name it); claims.yaml holds none today."""
    return [c for c in claims if "simulation" in c.checks and c.model == "grcnn"]


def table5_paired(results: LoadedResults, claims: Sequence[Claim]) -> PaperTable:
    """Every two CNN policies on the same scenes per number of objects: McNemar on tables cleared (the trial as the
    unit), the sign-flip test on per-scene success shares (the scene as the unit)."""
    from grasprepro.report.comparability import SIMULATOR_WORDS

    linked = _comparison_claims(claims)
    verdict = f"{NOT_COMPARABLE}: {SIMULATOR_WORDS}" if linked else ""
    paired = results.simulation_paired
    if paired is None:
        rows = [_not_run_row(n_objects=math.nan)]
    else:
        rows = [{**r, "data": data_label(r["prov_synthetic"]) if r["status"] == RUN else "",
                 "claim_ids": _ids(linked), "verdict": verdict} for r in paired.to_dict("records")]

    def scene_cell(r: dict) -> str:
        if r["status"] != RUN or _missing(r.get("scene_difference_pct")):
            return ""
        return (f"{r['scene_difference_pct']:+.1f} {fmt_interval(r.get('scene_ci95_lo'), r.get('scene_ci95_hi'))}, "
                f"p = {_fmt_p(r.get('scene_p'))} ({fmt_count(r.get('scenes'))} scenes)")

    columns = [
        Column("data", lambda r: r["data"]),
        Column("objects", _status_or(lambda r: r["status"] if r["status"] != RUN else fmt_count(r["n_objects"]))),
        Column("policy A", lambda r: r.get("policy_a", "") if r["status"] == RUN else ""),
        Column("policy B", lambda r: r.get("policy_b", "") if r["status"] == RUN else ""),
        Column("trials", lambda r: fmt_count(r.get("trials"))),
        Column("both cleared", lambda r: fmt_count(r.get("both_cleared"))),
        Column("only A", lambda r: fmt_count(r.get("only_a")), reproduced=True),
        Column("only B", lambda r: fmt_count(r.get("only_b")), reproduced=True),
        Column("neither", lambda r: fmt_count(r.get("neither"))),
        Column("McNemar p", lambda r: _fmt_p(r.get("mcnemar_p")), reproduced=True),
        Column("attempts A / B", lambda r: f"{fmt_count(r['attempts_a'])} / {fmt_count(r['attempts_b'])}"
               if r["status"] == RUN else ""),
        Column("successes A / B", lambda r: f"{fmt_count(r['successes_a'])} / {fmt_count(r['successes_b'])}"
               if r["status"] == RUN else ""),
        Column("per-scene share, A - B, pp [95%], sign-flip p", scene_cell, reproduced=True),
    ]
    claim_words = (f"Linked claims ({_ids(linked)}): {verdict}." if linked else
                   "The paper states no simulated comparison of GR-AttNet with GR-CNN (claims.yaml has no simulation "
                   "claim about GR-CNN), so no row carries a verdict.")
    return PaperTable("table5_paired", "Table 5, paired: two CNN policies on the same simulated scenes.", _frame(rows),
                      tuple(columns), (f"{SIMULATION_PAIRED_NOTE} {claim_words}",))


SIMULATION_PAIRED_NOTE = (
    "Paired by scene: trial i of every policy starts from the same objects in the same poses (the scene depends only on "
    "the seed, the number of objects and the trial index). Tables cleared, the trial as the unit: 'cleared' = the "
    "table was cleared before five successive failures; exact McNemar test (scipy's binomial test of 'only A' against "
    "'only B' at 1/2). Per-scene success share, the scene as the unit: each scene's successful attempts over its "
    "attempts, A's minus B's (percentage points); their mean with a bootstrap interval over scenes (scene_ci95_lo, "
    "scene_ci95_hi, scene_interval_method) and the paired sign-flip test of the per-scene differences (scene_p, "
    "scene_test; a scene where a policy made no attempt is skipped and counted). No test counts attempts as units: the "
    "attempts of one trial are sequential on one scene, a failed attempt leaves the scene as it was, and the stop "
    "after five successive failures ties the number of attempts to their outcomes.")


def selection_bias_table(results: LoadedResults) -> PaperTable:
    """Every group: best-on-val and last epoch, each on val and on the held-out test part."""
    rows = [dict(_accuracy_row(g), last_vs_best_val_pct=g["last_vs_best_val_pct"]) for g in results.protocols.to_dict("records")]
    columns = [
        Column("data", lambda r: r["data"]),
        Column("trained on", lambda r: r["train_dataset"]),
        Column("scored on", _dataset_cell),
        Column("split", lambda r: r["split"]),
        Column("model", lambda r: r["architecture"]),
        Column("trainings", lambda r: fmt_count(r["trainings"])),
        *_accuracy_columns(list(SCORINGS)),
        Column("gap (val - test)", lambda r: fmt_number(r.get("selection_gap_pct")), reproduced=True),
    ]
    note = ("Selection bias: the paper reports the best validation accuracy over all epochs, which selects on the numbers "
            "it reports. The held-out test split, never used for selection, shows what that choice adds. "
            + accuracy_note(results))
    return PaperTable("selection_bias", "The selection gap: best-on-validation against last epoch and held-out test.",
                      _frame(rows), tuple(columns), (note,))


#: The machine-readable columns of every paired comparison (paired_tests.csv), whatever its unit.
PAIRED_TEST_COLUMNS = ("unit", "test", "n_units", "nonzero", "difference_pct", "ci95_lo", "ci95_hi", "interval_method",
                       "p_value", "p_mc_error", "detectable_pct", "between_image_var", "between_run_var")
PAIRED_NOTE = (
    "Paired comparisons of GR-AttNet and GR-CNN, each row with its unit (column 'unit'). Image (the rows that decide): "
    "for each image, each model's share of correct scorings over its runs (seeds, and folds wherever several score "
    "the image); the paired sign-flip test of the per-image differences (scipy's permutation_test, exact where the "
    "nonzero differences are few enough to enumerate, else 100,000 random flips with their seed and the Monte-Carlo "
    "error p_mc_error); difference_pct the mean per-image difference, ci95_lo/ci95_hi its bootstrap interval over "
    "images. An image is one unit however many runs scored it, and no seed is paired with a seed of the other model. "
    f"detectable_pct: the smallest true difference this design detects at alpha = {ALPHA:g} (two-sided) with power "
    f"{POWER:g}, from simulation under a logistic model with a random intercept per image shared by every run of both "
    "models, fitted to these per-image results; its fitted between-image and between-run variances (logit scale) "
    "beside it. Rows of one seed pair ('seed s alone', exact McNemar: b = images only GR-AttNet gets right, c = images "
    "only GR-CNN gets right) describe that pair only; no test pools them. Data-free rows (arithmetic) ask whether the "
    "paper's own numbers could show the improvement at its sample size (best case: every disagreement favours "
    "GR-AttNet). Trial and scene rows: the two CNN policies on the same simulated scenes (table5_paired): tables "
    "cleared (exact McNemar, the trial as the unit) and the per-scene success share (sign-flip test, the scene as the "
    "unit).")


def _paired_audit_record(r: AuditRow) -> dict:
    """A paired_tests row from a paired audit row (its PairedRow numbers where it has them)."""
    kind = {NO_BASIS: "", ARITHMETIC: "arithmetic", MEASURED: REAL}.get(r.basis, "")  # none: not run, no data
    numbers = r if isinstance(r, PairedRow) else None
    interval = r.interval if r.unit else None
    return {"data": SYNTHETIC if r.synthetic else kind, "status": RUN if r.reproduced is not None else NOT_RUN,
            "claim_id": r.claim_id, "quantity": r.quantity, "unit": r.unit,
            "test": numbers.test if numbers else "", "n_units": numbers.n_units if numbers else None,
            "nonzero": numbers.nonzero if numbers else None,
            "difference_pct": numbers.difference_pct if numbers else None,
            "ci95_lo": interval[0] if interval else None, "ci95_hi": interval[1] if interval else None,
            "interval_method": r.interval_method, "p_value": numbers.p_value if numbers else None,
            "p_mc_error": numbers.p_mc_error if numbers else None, "detectable_pct": r.detectable_pct,
            "between_image_var": numbers.image_variance if numbers else None,
            "between_run_var": numbers.run_variance if numbers else None,
            "verdict": r.verdict_text, "why": r.why, "source": r.data}


def _simulation_paired_records(results: LoadedResults) -> list[dict]:
    """Two paired_tests rows per policy pair and number of objects: tables cleared (trial) and per-scene shares."""
    paired = results.simulation_paired
    if paired is None:
        return []
    rows = []
    for r in paired[paired["status"] == RUN].to_dict("records"):
        where = f"policies {r['policy_a']} vs {r['policy_b']}, {int(r['n_objects'])} object(s), the same scenes"
        common = {"data": data_label(r["prov_synthetic"]), "status": RUN, "claim_id": "", "verdict": "", "why": "",
                  "source": f"simulation, policies trained on {r['train_datasets_a']} and {r['train_datasets_b']}"}
        trials = int(r["trials"])
        rows.append({**common, "quantity": f"{where}: tables cleared", "unit": TRIAL,
                     "test": "exact McNemar on tables cleared", "n_units": trials,
                     "nonzero": int(r["only_a"] + r["only_b"]),
                     "difference_pct": 100.0 * (r["only_a"] - r["only_b"]) / trials if trials else math.nan,
                     "p_value": r["mcnemar_p"], "p_mc_error": 0.0})
        rows.append({**common, "quantity": f"{where}: per-scene success share", "unit": SCENE, "test": r["scene_test"],
                     "n_units": int(r["scenes"]), "nonzero": int(r["scenes_nonzero"]),
                     "difference_pct": r["scene_difference_pct"], "ci95_lo": r["scene_ci95_lo"],
                     "ci95_hi": r["scene_ci95_hi"], "interval_method": r["scene_interval_method"],
                     "p_value": r["scene_p"], "p_mc_error": r["scene_p_mc_error"]})
    return rows


def paired_table(results: LoadedResults, audit: Sequence[AuditRow]) -> PaperTable:
    """Every paired comparison: GR-AttNet against GR-CNN on the same images (the audit's paired rows: data-free and on
    this run's per-image results) and the two CNN policies on the same simulated scenes, each with its unit."""
    rows = [_paired_audit_record(r) for r in audit if r.claim_id.endswith(".paired")]
    rows += _simulation_paired_records(results)
    if not rows:
        rows.append(_not_run_row(claim_id="", quantity="no paired claim"))
    frame = _frame(rows)
    for column in PAIRED_TEST_COLUMNS:
        if column not in frame:
            frame[column] = None
    columns = [
        Column("data", lambda r: r["data"]),
        Column("claim", lambda r: r.get("claim_id", "")),
        Column("comparison", lambda r: r["quantity"]),
        Column("unit", lambda r: r.get("unit") or ""),
        Column("units (nonzero)", lambda r: "" if _missing(r.get("n_units")) else
               f"{fmt_count(r['n_units'])}" + ("" if _missing(r.get("nonzero")) else f" ({fmt_count(r['nonzero'])})")),
        Column("difference, pp [95%]", lambda r: f"{fmt_number(r.get('difference_pct'), 2)} "
               f"{fmt_interval(r.get('ci95_lo'), r.get('ci95_hi'))}".strip(), reproduced=True),
        Column("p", lambda r: _fmt_p(r.get("p_value")), reproduced=True),
        Column("detectable difference, pp", lambda r: fmt_number(r.get("detectable_pct")), reproduced=True),
        Column("verdict", lambda r: r.get("verdict", "") or ""),
        Column("why", lambda r: r.get("why", "") or ""),
    ]
    return PaperTable("paired_tests", "Paired comparisons: is GR-AttNet's improvement over GR-CNN distinguishable?",
                      frame, tuple(columns), (PAIRED_NOTE,))


SENSITIVITY_KEYS = ["train_dataset", "eval_dataset", "split", "model"]
#: The evaluation protocol whose crop knows nothing of the labels, and how tables name each protocol.
LABEL_FREE = "foreground"
PROTOCOL_WORDS = {"public": "public (crop on the ground truth)", "exact": "exact (crop on the ground truth)",
                  LABEL_FREE: "foreground (label-free crop)"}
LABEL_FREE_STATS = ("mean_pct", "std_pct", "runs", "n", "ci95_lo_pct", "ci95_hi_pct")


def _label_free_fields(results: LoadedResults, group: dict) -> dict:
    """``label_free_test_best_*``: the group's best-on-val checkpoint on test under the label-free crop (the headline
    row when that is its protocol, else its ``foreground`` sensitivity row); NaN when the preset did not report it."""
    found = group if group.get("protocol") == LABEL_FREE else None
    extra = results.sensitivity_protocols
    if found is None and not extra.empty:
        same = (extra[SENSITIVITY_KEYS] == pd.Series({k: group[k] for k in SENSITIVITY_KEYS})).all(axis=1)
        matched = extra[same & (extra["protocol"] == LABEL_FREE)]
        found = matched.iloc[0].to_dict() if len(matched) else None
    return {f"label_free_test_best_{s}": found[f"test_best_{s}"] if found is not None else math.nan for s in LABEL_FREE_STATS}


def _label_free_column() -> Column:
    """Best-on-val on test under the label-free crop; "not run" on a run row whose preset did not report it."""
    def render(r: dict) -> str:
        if r.get("status") == NOT_RUN:
            return ""
        return fmt_accuracy(r, "label_free_test_best") or NOT_RUN
    return Column("best-on-val, test, label-free crop, %", render, reproduced=True)


LABEL_FREE_NOTE = ("'label-free crop': the protocol 'foreground' (evaluation.also_protocols), exact float geometry "
                   "with the crop centred on the depth foreground's centroid, or the image centre when none; every "
                   "other accuracy column crops around the ground truth, which tells the network where the grasps are.")


def protocol_sensitivity_table(results: LoadedResults) -> PaperTable:
    """Every group under its headline evaluation protocol and under each protocol reported beside it."""
    rows = []
    extra = results.sensitivity_protocols
    for group in results.protocols.to_dict("records"):
        rows.append(dict(_accuracy_row(group), role="headline"))
        if extra.empty:
            continue
        same = (extra[SENSITIVITY_KEYS] == pd.Series({k: group[k] for k in SENSITIVITY_KEYS})).all(axis=1)
        rows += [dict(_accuracy_row(g), role="sensitivity") for g in extra[same].to_dict("records")]
    if not rows:
        rows = [_not_run_row(protocol="", role="no evaluation")]
    columns = [
        Column("data", lambda r: r["data"]),
        Column("scored on", _status_or(_dataset_cell)),
        Column("split", lambda r: r.get("split", "")),
        Column("model", lambda r: r.get("architecture", "")),
        Column("protocol", lambda r: PROTOCOL_WORDS.get(r["protocol"], r["protocol"])),
        Column("role", lambda r: r["role"]),
        *[Column(c.header, _status_or(c.render), c.reproduced) for c in _accuracy_columns(["val_best", "test_best"])],
    ]
    note = ("Evaluation protocols: 'public' reproduces the public loaders (scikit-image's anti-aliased resize, ground-truth "
            "corners cast to int, the raster IoU); 'exact' is float geometry with the exact polygon IoU; both centre "
            "the crop on the ground truth. 'foreground' is 'exact' with a label-free crop: centred on the depth "
            "foreground's centroid, or the image centre when none. The headline protocol is the one every other table shows."
            + ("" if not extra.empty else " This preset evaluates one protocol only (evaluation.also_protocols is empty)."))
    return PaperTable("protocol_sensitivity", "Protocol sensitivity: the same checkpoints under each evaluation protocol.",
                      _frame(rows), tuple(columns), (note,))


#: The scorings (results.SCORINGS) as a table column shows them, short.
SCORING_COLUMN_LABELS = {"val_best": "best-on-val, val", "val_last": "last epoch, val", "test_best": "best-on-val, test",
                         "test_last": "last epoch, test"}


def _accuracy_claims(claims: Sequence[Claim], group: dict) -> list[Claim]:
    """The accuracy claims about a group: its architecture (and kernels) on its dataset's format, a transfer claim
    for a transfer group."""
    spec = spec_of(group)
    return [c for c in claims if "accuracy" in c.checks and claim_matches(c, spec)
            and CLAIM_FORMATS.get(c.dataset) == group["eval_format"] and (c.dataset == "multi-cornell") == bool(group["transfer"])]


def seeds_table(results: LoadedResults, claims: Sequence[Claim] = ()) -> PaperTable:
    """One row per dataset pair x split x model x evaluation protocol x scoring (a SCORINGS key) x seed: that
    seed's (run's) accuracy and Wilson 95% interval (image sampling only), with the group's across-seed summary and
    verdict interval (:data:`VERDICT_FIELDS`, the run as the unit; r_p from the claims about the group) beside."""
    rows = []
    seeds = results.seeds
    for group in results.protocols.to_dict("records"):
        same = (seeds[GROUP_KEYS] == pd.Series({k: group[k] for k in GROUP_KEYS})).all(axis=1) if not seeds.empty else []
        about = _accuracy_claims(claims, group)
        for s in (seeds[same].to_dict("records") if len(seeds) else []):
            rows.append({**_provenance_fields(group), "status": RUN, **s, "architecture": _accuracy_row(group)["architecture"],
                         "split_mode": group["split_mode"], **verdict_fields(group, s["scoring"], about),
                         "seed_note": SPREAD_FLAG if bool(s["seed_spread_exceeds"]) else ""})
    if not rows:
        rows.append(_not_run_row(model="any model", scoring="", seed=math.nan))
    columns = [
        Column("data", lambda r: r["data"]),
        Column("trained on", _status_or(lambda r: r["train_dataset"])),
        Column("scored on", lambda r: _dataset_cell(r) if r.get("eval_dataset") else ""),
        Column("split", lambda r: r.get("split", "")),
        Column("model", lambda r: r.get("architecture", "")),
        Column("scoring", lambda r: SCORING_COLUMN_LABELS.get(r.get("scoring"), "")),
        Column("seed", lambda r: fmt_count(r.get("seed"))),
        Column("correct / n", lambda r: "" if _missing(r.get("n")) else f"{r['correct']:g} / {int(r['n'])}",
               reproduced=True),
        Column("accuracy, % [Wilson 95%, image sampling only]", lambda r: f"{fmt_number(r.get('accuracy_pct'))} "
               f"{fmt_interval(r.get('ci95_lo_pct'), r.get('ci95_hi_pct'))}".strip(), reproduced=True),
        Column("across seeds, %", fmt_seed_spread, reproduced=True),
        _verdict_column(),
    ]
    note = ("Accuracy per run: each seed is one run of the whole protocol, its folds pooled as in the other tables (val "
            "folds added, repeated scores of the same test images averaged, never rounded), with the Wilson 95% interval "
            "of that count (image sampling only). " + VERDICT_NOTE + " " + seed_note(results))
    return PaperTable("seeds", "Accuracy per run (seed), with the spread across runs and the verdict interval.",
                      _frame(rows), tuple(columns), (note,))


def _frame(rows: list[dict]) -> pd.DataFrame:
    frame = pd.DataFrame(rows)
    first = [c for c in ("data", "status") if c in frame.columns]
    return frame[first + [c for c in frame.columns if c not in first]]


def paper_tables(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow]) -> list[PaperTable]:
    """All tables, in TABLE_NAMES order; their notes summarise `audit`."""
    tables = [
        table2(results, claims, audit),
        comparison_table(results, claims, audit, "cornell", "table3", "Table 3"),
        multi_table(results, claims),
        comparison_table(results, claims, audit, "jacquard", "table4", "Table 4"),
        table5(results, claims, audit),
        table5_paired(results, claims),
        selection_bias_table(results),
        paired_table(results, audit),
        protocol_sensitivity_table(results),
        seeds_table(results, claims),
    ]
    assert tuple(t.name for t in tables) == TABLE_NAMES
    return tables


def as_rehearsal(table: PaperTable) -> PaperTable:
    """The table of a rehearsal: every row's data label 'rehearsal (...)', and the marks that say so."""
    frame = table.frame.copy()
    if "data" in frame:
        frame["data"] = [rehearsal_label(d) if isinstance(d, str) else d for d in frame["data"]]
    return replace(table, frame=frame, rehearsal=True)


def write_tables(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow], root: str | Path,
                 rehearsal: bool = False) -> list[Path]:
    """Write every table as CSV and LaTeX under the results folder `root` (marked as a rehearsal's when `rehearsal`);
    return the paths."""
    paths: list[Path] = []
    for table in paper_tables(results, claims, audit):
        paths += write_table(as_rehearsal(table) if rehearsal else table, root)
    return paths


__all__ = ["PaperTable", "TABLE_NAMES", "PAPER_COLUMNS", "PAPER_ROW_FIELDS", "paper_tables", "write_tables",
           "CLAIM_FORMATS", "FAMILY_LABELS"]
