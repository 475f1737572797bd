"""A table of the report: its columns, its rows, its notes; written as CSV, LaTeX and notes. The notes every table may
carry (synthetic data, a rehearsal, the training precisions) and the helpers every table's rows share."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import pandas as pd

from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.layout import RUN, TABLE_CSV, TABLE_NOTES, TABLE_TEX
from grasprepro.paper.claims import Claim
from grasprepro.report.audit.data_backed import NOT_RUN, claim_matches, spec_of
from grasprepro.report.comparability import rehearsal_label
from grasprepro.report.tables.format import SYNTHETIC, is_missing, latex_escape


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
        dtypes = [] if is_missing(value) else [d for d in str(value).split("; ") if d]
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


def not_run_row(**fields: Any) -> dict:
    return {"data": "", "status": NOT_RUN, **fields}


def claims_for(claims: Sequence[Claim], group: dict, check: str, table: str | None, dataset: str | None) -> list[Claim]:
    spec = spec_of(group)
    return [c for c in claims if check in c.checks and claim_matches(c, spec) and (table is None or c.table == table)
            and (dataset is None or c.dataset == dataset)]


def first_claimed(claims: Sequence[Claim]) -> float:
    values = [c.claimed for c in claims if c.claimed is not None]
    return float(values[0]) if values else math.nan


def claim_ids(claims: Iterable[Claim]) -> str:
    return "; ".join(c.id for c in claims)


def status_or(render: Callable[[dict], str]) -> Callable[[dict], str]:
    """Show the status in place of a value on a 'not run' row."""
    return lambda r: r.get("status", RUN) if r.get("status") == NOT_RUN else render(r)


def rows_frame(rows: list[dict]) -> pd.DataFrame:
    frame = pd.DataFrame(rows)
    first = [c for c in ("data", "status") if c in frame.columns]
    return frame[first + [c for c in frame.columns if c not in first]]


def as_rehearsal(table: PaperTable) -> PaperTable:
    """The table of a rehearsal: every row's data label 'rehearsal (...)', and the marks that say so."""
    frame = table.frame.copy()
    if "data" in frame:
        frame["data"] = [rehearsal_label(d) if isinstance(d, str) else d for d in frame["data"]]
    return replace(table, frame=frame, rehearsal=True)
