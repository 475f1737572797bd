"""The layout of the paper's Tables 2-5 as data (``paper_tables/structure.yaml``), and what a rendered table lacks.

A table's rows are not typed into the structure file: they are the claims of ``claims.yaml`` that the
table prints, told apart by the claim fields the file names (model, kernels, dataset, number of
objects), crossed where the text implies every combination. Its columns name either the claims that
establish them or the sentence that does. :func:`structure_gaps` compares a rendered table (its CSV
frame) with that layout: each paper row needs a run row that matches its keys
(:data:`grasprepro.report.tables.table.PAPER_ROW_FIELDS`) and fills every column's fields
(:data:`grasprepro.report.tables.table.PAPER_COLUMNS`); every row or column that fails is reported by name.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.layout import RUN, TABLE_NAMES
from grasprepro.models.spec import FAMILY_LABELS, kernels_label
from grasprepro.paper.claims import CONDITION_BASES, Claim, normalise_whitespace
from grasprepro.report.tables.table import PAPER_COLUMNS, PAPER_ROW_FIELDS
from grasprepro.yamlfile import read_yaml

TABLE_KEYS = frozenset({"paper", "harness", "rows", "unnamed_rows", "columns"})
ROWS_KEYS = frozenset({"checks", "keys", "cross", "basis", "reason", "source"})
COLUMN_KEYS = frozenset({"id", "header", "basis", "reason", "from_claims", "source"})
Key = tuple[str, Any]


@dataclass(frozen=True)
class PaperRow:
    """One row of a paper table: its key values (kernels None: any combination) and the claims that name it (none
    for a row only the crossing of keys gives)."""

    table: str
    keys: tuple[Key, ...]
    claim_ids: tuple[str, ...]

    def value(self, key: str) -> Any:
        return dict(self.keys).get(key)

    def describe(self) -> str:
        """E.g. "GR-AttNet 5x5+7x7 on jacquard", "GR-CNN on cornell", "GR-AttNet, 15 objects"."""
        model, kernels = self.value("model"), self.value("kernels")
        text = FAMILY_LABELS.get(model, str(model)) if model else "any model"
        if kernels:
            text += f" {kernels_label(kernels)}"
        if self.value("dataset"):
            text += f" on {self.value('dataset')}"
        if self.value("objects") is not None:
            text += f", {self.value('objects')} object{'s' if self.value('objects') != 1 else ''}"
        return text


@dataclass(frozen=True)
class PaperColumn:
    """One column of a paper table: the id PAPER_COLUMNS maps, what the text calls it, and what establishes it."""

    id: str
    header: str
    basis: str
    reason: str
    sources: tuple[str, ...]
    claim_ids: tuple[str, ...] = ()


@dataclass(frozen=True)
class TableStructure:
    """A paper table's rows and columns, and the grasprepro table that renders it."""

    paper: str
    harness: str
    rows: tuple[PaperRow, ...]
    columns: tuple[PaperColumn, ...]
    quotes: tuple[str, ...]  # every sentence the file itself quotes (rows, unnamed rows, columns)

    @property
    def label(self) -> str:
        return f"{self.paper} ({self.harness})"


# --------------------------------------------------------------------------- loading


def _claim_value(claim: Claim, key: str) -> Any:
    """A claim's value for a row key; None where the claim has none ("-", no kernels, no objects)."""
    value = {"model": claim.model, "kernels": tuple(sorted(claim.kernels)) or None, "dataset": claim.dataset,
             "objects": claim.objects}[key]
    return None if value in ("-", None) else value


def _as_list(value: Any) -> list:
    return list(value) if isinstance(value, (list, tuple)) else ([] if value is None else [value])


