"""The paired tests table: every paired comparison of two models (the image as the unit) and of two policies (the scene
as the unit), with its unit, test and interval."""

from __future__ import annotations

import math
from typing import Sequence

from grasprepro.layout import RUN
from grasprepro.report.audit.data_backed import NOT_RUN
from grasprepro.report.audit.paired import PairedRow
from grasprepro.report.audit.rows import ARITHMETIC, MEASURED, NO_BASIS, SCENE, TRIAL, AuditRow
from grasprepro.report.paired_images import POWER
from grasprepro.report.results import LoadedResults
from grasprepro.report.tables.format import (
    REAL,
    SYNTHETIC,
    data_label,
    fmt_count,
    fmt_interval,
    fmt_number,
    fmt_p,
    is_missing,
)
from grasprepro.report.tables.table import Column, PaperTable, not_run_row, rows_frame
from grasprepro.uncertainty import ALPHA


#: The machine-readable columns of every paired comparison (paired_tests.csv), whatever its unit.
PAIRED_TEST_COLUMNS = ("unit", "test", "n_units", "nonzero", "difference_pct", "ci95_lo", "ci95_hi", "interval_method",
                       "p_value", "p_mc_error", "detectable_pct", "between_image_var", "between_run_var")
PAIRED_NOTE = (
    "Paired comparisons of GR-AttNet and GR-CNN, each row with its unit (column 'unit'). Image: "
    "for each image, each model's share of correct scorings over its runs (seeds, and folds wherever several score "
    "the image); the paired sign-flip test of the per-image differences (scipy's permutation_test, exact where the "
    "nonzero differences are few enough to enumerate, else 100,000 random flips with their seed and the Monte-Carlo "
    "error p_mc_error); difference_pct the mean per-image difference, ci95_lo/ci95_hi its bootstrap interval over "
    "images. An image is one unit however many runs scored it, and no seed is paired with a seed of the other model. "
    "The image-level test holds the runs fixed: it compares these runs on these images. Run (the architectures): each "
    "whole run (a seed, its folds together) is one unit, its mean per-image share; the run-label permutation test "
    "reassigns whole runs between the two models (exact over every reassignment; with 3 runs a side its smallest p is "
    "0.1); a side with one run gets no test. "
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
        rows.append(not_run_row(claim_id="", quantity="no paired claim"))
    frame = rows_frame(rows)
    for column in PAIRED_TEST_COLUMNS:
        if column not in frame:
            frame[column] = None
    columns = [
        Column("data", lambda r: r["data"]),
        Column("claim", lambda r: r.get("claim_id", "")),
        Column("comparison", lambda r: r["quantity"]),
        Column("unit", lambda r: r.get("unit") or ""),
        Column("units (nonzero)", lambda r: "" if is_missing(r.get("n_units")) else
               f"{fmt_count(r['n_units'])}" + ("" if is_missing(r.get("nonzero")) else f" ({fmt_count(r['nonzero'])})")),
        Column("difference, pp [95%]", lambda r: f"{fmt_number(r.get('difference_pct'), 2)} "
               f"{fmt_interval(r.get('ci95_lo'), r.get('ci95_hi'))}".strip(), reproduced=True),
        Column("p", lambda r: fmt_p(r.get("p_value")), reproduced=True),
        Column("detectable difference, pp", lambda r: fmt_number(r.get("detectable_pct")), reproduced=True),
        Column("verdict", lambda r: r.get("verdict", "") or ""),
        Column("why", lambda r: r.get("why", "") or ""),
    ]
    return PaperTable("paired_tests", "Paired comparisons: is GR-AttNet's improvement over GR-CNN distinguishable?",
                      frame, tuple(columns), (PAIRED_NOTE,))
