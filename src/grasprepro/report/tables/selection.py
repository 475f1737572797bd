"""The selection-bias table: the best-on-validation checkpoint scored on the part that chose it, beside the last epoch
and the held-out test part."""

from __future__ import annotations

from grasprepro.evaluate.summary import SCORINGS
from grasprepro.report.results import LoadedResults
from grasprepro.report.tables.format import fmt_count, fmt_number
from grasprepro.report.tables.notes import accuracy_note
from grasprepro.report.tables.rows import accuracy_columns, accuracy_row, dataset_cell
from grasprepro.report.tables.table import Column, PaperTable, rows_frame


def selection_bias_table(results: LoadedResults) -> PaperTable:
    """Every group: best-on-val and last epoch, each on val and on the held-out test part."""
    rows = [dict(accuracy_row(g), last_vs_best_val_pct=g["last_vs_best_val_pct"]) for g in results.protocols.to_dict("records")]
    columns = [
        Column("data", lambda r: r["data"]),
        Column("trained on", lambda r: r["train_dataset"]),
        Column("scored on", dataset_cell),
        Column("split", lambda r: r["split"]),
        Column("model", lambda r: r["architecture"]),
        Column("trainings", lambda r: fmt_count(r["trainings"])),
        *accuracy_columns(list(SCORINGS)),
        Column("gap (val - test)", lambda r: fmt_number(r.get("selection_gap_pct")), reproduced=True),
    ]
    note = ("Selection bias: the paper reports the best validation accuracy over all epochs, which selects on the numbers "
            "it reports. The held-out test split, never used for selection, shows what that choice adds. "
            + accuracy_note(results))
    return PaperTable("selection_bias", "The selection gap: best-on-validation against last epoch and held-out test.",
                      rows_frame(rows), tuple(columns), (note,))