def derive_rows(paper: str, claims: Sequence[Claim], checks: Sequence[str], keys: Sequence[str],
                cross: Sequence[str] = ()) -> tuple[PaperRow, ...]:
    """The rows of `paper`: its claims with one of `checks`, one row per distinct value of `keys`; each `cross` key's
    values combined with every combination of the other keys."""
    named: dict[tuple, list[str]] = {}
    for claim in claims:
        if claim.table != paper or not set(checks) & set(claim.checks):
            continue
        values = tuple(_claim_value(claim, k) for k in keys)
        if any(v is None for k, v in zip(keys, values) if k != "kernels"):
            continue
        named.setdefault(values, []).append(claim.id)
    combos = list(named)  # in the claims' order
    if cross:
        seen = {k: list(dict.fromkeys(dict(zip(keys, c))[k] for c in combos)) for k in cross}
        own = dict.fromkeys(tuple((k, v) for k, v in zip(keys, c) if k not in cross) for c in combos)
        combos = [tuple({**dict(base), **dict(zip(cross, extra))}[k] for k in keys)
                  for base in own for extra in itertools.product(*(seen[k] for k in cross))]
    return tuple(PaperRow(paper, tuple(zip(keys, c)), tuple(named.get(c, ()))) for c in combos)


def _columns(paper: str, entries: Any, claims: Sequence[Claim], where: str) -> tuple[PaperColumn, ...]:
    if not isinstance(entries, list) or not entries:
        raise GraspReproError(f"{where}: key 'columns': expected a non-empty list")
    columns = []
    for i, entry in enumerate(entries):
        at = f"{where}: columns[{i}]"
        if not isinstance(entry, dict):
            raise GraspReproError(f"{at}: expected a mapping")
        unknown = sorted(set(entry) - COLUMN_KEYS)
        missing = sorted({"id", "header", "basis", "reason"} - set(entry))
        if unknown or missing:
            raise GraspReproError(f"{at}: keys {unknown or missing} {'unknown' if unknown else 'missing'}")
        if entry["id"] not in PAPER_COLUMNS:
            raise GraspReproError(f"{at}: key 'id': {entry['id']!r} is not one of grasprepro.report.tables.table.PAPER_COLUMNS "
                                  f"{sorted(PAPER_COLUMNS)}")
        if entry["basis"] not in CONDITION_BASES:
            raise GraspReproError(f"{at}: key 'basis': expected one of {list(CONDITION_BASES)}, got {entry['basis']!r}")
        if ("from_claims" in entry) == ("source" in entry):
            raise GraspReproError(f"{at}: give exactly one of 'from_claims' and 'source'")
        sources, ids = tuple(_as_list(entry.get("source"))), ()
        if "from_claims" in entry:
            spec = entry["from_claims"]
            found = [c for c in claims if c.table == paper and set(_as_list(spec.get("checks"))) & set(c.checks)
                     and spec.get("measures") in (None, c.measures)]
            if not found:
                raise GraspReproError(f"{at}: key 'from_claims': no claim of {paper} matches {spec}")
            sources, ids = tuple(dict.fromkeys(c.source for c in found)), tuple(c.id for c in found)
        columns.append(PaperColumn(entry["id"], entry["header"], entry["basis"], entry["reason"], sources, ids))
    return tuple(columns)


def _table(entry: Any, claims: Sequence[Claim], where: str) -> TableStructure:
    if not isinstance(entry, dict) or not {"paper", "harness", "rows", "columns"} <= set(entry):
        raise GraspReproError(f"{where}: expected a mapping with paper, harness, rows and columns")
    unknown = sorted(set(entry) - TABLE_KEYS)
    if unknown:
        raise GraspReproError(f"{where}: key {unknown[0]!r}: unknown (a table has {sorted(TABLE_KEYS)})")
    where = f"{where} ({entry['paper']})"
    if entry["harness"] not in TABLE_NAMES:
        raise GraspReproError(f"{where}: key 'harness': {entry['harness']!r} is not one of {list(TABLE_NAMES)}")
    rows, required = entry["rows"], {"checks", "keys", "basis", "source"}
    if not isinstance(rows, dict) or set(rows) - ROWS_KEYS or not required <= set(rows):
        raise GraspReproError(f"{where}: key 'rows': expected keys among {sorted(ROWS_KEYS)}, "
                              f"{sorted(required)} required")
    keys, cross = _as_list(rows["keys"]), _as_list(rows.get("cross"))
    bad = sorted(set(keys) - set(PAPER_ROW_FIELDS)) + sorted(set(cross) - set(keys))
    if bad:
        raise GraspReproError(f"{where}: rows: key(s) {bad} not among {sorted(PAPER_ROW_FIELDS)} (cross: among keys)")
    derived = derive_rows(entry["paper"], claims, _as_list(rows["checks"]), keys, cross)
    if not derived:
        raise GraspReproError(f"{where}: rows: no claim of {entry['paper']} has checks {rows['checks']}")
    columns = _columns(entry["paper"], entry["columns"], claims, where)
    unnamed = entry.get("unnamed_rows") or {}
    quotes = _as_list(rows["source"]) + _as_list(unnamed.get("source")) + [q for c in entry["columns"]
                                                                          for q in _as_list(c.get("source"))]
    return TableStructure(entry["paper"], entry["harness"], derived, columns, tuple(quotes))


