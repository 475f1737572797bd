"""An audit row of a paired comparison, with the numbers the paired-tests table reads from it.

:class:`PairedRow` is an :class:`~grasprepro.report.audit.rows.AuditRow` (the audit writes it like every other row,
its CSV columns unchanged) that also carries its test in machine-readable fields: which test, how many units, the
difference in percentage points, p and how p was computed, and the fitted variances behind the detectable
difference. ``tables.paired_table`` reads them; nothing parses the row's words.
"""

from __future__ import annotations

from dataclasses import dataclass

from grasprepro.report.audit.rows import PAIRED_ALPHA, AuditRow


@dataclass(frozen=True)
class PairedRow(AuditRow):
    """A paired comparison's audit row and its test's numbers."""

    test: str = ""  # the test, in words
    n_units: int | None = None  # units compared (images; scorings where the data-free reading pools runs)
    nonzero: int | None = None  # units with a nonzero difference (discordant images)
    difference_pct: float | None = None  # first minus second, percentage points
    p_value: float | None = None
    p_mc_error: float | None = None  # Monte-Carlo standard error of p (0: exact)
    image_variance: float | None = None  # fitted between-image variance (logit scale)
    run_variance: float | None = None  # fitted between-run variance (logit scale)


def paired_finding(difference: float, p: float) -> str:
    """What a paired test shows, in words: the first model significantly better, worse, or no significant difference."""
    if p >= PAIRED_ALPHA or difference == 0:
        return f"no significant difference at {PAIRED_ALPHA:g}"
    return f"a significant {'improvement' if difference > 0 else 'deterioration'} at {PAIRED_ALPHA:g}"
