"""Tables 2, 3, 3-multi and 4: each model's accuracy (and the centre baseline's), its parameters, validation loss and
timing, beside the claimed values."""

from __future__ import annotations

import math
from typing import Callable, Sequence

import pandas as pd

from grasprepro.evaluate.accuracy import BASELINE_ARCHITECTURE
from grasprepro.layout import RUN
from grasprepro.paper.claims import Claim
from grasprepro.report.audit.data_backed import NOT_RUN
from grasprepro.report.audit.rows import AuditRow
from grasprepro.report.results import GROUP_KEYS, LoadedResults
from grasprepro.report.tables.format import INVALID, fmt_count, fmt_number, fmt_params
from grasprepro.report.tables.notes import accuracy_note, params_note, seed_note, timing_note
from grasprepro.report.tables.rows import (
    LABEL_FREE_NOTE,
    accuracy_columns,
    accuracy_row,
    dataset_cell,
    in_format,
    label_free_column,
    label_free_fields,
    seed_column,
    seed_fields,
    verdict_column,
    verdict_fields,
)
from grasprepro.report.tables.table import (
    Column,
    PaperTable,
    claim_ids,
    claims_for,
    first_claimed,
    not_run_row,
    rows_frame,
    status_or,
)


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
        part = in_format(results, fmt)
        part = part[part["architecture"].isin(["grattnet", BASELINE_ARCHITECTURE])] if not part.empty else part
        if part.empty or not (part["architecture"] == "grattnet").any():
            rows.append(not_run_row(format=fmt, architecture="GR-AttNet (any kernel pair)"))
            continue
        for group in part.to_dict("records"):
            acc = claims_for(claims, group, "accuracy", "Table 2", fmt)
            params = claims_for(claims, group, "params", "Table 2", None)
            rows.append({**accuracy_row(group), **verdict_fields(group, "val_best", acc),
                         "val_loss_best_mean": best_epoch_val_loss(results, group),
                         "claimed_accuracy_pct": first_claimed(acc), "claimed_parameters": first_claimed(params),
                         "claim_ids": claim_ids(acc + params)})
    columns = [
        Column("data", lambda r: r["data"]),
        Column("dataset", dataset_cell),
        Column("split", status_or(lambda r: f"{r['split']} ({r['split_mode']})")),
        Column("model", lambda r: r.get("kernels") or r.get("architecture", "")),
        Column("runs", lambda r: fmt_count(r.get("runs"))),
        Column("params", lambda r: fmt_params(r.get("parameters_full_width"))),
        Column("claimed params", lambda r: fmt_params(r.get("claimed_parameters"))),
        *accuracy_columns(["val_best", "val_last", "test_best"]),
        verdict_column(),
        Column("gap", lambda r: fmt_number(r.get("selection_gap_pct")), reproduced=True),
        Column("claimed, %", lambda r: fmt_number(r.get("claimed_accuracy_pct"))),
        Column("val loss, best epoch", lambda r: fmt_number(r.get("val_loss_best_mean"), 4), reproduced=True),
    ]
    notes = (accuracy_note(results), params_note(audit, "table2"), VAL_LOSS_NOTE)
    return PaperTable("table2", "Table 2: attention kernel pairs of GR-AttNet on the Cornell- and Jacquard-format datasets.",
                      rows_frame(rows), tuple(columns), notes)


