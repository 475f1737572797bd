"""Seeds as a factor: per-seed accuracy, the spread across seeds, and the paired test pooled over seeds.

- :func:`seed_summary`: across the seeds of one group and protocol, mean, sd (ddof = 1), range, and
  whether that spread exceeds the binomial uncertainty of one seed (:data:`SPREAD_RULE`);
- :func:`stratified_exact_test`: per-seed McNemar tables (b_s, c_s) combined by the conditional
  binomial test (the exact form of the Mantel–Haenszel test for matched pairs stratified by seed);
- :func:`minimum_detectable_difference`: the smallest true difference in accuracy the pooled test
  detects at alpha = 0.05 (two-sided) with 80% power, the discordant total fixed at the observed one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from grasprepro.metrics import wilson_interval

#: The condition under which the spread across seeds is flagged, in words (tables and notes quote it).
SPREAD_RULE = ("the range of the per-seed accuracies (max - min, percentage points) is wider than the widest of the "
               "per-seed Wilson 95% intervals (hi - lo): the seeds disagree by more than one seed's binomial interval "
               "spans, so a single seed's interval understates the uncertainty of the method")
#: The flag a row carries when :data:`SPREAD_RULE` holds.
SPREAD_FLAG = "spread across seeds exceeds the binomial interval"
DETECT_ALPHA = 0.05
DETECT_POWER = 0.8


# --------------------------------------------------------------------------- accuracy across seeds


@dataclass(frozen=True)
class SeedAccuracy:
    """One seed's accuracy (percent) with its Wilson 95% interval."""

    seed: int
    correct: int
    n: int

    @property
    def pct(self) -> float:
        return 100.0 * self.correct / self.n

    @property
    def wilson_pct(self) -> tuple[float, float]:
        lo, hi = wilson_interval(self.correct, self.n)
        return 100.0 * lo, 100.0 * hi

    @property
    def wilson_width_pct(self) -> float:
        lo, hi = self.wilson_pct
        return hi - lo


@dataclass(frozen=True)
class SeedSummary:
    """Across seeds: mean, sd (ddof = 1; NaN for one seed), min, max and range of the per-seed accuracies (percent)."""

    seeds: int
    mean_pct: float
    sd_pct: float
    min_pct: float
    max_pct: float
    widest_wilson_pct: float  # the widest per-seed Wilson 95% interval, hi - lo

    @property
    def range_pct(self) -> float:
        return self.max_pct - self.min_pct

    @property
    def spread_exceeds(self) -> bool:
        """:data:`SPREAD_RULE`: range > the widest per-seed Wilson width (never with one seed)."""
        return self.seeds > 1 and self.range_pct > self.widest_wilson_pct


def seed_summary(per_seed: Sequence[SeedAccuracy]) -> SeedSummary:
    """Mean, sd (ddof = 1), range and the spread flag of the per-seed accuracies."""
    if not per_seed:
        raise ValueError("seed_summary: no seeds")
    values = [s.pct for s in per_seed]
    mean = sum(values) / len(values)
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else math.nan
    return SeedSummary(len(values), mean, sd, min(values), max(values), max(s.wilson_width_pct for s in per_seed))


# --------------------------------------------------------------------------- the paired test pooled over seeds


@dataclass(frozen=True)
class StratifiedTest:
    """Per-stratum discordant counts (b_s, c_s) and the conditional binomial test of their sums."""

    strata: tuple[tuple[int, int], ...]
    b: int
    c: int
    p: float

    @property
    def discordant(self) -> int:
        return self.b + self.c


def stratified_exact_test(strata: Sequence[tuple[int, int]]) -> StratifiedTest:
    """Exact test of H0 "each discordant pair favours either model with probability 1/2" over every stratum.

    Under H0, b_s | (b_s + c_s) ~ Binomial(b_s + c_s, 1/2) in every stratum (seed), independently, so
    sum b_s ~ Binomial(sum (b_s + c_s), 1/2): scipy's two-sided binomial test of sum b_s. This is exact
    and keeps its level at any count; the Mantel–Haenszel statistic for matched pairs stratified by
    seed, (sum b_s - sum c_s)^2 / sum (b_s + c_s), is its normal approximation.
    """
    from scipy.stats import binomtest

    pairs = tuple((int(b), int(c)) for b, c in strata)
    if any(b < 0 or c < 0 for b, c in pairs):
        raise ValueError(f"stratified_exact_test: negative discordant counts in {pairs}")
    b, c = sum(p[0] for p in pairs), sum(p[1] for p in pairs)
    p = 1.0 if b + c == 0 else float(binomtest(b, b + c, 0.5, alternative="two-sided").pvalue)
    return StratifiedTest(pairs, b, c, p)


def rejection_counts(discordant: int, alpha: float = DETECT_ALPHA) -> list[int]:
    """The counts b of `discordant` for which scipy's two-sided binomial test at 1/2 gives p < alpha."""
    from scipy.stats import binomtest

    if discordant == 0:
        return []  # no discordant pair: the test cannot reject
    return [b for b in range(discordant + 1) if binomtest(b, discordant, 0.5).pvalue < alpha]


def power_at(share: float, discordant: int, alpha: float = DETECT_ALPHA, region: Sequence[int] | None = None) -> float:
    """Exact power of the test of b given `discordant` pairs when each favours the first model with probability `share`
    (`region`: the rejection counts, if already computed)."""
    from scipy.stats import binom

    counts = rejection_counts(discordant, alpha) if region is None else region
    return float(binom.pmf(list(counts), discordant, share).sum()) if counts else 0.0


def minimum_detectable_difference(pairs: int, discordant: int, alpha: float = DETECT_ALPHA,
                                  power: float = DETECT_POWER) -> float:
    """Smallest true difference delta = p_b - p_c (percentage points of accuracy) detected with `power`.

    Assumption: the discordant total D is fixed at the observed one, so the discordant proportion is
    q = D / N (N = `pairs`, images x seeds). A true difference delta makes each discordant pair favour
    the first model with probability share = 1/2 + delta / (2 q); the power is the exact probability,
    b ~ Binomial(D, share), that the two-sided binomial test rejects (p < alpha). Returned: the smallest
    delta with power >= `power` (bisection on the share, to 1e-9), so delta = (2 share - 1) D / N.
    NaN when no count of D can reach p < alpha (then no difference is detectable on these discordant pairs).
    """
    if pairs <= 0 or not 0 <= discordant <= pairs:
        raise ValueError(f"minimum_detectable_difference: need 0 <= discordant ({discordant}) <= pairs ({pairs}), pairs > 0")
    region = rejection_counts(discordant, alpha)
    if not region:
        return math.nan
    lo, hi = 0.5, 1.0  # power(1.0) = 1: b = D is in the region whenever the region is not empty
    while hi - lo > 1e-9:
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if power_at(mid, discordant, alpha, region) >= power else (mid, hi)
    return 100.0 * (2 * hi - 1) * discordant / pairs


def detectable_words(pairs: int, discordant: int, delta_pct: float) -> str:
    """The minimum detectable difference in a sentence (audit rows quote it)."""
    where = (f"{pairs} (image, seed) pairs, {discordant} discordant ({100.0 * discordant / pairs:.1f}%, held fixed)"
             if pairs else "no pairs")
    if math.isnan(delta_pct):
        return f"minimum detectable difference: none ({where}: no count can reach p < {DETECT_ALPHA:g})"
    return (f"minimum detectable difference at alpha = {DETECT_ALPHA:g} (two-sided), power {DETECT_POWER:g}: "
            f"{delta_pct:.1f} percentage points ({where})")
