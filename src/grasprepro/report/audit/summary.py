"""The audit's first screen: the findings that matter, ranked, then the verdicts counted and where each source stands.

Findings are picked by fields, never by wording (:func:`finding_kind`): a row's own ``kind`` (the released rows set
theirs), else an inconsistent row of basis arithmetic (the paper's own numbers contradict the claim).
They are ranked by kind (:data:`SECTIONS`), grouped by claim in the audit's order, one sentence a claim with the ids
of its rows (``<claim id>#<n>``: the claim's n-th row in the table that follows), at most :data:`PER_SECTION`
claims a section. The same summary is written as Markdown (the top of ``audit.md``) and as reStructuredText (the
HTML report's caption of the audit).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Sequence

from grasprepro.paper.claims import Claim
from grasprepro.report.audit.rows import (
    ARCHITECTURE,
    ARITHMETIC,
    INCONSISTENT,
    MEASURED,
    NO_BASIS,
    PAPER_CONTRADICTS_ITSELF,
    PROTOCOL_CONTRADICTION,
    RELEASED,
    RELEASED_CONTRADICTS,
    SELECTION_EFFECT,
    VERDICTS,
    AuditRow,
)

SECTIONS = (
    (PAPER_CONTRADICTS_ITSELF, "Claims the paper's own numbers contradict"),
    (RELEASED_CONTRADICTS, "Claims released evidence contradicts (the authors' logs, the Cornell object list)"),
    (PROTOCOL_CONTRADICTION, "Protocols the paper states against those its released runs followed"),
    (SELECTION_EFFECT, "Selection effects"),
)
PER_SECTION = 5
#: The order the data sources are listed in, by basis.
SOURCE_ORDER = (RELEASED, ARITHMETIC, ARCHITECTURE, MEASURED, NO_BASIS)
#: How a row's number is named in a sentence, by its basis.
SOURCE_WORDS = {ARITHMETIC: "the paper's own numbers give", RELEASED: "the released file gives",
                ARCHITECTURE: "the architecture counts", MEASURED: "this run measured", NO_BASIS: "nothing gives"}


def finding_kind(row: AuditRow) -> str:
    """What finding a row is ("" for none): its own kind, else an inconsistent row of arithmetic on the paper's numbers.
    A released row's kind is its own (an inconsistent one whose evidence cannot separate the numbers has none)."""
    if row.kind or row.basis == RELEASED:
        return row.kind
    if row.verdict == INCONSISTENT and row.basis == ARITHMETIC:
        return PAPER_CONTRADICTS_ITSELF
    return ""


def row_ids(rows: Sequence[AuditRow]) -> list[str]:
    """Each row's id: ``<claim id>#<n>``, n its place among the claim's rows (from 1, in the audit's order)."""
    seen: dict[str, int] = {}
    ids = []
    for row in rows:
        seen[row.claim_id] = seen.get(row.claim_id, 0) + 1
        ids.append(f"{row.claim_id}#{seen[row.claim_id]}")
    return ids


def _number(value: float | None) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "none"
    return f"{value:,.0f}" if float(value).is_integer() and abs(value) >= 1000 else f"{value:.3g}"


def _value(value: float | None, interval: tuple[float, float] | None) -> str:
    text = "" if value is None else _number(value)
    if interval is not None:
        text = f"{text} [{_number(interval[0])}, {_number(interval[1])}]".strip()
    return text or "none"


def sentence(row: AuditRow) -> str:
    """One sentence for a row: its quantity and its finding; for a released row the first sentence of its reason (which
    states what the file shows); else what was claimed against what its source gives."""
    if row.finding:
        return f"{row.quantity}: {row.finding}"
    if row.basis == RELEASED:
        return f"{row.quantity}: {row.why.split('. ')[0].rstrip('.')} ({row.verdict})"
    return (f"{row.quantity}: claimed {_value(row.claimed, row.claimed_interval)}, {SOURCE_WORDS[row.basis]} "
            f"{_value(row.reproduced, row.interval)} ({row.verdict})")


@dataclass(frozen=True)
class Finding:
    """The rows of one claim that are one kind of finding: the claim, the rows' ids, the first row's sentence."""

    claim_id: str
    ids: tuple[str, ...]
    sentence: str

    def text(self) -> str:
        numbers = ", ".join(i.split("#", 1)[1] for i in self.ids)
        return f"{self.claim_id} (#{numbers.replace(', ', ', #')}): {self.sentence}"


def findings(rows: Sequence[AuditRow]) -> dict[str, list[Finding]]:
    """Per kind of :data:`SECTIONS`, the claims with rows of that kind, in the audit's order."""
    grouped: dict[str, dict[str, list[tuple[str, AuditRow]]]] = {kind: {} for kind, _ in SECTIONS}
    for row_id, row in zip(row_ids(rows), rows):
        kind = finding_kind(row)
        if kind:
            grouped[kind].setdefault(row.claim_id, []).append((row_id, row))
    return {kind: [Finding(claim, tuple(i for i, _ in found), sentence(found[0][1])) for claim, found in by_claim.items()]
            for kind, by_claim in grouped.items()}


