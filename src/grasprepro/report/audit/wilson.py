"""Wilson intervals read backwards: which (successes, trials) print as a claimed rate and interval."""

from __future__ import annotations

import math
from typing import Iterable, NamedTuple

import numpy as np
from scipy.stats import norm

from grasprepro.metrics import wilson_interval
from grasprepro.report.audit.rows import pct, pct_interval


class WilsonFit(NamedTuple):
    """k successes out of n with their Wilson interval (percent) and its distance to a target interval."""

    n: int
    k: int
    lo_pct: float
    hi_pct: float
    deviation: float
    rate_matches: bool


def _z(confidence: float) -> float:
    return float(norm.ppf(0.5 + confidence / 2.0))


def _wilson_closed_form(k: np.ndarray, n: np.ndarray, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score bounds (fractions) for arrays of k and n; used to screen before scipy confirms."""
    z2 = _z(confidence) ** 2
    k = k.astype(float)
    n = n.astype(float)
    centre = (k + z2 / 2.0) / (n + z2)
    half = math.sqrt(z2) / (n + z2) * np.sqrt(np.maximum(k * (n - k) / n, 0.0) + z2 / 4.0)
    return centre - half, centre + half


def _tolerance(decimals: int) -> float:
    """Half a unit of the last printed digit, plus float slack: the 'rounds to' test (ties count)."""
    return 0.5 * 10.0 ** (-decimals) + 1e-9


def rounds_to(value: float, printed: float, decimals: int) -> bool:
    """True when `value` rounds to `printed` at `decimals` places (a tie counts for both neighbours)."""
    return abs(value - printed) <= _tolerance(decimals)


def _candidate_pairs(
    n: np.ndarray, rate_pct: float | None, lo_pct: float, hi_pct: float, decimals: int, k_max: int | None, slack: float
) -> tuple[np.ndarray, np.ndarray]:
    """All (n, k) whose k/n is near the rate (if given) or near the interval (k/n lies inside its Wilson interval)."""
    tol = _tolerance(decimals) + slack
    if rate_pct is not None:
        k_lo = np.floor((rate_pct - tol) / 100.0 * n)
        k_hi = np.ceil((rate_pct + tol) / 100.0 * n)
    else:
        k_lo = np.floor((lo_pct - tol) / 100.0 * n)
        k_hi = np.ceil((hi_pct + tol) / 100.0 * n)
    cap = n if k_max is None else np.minimum(n, k_max)
    k_lo = np.clip(k_lo, 0, cap).astype(np.int64)
    k_hi = np.clip(k_hi, 0, cap).astype(np.int64)
    counts = np.maximum(k_hi - k_lo + 1, 0)
    total = int(counts.sum())
    starts = np.repeat(np.cumsum(counts) - counts, counts)
    kk = np.repeat(k_lo, counts) + (np.arange(total) - starts)
    return np.repeat(n, counts), kk


def wilson_fit(n: int, k: int, rate_pct: float | None, lo_pct: float, hi_pct: float, decimals: int, confidence: float) -> WilsonFit:
    lo, hi = wilson_interval(k, n, confidence)
    deviation = max(abs(100 * lo - lo_pct), abs(100 * hi - hi_pct))
    rate_ok = rate_pct is None or rounds_to(100.0 * k / n, rate_pct, decimals)
    return WilsonFit(n, k, 100 * lo, 100 * hi, deviation, rate_ok)


def backsolve_wilson(
    rate_pct: float | None,
    lo_pct: float,
    hi_pct: float,
    decimals: int = 1,
    n_max: int = 5000,
    *,
    n_min: int = 1,
    k_max: int | None = None,
    n_values: int | None = 1,
    confidence: float = 0.95,
) -> list[tuple[int, int]]:
    """The (n, k) whose k/n rounds to `rate_pct` and whose Wilson interval rounds to [lo_pct, hi_pct].

    "Rounds to" means within half a unit of the last printed digit at `decimals` places
    (ties count). `rate_pct=None` drops the rate condition (the rate is then implied).
    Returns every matching k for the smallest `n_values` values of n that have a match
    (all n up to `n_max` when `n_values` is None), sorted by n then k; [] when none.
    Candidates are screened with the closed-form Wilson bounds over numpy arrays and
    each survivor is confirmed with scipy's interval (:func:`grasprepro.metrics.wilson_interval`).
    """
    if n_min < 1 or n_max < n_min:
        raise ValueError(f"need 1 <= n_min <= n_max, got n_min={n_min}, n_max={n_max}")
    tol = _tolerance(decimals)
    found: list[tuple[int, int]] = []
    distinct: list[int] = []
    for start in range(n_min, n_max + 1, 1000):
        n = np.arange(start, min(start + 1000, n_max + 1), dtype=np.int64)
        nn, kk = _candidate_pairs(n, rate_pct, lo_pct, hi_pct, decimals, k_max, slack=0.0)
        lo, hi = _wilson_closed_form(kk, nn, confidence)
        keep = (np.abs(100 * lo - lo_pct) <= tol + 1e-7) & (np.abs(100 * hi - hi_pct) <= tol + 1e-7)
        if rate_pct is not None:
            keep &= np.abs(100.0 * kk / nn - rate_pct) <= tol
        for n_i, k_i in zip(nn[keep].tolist(), kk[keep].tolist()):
            fit = wilson_fit(n_i, k_i, rate_pct, lo_pct, hi_pct, decimals, confidence)
            if fit.rate_matches and rounds_to(fit.lo_pct, lo_pct, decimals) and rounds_to(fit.hi_pct, hi_pct, decimals):
                if not distinct or distinct[-1] != n_i:
                    distinct.append(n_i)
                found.append((n_i, k_i))
        if n_values is not None and len(distinct) >= n_values:
            break
    if n_values is None:
        return found
    wanted = set(distinct[:n_values])
    return [(n_i, k_i) for n_i, k_i in found if n_i in wanted]


def closest_wilson(
    rate_pct: float | None,
    lo_pct: float,
    hi_pct: float,
    n_values: Iterable[int],
    decimals: int = 1,
    *,
    k_max: int | None = None,
    confidence: float = 0.95,
) -> WilsonFit:
    """The (n, k) among `n_values` whose Wilson interval is closest (largest end error) to [lo_pct, hi_pct].

    With a rate, k is taken from those whose k/n rounds to it, or (for an n where none
    does) from the two k nearest to it; a k whose rate matches is preferred.
    """
    n = np.asarray(sorted(set(int(v) for v in n_values)), dtype=np.int64)
    if n.size == 0 or n[0] < 1:
        raise ValueError("closest_wilson needs positive n values")
    nn, kk = _candidate_pairs(n, rate_pct, lo_pct, hi_pct, decimals, k_max, slack=1.0 if rate_pct is None else 0.0)
    if nn.size == 0:
        raise ValueError("no candidate k for these n values")
    lo, hi = _wilson_closed_form(kk, nn, confidence)
    deviation = np.maximum(np.abs(100 * lo - lo_pct), np.abs(100 * hi - hi_pct))
    mismatch = np.zeros(nn.size, dtype=bool)
    if rate_pct is not None:
        mismatch = np.abs(100.0 * kk / nn - rate_pct) > _tolerance(decimals)
    best = int(np.lexsort((deviation, mismatch))[0])
    return wilson_fit(int(nn[best]), int(kk[best]), rate_pct, lo_pct, hi_pct, decimals, confidence)


def wilson_halfwidth_pct(successes: int, trials: int, confidence: float = 0.95) -> float:
    """Half the width of the Wilson interval, in percent."""
    lo, hi = wilson_interval(successes, trials, confidence)
    return 50.0 * (hi - lo)


def fit_text(fit: WilsonFit) -> str:
    return f"k={fit.k} of n={fit.n} ({pct(100.0 * fit.k / fit.n)}) gives {pct_interval(fit.lo_pct, fit.hi_pct)}"
