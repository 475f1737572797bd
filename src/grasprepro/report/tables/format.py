"""The cells of the tables: numbers, counts, parameter counts, means with their spread, intervals, accuracies, p
values, the data label of a row, LaTeX escaping (the one place every table formats its values)."""

from __future__ import annotations

import math
from typing import Any

from grasprepro.report.seeds import SPREAD_FLAG


INVALID = "invalid timing"  # the bench's figures contradicted each other (timing.timing_problems)
SYNTHETIC = "synthetic"
REAL = "real"
NO_DATA = "none"  # a row that no dataset fed: the geometric heuristic's simulation trials


def latex_escape(text: str) -> str:
    """Escape LaTeX's special characters in plain text."""
    replacements = {
        "\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
        "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
    }
    return "".join(replacements.get(ch, ch) for ch in text)


def is_missing(value: Any) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def fmt_number(value: Any, decimals: int = 1) -> str:
    return "" if is_missing(value) else f"{float(value):.{decimals}f}"


def fmt_count(value: Any) -> str:
    return "" if is_missing(value) else f"{int(value):,}"


def fmt_params(value: Any) -> str:
    """2,864,516 -> '2.86M'; small counts in thousands; 0 (the baseline) blank."""
    if is_missing(value) or value == 0:
        return ""
    value = float(value)
    return f"{value / 1e6:.2f}M" if value >= 1e5 else f"{value / 1e3:.1f}k"


def fmt_mean_std(mean: Any, std: Any, runs: Any) -> str:
    if is_missing(mean):
        return ""
    if is_missing(std):
        return f"{mean:.1f} ({int(runs)} run)" if not is_missing(runs) else f"{mean:.1f}"
    return f"{mean:.1f} ± {std:.1f}"


def fmt_interval(lo: Any, hi: Any) -> str:
    return "" if is_missing(lo) or is_missing(hi) else f"[{lo:.1f}, {hi:.1f}]"


def fmt_accuracy(record: dict, protocol: str) -> str:
    """'mean ± std [pooled Wilson lo, hi]' of one protocol column."""
    main = fmt_mean_std(record.get(f"{protocol}_mean_pct"), record.get(f"{protocol}_std_pct"), record.get(f"{protocol}_runs"))
    ci = fmt_interval(record.get(f"{protocol}_ci95_lo_pct"), record.get(f"{protocol}_ci95_hi_pct"))
    return f"{main} {ci}".strip()


def fmt_seed_spread(record: dict, prefix: str = "") -> str:
    """'3 seeds: mean 97.1, sd 1.2, range 95.8-98.3' (+ the flag) from the SEED_SUMMARY_FIELDS under `prefix`."""
    seeds = record.get(f"{prefix}seeds")
    if is_missing(seeds) or is_missing(record.get(f"{prefix}seed_mean_pct")):
        return ""
    if int(seeds) < 2:
        return "1 seed"
    text = (f"{int(seeds)} seeds: mean {record[f'{prefix}seed_mean_pct']:.1f}, sd {record[f'{prefix}seed_sd_pct']:.1f}, "
            f"range {record[f'{prefix}seed_min_pct']:.1f}-{record[f'{prefix}seed_max_pct']:.1f}")
    return text + (f" ({SPREAD_FLAG})" if bool(record.get(f"{prefix}seed_spread_exceeds")) else "")


def data_label(synthetic: Any, datasets: Any = None) -> str:
    """'synthetic' or 'real' from the provenance flag; ``NO_DATA`` where ``datasets`` is given and empty."""
    if is_missing(synthetic) or synthetic == "":
        return ""
    if datasets is not None and (is_missing(datasets) or str(datasets).strip() == ""):
        return NO_DATA
    return SYNTHETIC if bool(synthetic) else REAL


def fmt_p(value: Any) -> str:
    return "" if is_missing(value) else f"{float(value):.3g}"
