"""The seeds table: one row per group, scoring and seed, each seed's accuracy with its folds pooled."""

from __future__ import annotations

import math
from typing import Sequence

import pandas as pd

from grasprepro.layout import RUN
from grasprepro.paper.claims import CLAIM_FORMATS, Claim
from grasprepro.report.audit.data_backed import claim_matches, spec_of
from grasprepro.report.results import GROUP_KEYS, LoadedResults
from grasprepro.report.seeds import SPREAD_FLAG
from grasprepro.report.tables.format import fmt_count, fmt_interval, fmt_number, fmt_seed_spread, is_missing
from grasprepro.report.tables.notes import VERDICT_NOTE, seed_note
from grasprepro.report.tables.rows import accuracy_row, dataset_cell, provenance_fields, verdict_column, verdict_fields
from grasprepro.report.tables.table import Column, PaperTable, not_run_row, rows_frame, status_or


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
            rows.append({**provenance_fields(group), "status": RUN, **s, "architecture": accuracy_row(group)["architecture"],
                         "split_mode": group["split_mode"], **verdict_fields(group, s["scoring"], about),
                         "seed_note": SPREAD_FLAG if bool(s["seed_spread_exceeds"]) else ""})
    if not rows:
        rows.append(not_run_row(model="any model", scoring="", seed=math.nan))
    columns = [
        Column("data", lambda r: r["data"]),
        Column("trained on", status_or(lambda r: r["train_dataset"])),
        Column("scored on", lambda r: dataset_cell(r) if r.get("eval_dataset") else ""),
        Column("split", lambda r: r.get("split", "")),
        Column("model", lambda r: r.get("architecture", "")),
        Column("scoring", lambda r: SCORING_COLUMN_LABELS.get(r.get("scoring"), "")),
        Column("seed", lambda r: fmt_count(r.get("seed"))),
        Column("correct / n", lambda r: "" if is_missing(r.get("n")) else f"{r['correct']:g} / {int(r['n'])}",
               reproduced=True),
        Column("accuracy, % [Wilson 95%, image sampling only]", lambda r: f"{fmt_number(r.get('accuracy_pct'))} "
               f"{fmt_interval(r.get('ci95_lo_pct'), r.get('ci95_hi_pct'))}".strip(), reproduced=True),
        Column("across seeds, %", fmt_seed_spread, reproduced=True),
        verdict_column(),
    ]
    note = ("Accuracy per run: each seed is one run of the whole protocol, its folds pooled as in the other tables (val "
            "folds added, repeated scores of the same test images averaged, never rounded), with the Wilson 95% interval "
            "of that count (image sampling only). " + VERDICT_NOTE + " " + seed_note(results))
    return PaperTable("seeds", "Accuracy per run (seed), with the spread across runs and the verdict interval.",
                      rows_frame(rows), tuple(columns), (note,))