def _rows(n: int) -> str:
    return f"{n} row{'' if n == 1 else 's'}"


def verdict_line(rows: Sequence[AuditRow]) -> str:
    counts = {v: sum(r.verdict == v for r in rows) for v in VERDICTS}
    return f"{len(rows)} rows: " + ", ".join(f"{n} {v}" for v, n in counts.items()) + "."


def source_of(row: AuditRow) -> str:
    """Where a row's number comes from, in the words the summary uses (from its fields)."""
    from grasprepro.report.audit.released import released_source
    from grasprepro.report.comparability import REHEARSAL

    if row.basis == RELEASED:
        return {"released log": "the authors' released training logs", "object list": "the Cornell object list"}[
            released_source(row)]
    if row.basis == MEASURED:
        if REHEARSAL in row.mismatches:
            return "this run, a rehearsal (synthetic stand-ins)"
        return "this run, on synthetic data" if row.synthetic else "this run, its provenance not synthetic"
    return {ARITHMETIC: "arithmetic on the paper's own numbers", ARCHITECTURE: "the architectures (parameter counts)",
            NO_BASIS: "nothing run for it (the preset ran no such check)"}[row.basis]


def source_lines(rows: Sequence[AuditRow], claims: Sequence[Claim] = ()) -> list[str]:
    """One line per data source (released files first): its rows and their verdicts; then the accuracy claims no
    released log bears on."""
    by_source: dict[str, list[AuditRow]] = {}
    for row in sorted(rows, key=lambda r: SOURCE_ORDER.index(r.basis)):
        by_source.setdefault(source_of(row), []).append(row)
    lines = []
    for source, chosen in by_source.items():
        counts = ", ".join(f"{n} {v}" for v in VERDICTS if (n := sum(r.verdict == v for r in chosen)))
        lines.append(f"{source}: {_rows(len(chosen))} ({counts})")
    released = {r.claim_id for r in rows if r.basis == RELEASED}
    unreached = [c.id for c in claims if "accuracy" in c.checks and c.id not in released]
    if claims and any(r.basis == RELEASED for r in rows):
        lines.append("no released log bears on the accuracy claims " + ", ".join(unreached)
                     + " (every released log is a Cornell run of a GR-AttNet kernel combination: none is of Jacquard, "
                       "of another network or of the transfer)" if unreached else "every accuracy claim has a released row")
    return lines


def _sections(rows: Sequence[AuditRow]) -> list[tuple[str, list[str]]]:
    found = findings(rows)
    out = []
    for kind, title in SECTIONS:
        items = found[kind]
        if not items:
            continue
        shown = [f.text() for f in items[:PER_SECTION]]
        if len(items) > PER_SECTION:
            shown.append(f"and {len(items) - PER_SECTION} more claims: " + ", ".join(f.claim_id for f in items[PER_SECTION:]))
        out.append((f"{title} ({_rows(sum(len(f.ids) for f in items))})", shown))
    return out


def summary_markdown(rows: Sequence[AuditRow], claims: Sequence[Claim] = ()) -> str:
    """The summary as Markdown: the ranked findings, the verdict counts, the sources."""
    parts = ["## Summary", "", "The findings that matter, ranked; each names its rows (`claim#n`: the claim's n-th row "
             "in the table below).", ""]
    sections = _sections(rows)
    for number, (title, items) in enumerate(sections, start=1):
        parts.append(f"{number}. **{title}**")
        parts += [f"   - {item}" for item in items]
    if not sections:
        parts.append("No finding: no row contradicts its claim, and no row names a protocol or selection effect.")
    parts += ["", f"**Verdicts.** {verdict_line(rows)}", "", "**Data sources.**"]
    parts += [f"- {line}" for line in source_lines(rows, claims)]
    return "\n".join(parts) + "\n"


_RST_SPECIAL = re.compile(r"([\\*`|])")


def rst_text(text: str) -> str:
    """Text safe inside reStructuredText: markup characters escaped, no word ending in an underscore (a reference)."""
    return re.sub(r"(\w)_(?=\W|$)", r"\1\\_", _RST_SPECIAL.sub(r"\\\1", text))


def summary_rst(rows: Sequence[AuditRow], claims: Sequence[Claim] = ()) -> str:
    """The summary as reStructuredText, the HTML report's caption of audit.md (in a raw block: Snakemake renders a
    caption with Jinja, which must leave the text alone)."""
    lines = ["Summary: the findings that matter, ranked; each names its rows (claim#n: the claim's n-th row of "
             "audit.md's table).", ""]
    sections = _sections(rows)
    for number, (title, items) in enumerate(sections, start=1):
        lines += [f"{number}. **{rst_text(title)}**", ""]
        lines += [f"   - {rst_text(item)}" for item in items] + [""]
    if not sections:
        lines += ["No finding.", ""]
    lines += [f"**Verdicts.** {rst_text(verdict_line(rows))}", "", "**Data sources.**", ""]
    lines += [f"- {rst_text(line)}" for line in source_lines(rows, claims)] + [""]
    return "{% raw %}\n" + "\n".join(lines) + "\n{% endraw %}\n"