def load_structure(path: str | Path, claims: Sequence[Claim]) -> list[TableStructure]:
    """Read and check the structure file, its rows derived from `claims`; errors name the file, table and key."""
    document = read_yaml(path, "table structure file")
    if not isinstance(document, dict) or not isinstance(document.get("tables"), list) or not document["tables"]:
        raise GraspReproError(f"{path}: key 'tables': expected a non-empty list of tables")
    return [_table(entry, claims, f"{path}: tables[{i}]") for i, entry in enumerate(document["tables"])]


def quotes_missing_from_text(structures: Iterable[TableStructure], paper_text: str) -> list[str]:
    """The quoted sentences of the structure file that the paper's text does not hold (whitespace normalised)."""
    haystack = normalise_whitespace(paper_text)
    return [q for s in structures for q in s.quotes if normalise_whitespace(q) not in haystack]


# --------------------------------------------------------------------------- comparing a rendered table


def _filled(value: Any) -> bool:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return False
    return str(value).strip() not in ("", "nan", "<NA>")


def _matches(frame: pd.DataFrame, row: PaperRow) -> pd.Series:
    """Which rows of `frame` carry `row`'s key values (kernels None: any)."""
    hit = pd.Series(True, index=frame.index)
    for key, value in row.keys:
        if value is None:
            continue
        field = PAPER_ROW_FIELDS[key]
        if field not in frame:
            return pd.Series(False, index=frame.index)
        if key == "objects":
            hit &= pd.to_numeric(frame[field], errors="coerce") == value
        else:
            hit &= frame[field].astype(str) == (kernels_label(value) if key == "kernels" else str(value))
    return hit


def _row_gaps(table: TableStructure, frame: pd.DataFrame, row: PaperRow, columns: Sequence[PaperColumn]) -> list[str]:
    """Nothing when one matching run row fills every column; else what is missing, named."""
    matched = frame[_matches(frame, row)]
    claims = f" (claims: {', '.join(row.claim_ids)})" if row.claim_ids else " (derived, no claim names it)"
    if matched.empty:
        return [f"{table.label}: row {row.describe()}{claims}: no rendered row"]
    filled = [[all(_filled(r[f]) for f in PAPER_COLUMNS[c.id]) for c in columns] for r in matched.to_dict("records")]
    best = max(filled, key=sum)
    return [f"{table.label}: row {row.describe()}: column '{c.header}' ({', '.join(PAPER_COLUMNS[c.id])}) empty"
            for c, ok in zip(columns, best) if not ok]


def structure_gaps(structures: Iterable[TableStructure], frames: Mapping[str, pd.DataFrame]) -> list[str]:
    """Every paper row and column the rendered tables (name -> CSV frame) lack, one message each; [] when none."""
    gaps = []
    for table in structures:
        frame = frames.get(table.harness)
        if frame is None:
            gaps.append(f"{table.label}: not rendered")
            continue
        present = []
        for column in table.columns:
            absent = [f for f in PAPER_COLUMNS[column.id] if f not in frame]
            if absent:
                gaps.append(f"{table.label}: column '{column.header}' absent (no field {', '.join(absent)})")
            else:
                present.append(column)
        run = frame[frame["status"] == RUN] if "status" in frame else frame
        for row in table.rows:
            gaps += _row_gaps(table, run, row, present)
    return gaps


def read_rendered(folder: str | Path, structures: Iterable[TableStructure]) -> dict[str, pd.DataFrame]:
    """The CSVs ``<folder>/<harness>.csv`` of the tables `structures` name (as written; empty cells stay empty)."""
    folder = Path(folder)
    return {s.harness: pd.read_csv(folder / f"{s.harness}.csv", keep_default_na=False)
            for s in structures if (folder / f"{s.harness}.csv").exists()}