def timing_fields(results: LoadedResults, dataset: str, model: str) -> dict:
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
    part = in_format(results, fmt)
    dataset = {"cornell": "cornell", "jacquard": "jacquard"}[fmt]
    rows = []
    if part.empty:
        rows.append(not_run_row(format=fmt, architecture="any model"))
    for group in part.to_dict("records"):
        acc = claims_for(claims, group, "accuracy", table, dataset)
        params = claims_for(claims, group, "params", table, None)
        timing = claims_for(claims, group, "timing", table, dataset)
        kernel = [c for c in timing if c.measures == "kernel"]
        pipeline = [c for c in timing if c.measures == "pipeline" and c.bound is None]
        rows.append({**accuracy_row(group), **verdict_fields(group, "val_best", acc),
                     **seed_fields(group, ("val_best", "test_best")),
                     **timing_fields(results, group["eval_dataset"], group["model"]), **label_free_fields(results, group),
                     "claimed_accuracy_pct": first_claimed(acc), "claimed_parameters": first_claimed(params),
                     "claimed_kernel_ms": first_claimed(kernel), "claimed_pipeline_ms": first_claimed(pipeline),
                     "claim_ids": claim_ids(acc + params + timing)})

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
        Column("dataset", dataset_cell),
        Column("split", status_or(lambda r: f"{r['split']} ({r['split_mode']})")),
        Column("model", lambda r: r.get("architecture", "")),
        Column("runs", lambda r: fmt_count(r.get("runs"))),
        Column("params", lambda r: fmt_params(r.get("parameters_full_width"))),
        Column("claimed params", lambda r: fmt_params(r.get("claimed_parameters"))),
        *accuracy_columns(["val_best", "test_best"]),
        verdict_column(),
        label_free_column(),
        seed_column(("val_best", "test_best")),
        Column("claimed, %", lambda r: fmt_number(r.get("claimed_accuracy_pct"))),
        Column("forward ms", timing_cell("forward_ms", say_not_run=True)),
        Column("pipeline ms", timing_cell("pipeline_ms")),
        Column("re-implemented public loop ms", timing_cell("reference_pipeline_ms")),
        Column("claimed kernel / pipeline ms", claimed_times),
    ]
    titles = {"table3": "Table 3: the Cornell comparison.", "table4": "Table 4: the Jacquard comparison."}
    notes = (accuracy_note(results), params_note(audit, name), timing_note(results, claims, audit, table), LABEL_FREE_NOTE,
             seed_note(results))
    return PaperTable(name, titles[name], rows_frame(rows), tuple(columns), notes)


def multi_table(results: LoadedResults, claims: Sequence[Claim]) -> PaperTable:
    """Models trained on one dataset, scored on every image of a multi-object dataset, with the baseline."""
    part = in_format(results, "multi", transfer=True)
    rows = []
    if part.empty:
        rows.append(not_run_row(format="multi", architecture="any model"))
    for group in part.to_dict("records"):
        acc = claims_for(claims, group, "accuracy", None, "multi-cornell")
        rows.append({**accuracy_row(group), **verdict_fields(group, "test_best", acc),
                     **seed_fields(group, ("test_best", "test_last")),
                     **label_free_fields(results, group), "claimed_accuracy_pct": first_claimed(acc),
                     "claim_ids": claim_ids(acc)})
    columns = [
        Column("data", lambda r: r["data"]),
        Column("trained on", status_or(lambda r: f"{r['train_dataset']} ({r['split']}, {fmt_count(r['train_images'])} images)")),
        Column("scored on", dataset_cell),
        Column("view", lambda r: f"crop {r['eval_crop_size']} -> {r['input_size']}" if r.get("eval_crop_size") else ""),
        Column("model", lambda r: r.get("architecture", "")),
        Column("runs", lambda r: fmt_count(r.get("runs"))),
        *accuracy_columns(["test_best", "test_last"]),
        verdict_column(),
        label_free_column(),
        seed_column(("test_best", "test_last")),
        Column("claimed, %", lambda r: fmt_number(r.get("claimed_accuracy_pct"))),
    ]
    note = ("Every image of the multi-object set is scored ('test') at that set's own crop (column 'view'), resized to the "
            "network's input; the checkpoint is the best on the training set's own validation fold, so no selection "
            "looks at these images. " + accuracy_note(results))
    return PaperTable("table3_multi", "Multi-object Cornell: models trained on a Cornell-format set, scored on a "
                      "multi-object set.", rows_frame(rows), tuple(columns), (note, LABEL_FREE_NOTE, seed_note(results)))
