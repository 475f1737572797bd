"""The audit written out: its rows merged claim by claim, as CSV and Markdown (opening with its summary,
:mod:`grasprepro.report.audit.summary`), the summary again as the HTML report's caption, and counted by verdict."""

from __future__ import annotations

import math
from dataclasses import asdict
from pathlib import Path
from typing import Iterable, Sequence

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.layout import AUDIT_CSV, AUDIT_MD, AUDIT_SUMMARY
from grasprepro.paper.claims import Claim
from grasprepro.report.audit.rows import VERDICTS, AuditRow
from grasprepro.report.audit.summary import row_ids, summary_markdown, summary_rst


def _flat(row: AuditRow) -> dict:
    record = asdict(row)
    for key in ("interval", "claimed_interval"):
        pair = record.pop(key)
        record[f"{key}_lo"], record[f"{key}_hi"] = pair if pair is not None else (None, None)
    for key in ("mismatches", "rests_on"):
        record[key] = "; ".join(record[key])
    record["verdict_text"] = row.verdict_text
    return record


CSV_COLUMNS = [
    "claim_id", "quantity", "claimed", "claimed_interval_lo", "claimed_interval_hi", "reproduced",
    "interval_lo", "interval_hi", "verdict", "verdict_text", "why", "data", "synthetic", "basis", "hypothesis",
    "mismatches", "rests_on", "finding", "detectable_pct", "unit", "interval_method", "prov_dtype", "prov_train_dtype",
    "prov_train_precision", "kind",
]

MARKDOWN_TITLE = "# Audit of the paper's claims\n\n"
MARKDOWN_PREFACE = """\
## How to read the table

How to read this: each row compares one number the paper claims (see
`paper_tables/claims.yaml` for the sentence it comes from) with what the harness
computed. A claim can have several rows, one per hypothesis (an architecture
variant, the stated or the back-solved number of trials).

- **consistent**: the reproduced value agrees with the claim under the rule in *why*.
- **inconsistent**: it does not.
- **not checkable on this data**: no verdict: the preset did not run what the claim needs, or
  the number is a protocol setting. (A value from synthetic data is "not comparable", its data
  source named: *synthetic numbers show that the pipeline runs; they are never a reproduction of
  the paper's number.*)
- **not comparable**: measured, but under other conditions than the claim's (each claim states its
  conditions in `paper_tables/claims.yaml`: architecture, width, input size, dataset, split mode,
  protocol, weights, device, runs, simulator); the number is shown beside the claim, the verdict
  names each condition that differs and *why* says how (the CSV's `mismatches` lists them).
- **not claimed**: arithmetic on the paper's numbers about something the paper does not claim (the
  significance of a difference); the verdict column states what the arithmetic shows.

A verdict that rests on a reconstruction or an assumption says so in brackets, e.g.
"consistent (reconstructed architecture; assumed input size)"; the CSV's `rests_on` holds it.

*data* says where the reproduced value comes from: `architecture` (counted from the
model definition), `arithmetic` (recomputed from the paper's own printed numbers), the
dataset or measurement, or a released file (`released log ...`: the authors' training logs;
`object list ...`: the Cornell object list); *synthetic* in the CSV is the provenance flag, *basis*
and *kind* (the finding the summary ranks it as) are fields of the CSV. *#* numbers a claim's
rows: the summary cites them as `claim#n`. *trained in* is the dtype the networks behind a measured
value trained in, from their checkpoints (the CSV's `prov_train_dtype`, with `prov_train_precision`
saying how it was chosen and `prov_dtype` the measurement's own dtype). Percentages are in percent,
times in ms.

"""


def _cell(value: object) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, tuple):
        return "[" + ", ".join(_cell(v) for v in value) + "]"
    if isinstance(value, float):
        if value.is_integer() and abs(value) >= 1000:
            return f"{value:,.0f}"
        return f"{value:.2f}".rstrip("0").rstrip(".")
    return str(value).replace("|", "\\|").replace("\n", " ")


def audit_markdown(rows: Sequence[AuditRow], claims: Sequence[Claim] = ()) -> str:
    """The audit as Markdown: its summary, then the table with its preface."""
    header = ["claim", "#", "quantity", "claimed", "reproduced", "interval", "verdict", "why", "data", "trained in"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row_id, row in zip(row_ids(rows), rows):
        claimed = _cell(row.claimed)
        if row.claimed_interval is not None:
            claimed = f"{claimed} {_cell(row.claimed_interval)}".strip()
        reproduced = _cell(row.reproduced)
        if reproduced and row.synthetic:
            reproduced += " (synthetic)"
        cells = [row.claim_id, row_id.split("#")[1], row.quantity, claimed, reproduced, _cell(row.interval),
                 row.verdict_text, row.why, row.data, row.prov_train_dtype]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    counts = verdict_counts(rows)
    summary = ", ".join(f"{n} {v}" for v, n in counts.items())
    return (MARKDOWN_TITLE + summary_markdown(rows, claims) + "\n" + MARKDOWN_PREFACE + f"{len(rows)} rows: {summary}.\n\n"
            + "\n".join(lines) + "\n")


def verdict_counts(rows: Iterable[AuditRow]) -> dict[str, int]:
    """How many rows have each verdict."""
    counts = dict.fromkeys(VERDICTS, 0)
    for row in rows:
        counts[row.verdict] += 1
    return counts


def write_audit(rows: Sequence[AuditRow], out_dir: str | Path, claims: Sequence[Claim] = ()) -> tuple[Path, Path]:
    """Write the audit's CSV and Markdown into `out_dir` (:data:`grasprepro.layout.AUDIT_CSV`, ``AUDIT_MD``) and its
    summary for the HTML report (``AUDIT_SUMMARY``) atomically; return the CSV's and the Markdown's paths."""
    out_dir = Path(out_dir)
    csv_path, md_path = out_dir / AUDIT_CSV.format(), out_dir / AUDIT_MD.format()
    frame = pd.DataFrame([_flat(r) for r in rows], columns=CSV_COLUMNS)
    with atomic_path(csv_path) as tmp:
        frame.to_csv(tmp, index=False)
    write_text_atomic(md_path, audit_markdown(rows, claims))
    write_text_atomic(out_dir / AUDIT_SUMMARY.format(), summary_rst(rows, claims))
    return csv_path, md_path


def merge_audit_rows(
    claims: Sequence[Claim], data_free: Sequence[AuditRow], data_backed: Sequence[AuditRow],
    released: Sequence[AuditRow] = (),
) -> list[AuditRow]:
    """Data-free, data-backed and released-evidence rows, claim by claim in the claims' order.

    A claim's placeholder row from :func:`audit_data_free` (data "none": the data-free audit
    did not run its data-backed checks) is dropped when data-backed or released rows for it are given.
    Rows for an unknown claim id are an error.
    """
    known = {c.id for c in claims}
    for row in list(data_free) + list(data_backed) + list(released):
        if row.claim_id not in known:
            raise GraspReproError(f"audit row for unknown claim id {row.claim_id!r}")
    backed_ids = {r.claim_id for r in data_backed} | {r.claim_id for r in released}
    merged: list[AuditRow] = []
    for claim in claims:
        free = [r for r in data_free if r.claim_id == claim.id]
        if claim.id in backed_ids:
            free = [r for r in free if r.data != "none"]
        merged += free + [r for r in data_backed if r.claim_id == claim.id] + [r for r in released if r.claim_id == claim.id]
    return merged
