"""Every table of the report, built from the loaded results, the claims and the audit rows, and written under the
output folder."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from grasprepro.layout import TABLE_NAMES
from grasprepro.paper.claims import Claim
from grasprepro.report.audit.rows import AuditRow
from grasprepro.report.results import LoadedResults
from grasprepro.report.tables.accuracy import comparison_table, multi_table, table2
from grasprepro.report.tables.by_seed import seeds_table
from grasprepro.report.tables.paired import paired_table
from grasprepro.report.tables.protocols import protocol_sensitivity_table
from grasprepro.report.tables.selection import selection_bias_table
from grasprepro.report.tables.simulation import table5, table5_paired
from grasprepro.report.tables.table import PaperTable, as_rehearsal, write_table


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


def write_tables(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow], root: str | Path,
                 rehearsal: bool = False) -> list[Path]:
    """Write every table as CSV and LaTeX under the results folder `root` (marked as a rehearsal's when `rehearsal`);
    return the paths."""
    paths: list[Path] = []
    for table in paper_tables(results, claims, audit):
        paths += write_table(as_rehearsal(table) if rehearsal else table, root)
    return paths
