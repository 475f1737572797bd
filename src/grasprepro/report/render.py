"""What the tables rule and ``grasprepro audit`` write: the audit of the paper's claims, and (from a preset's result
files) Tables 2-5 with their notes and the figures.

:func:`render` reads result files only (each carries its provenance), never the workflow config: the data-free
checks, the data-backed checks of the results (a rehearsal's rows relabelled, without a verdict), the checks of the
paper's released evidence (:func:`released_rows`), then the tables (their notes from the audit), the figures and the
audit files. :func:`render_audit` writes the audit without results: the data-free checks and, given their records,
the released evidence's.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from grasprepro import GraspReproError
from grasprepro.paper.claims import Claim, claims_missing_from_text, load_claims
from grasprepro.report.audit.data_backed import as_rehearsal, audit_data_backed
from grasprepro.report.audit.data_free import audit_data_free, param_counter_from_models
from grasprepro.report.audit.released import audit_released, load_evidence
from grasprepro.report.audit.report import merge_audit_rows, verdict_counts, write_audit
from grasprepro.report.audit.rows import AuditRow
from grasprepro.report.results import TableInputs, load_results


def released_rows(claims: Sequence[Claim], logs: Sequence[Path], object_list: Path | None) -> list[AuditRow]:
    """The audit rows of the released evidence whose records are given (none when none are)."""
    if not logs and object_list is None:
        return []
    return audit_released(claims, load_evidence(logs, object_list))


def _check_n_max(n_max: int) -> None:
    if n_max < 1:
        raise GraspReproError(f"--n-max must be positive, got {n_max}")


def render(claims_path: Path, inputs: TableInputs, out: Path, param_rounding: str = "nearest", n_max: int = 5000,
           rehearsal: bool = False, logs: Sequence[Path] = (), object_list: Path | None = None) -> str:
    """``grasprepro tables``: load every input, run the audit, write the tables (their notes from the audit), the
    figures and the audit under `out`; `rehearsal` says the preset is one (an error unless the results' provenance
    says so too). Returns the line to report."""
    from grasprepro.report.figures import write_figures
    from grasprepro.report.tables.write import write_tables

    _check_n_max(n_max)
    claims = load_claims(claims_path)
    results = load_results(inputs)
    free = audit_data_free(claims, param_counter_from_models(), param_rounding=param_rounding, n_max=n_max)
    backed = audit_data_backed(claims, results)
    found = results.rehearsal  # from the results' provenance: a rehearsal's rows say so and get no verdict
    if rehearsal and not found:
        raise GraspReproError("--rehearsal: the preset is a rehearsal, but no result's provenance names a rehearsal's "
                              "stand-in dataset (datasets.<name>.rehearsal: true, written by grasprepro rehearsal)")
    rows = merge_audit_rows(claims, free, as_rehearsal(backed) if found else backed, released_rows(claims, logs, object_list))
    tables = write_tables(results, claims, rows, out, rehearsal=found)
    figures = write_figures(results, claims, out, rehearsal=found)
    csv_path, md_path = write_audit(rows, out, claims)
    counts = ", ".join(f"{n} {v}" for v, n in verdict_counts(rows).items())
    return (f"tables: {len(tables)} files, figures: {len(figures)} files, audit: {len(rows)} rows ({counts}) "
            f"-> {csv_path}, {md_path}")


def render_audit(claims_path: Path, out: Path, paper: Path | None = None, param_rounding: str = "nearest",
                 n_max: int = 5000, logs: Sequence[Path] = (), object_list: Path | None = None) -> str:
    """``grasprepro audit``: the data-free checks of the claims (every claim's source sentence in `paper`'s text,
    when given) and the released evidence's, written as audit.csv and audit.md; returns the line to report."""
    claims = load_claims(claims_path)
    if paper is not None:
        try:
            text = paper.read_text(encoding="utf-8")
        except OSError as error:
            raise GraspReproError(f"{paper}: cannot read the paper text ({error.strerror})") from None
        missing = claims_missing_from_text(claims, text)
        if missing:
            raise GraspReproError(f"{claims_path}: source sentence not found in {paper} for claim(s) {missing}")
    _check_n_max(n_max)
    rows = audit_data_free(claims, param_counter_from_models(), param_rounding=param_rounding, n_max=n_max)
    rows = merge_audit_rows(claims, rows, [], released_rows(claims, logs, object_list))
    csv_path, md_path = write_audit(rows, out, claims)
    summary = ", ".join(f"{n} {v}" for v, n in verdict_counts(rows).items() if n)
    return f"audit: {len(rows)} rows for {len(claims)} claims ({summary}) -> {csv_path}, {md_path}"
