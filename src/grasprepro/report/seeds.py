"""The run as the unit of an accuracy: each run's (seed's) accuracy, the spread across runs, the verdict interval.

A run is one seed of the whole protocol, its folds pooled (the claims' ``runs`` condition counts these).

- :func:`seed_summary`: across the seeds of one group and protocol, mean, sd (ddof = 1), range, and
  whether that spread exceeds the binomial uncertainty of one seed (:data:`SPREAD_RULE`);
- :class:`RunVerdict`: the interval a claim that is a mean of r_p runs is judged by, a prediction interval for
  another r_p-run mean (:func:`grasprepro.uncertainty.prediction_interval`); no interval from one run.

The paired comparison of two models is in :mod:`grasprepro.report.paired_images` (the image is its unit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from grasprepro.uncertainty import prediction_interval, wilson_interval_of_count

#: The condition under which the spread across seeds is flagged, in words (tables and notes quote it).
SPREAD_RULE = ("the range of the per-seed accuracies (max - min, percentage points) is wider than the widest of the "
               "per-seed Wilson 95% intervals (hi - lo): the seeds disagree by more than one seed's binomial interval "
               "spans, so a single seed's interval understates the uncertainty of the method")
#: The flag a row carries when :data:`SPREAD_RULE` holds.
SPREAD_FLAG = "spread across seeds exceeds the binomial interval"


# --------------------------------------------------------------------------- accuracy across seeds


@dataclass(frozen=True)
class SeedAccuracy:
    """One seed's accuracy (percent) with its Wilson 95% interval (image sampling only). `correct` is a mean over the
    seed's fold runs where they score the same images (a fraction, never rounded)."""

    seed: int
    correct: float
    n: int

    @property
    def pct(self) -> float:
        return 100.0 * self.correct / self.n

    @property
    def wilson_pct(self) -> tuple[float, float]:
        lo, hi = wilson_interval_of_count(self.correct, self.n)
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


# --------------------------------------------------------------------------- the verdict interval: the run is the unit


@dataclass(frozen=True)
class RunVerdict:
    """The interval a claim is judged by: where another `future_runs`-run mean of the same protocol would fall, from
    this preset's `runs` run accuracies (mean and sd, ddof = 1; each run a seed of the whole protocol, its folds
    pooled). None with one run: there is no estimate of the spread between runs."""

    runs: int
    mean_pct: float
    sd_pct: float  # between runs (NaN with one run)
    future_runs: int
    future_basis: str  # where future_runs comes from, in words

    @property
    def unclipped(self) -> tuple[float, float] | None:
        """The prediction interval as computed (it may reach below 0 or above 100%)."""
        return prediction_interval(self.mean_pct, self.sd_pct, self.runs, self.future_runs)

    @property
    def interval(self) -> tuple[float, float] | None:
        """The prediction interval clipped to the accuracy's range, [0, 100]%: a mean of runs cannot leave it."""
        raw = self.unclipped
        return None if raw is None else (max(raw[0], 0.0), min(raw[1], 100.0))

    @property
    def rule(self) -> str:
        """The rule in words a reader can check, with its numbers."""
        if self.runs < 2:
            return (f"{self.runs} run: no estimate of the spread between runs, so no verdict interval (a run's Wilson "
                    "interval counts image sampling only)")
        r, rp = self.runs, self.future_runs
        if self.interval is None:
            return f"{r} runs without a recorded spread between them: no verdict interval"
        low, high = self.unclipped
        half = (high - low) / 2
        clipped = "" if 0.0 <= low and high <= 100.0 else ", clipped to [0, 100]"
        return (f"prediction interval for a {rp}-run mean over {r} runs: m ± t(0.975, {r - 1})·s·√(1/{r} + 1/{rp}) = "
                f"{self.mean_pct:.2f} ± {half:.2f}{clipped} (m, s: mean and sd of the {r} run accuracies; "
                f"{self.future_basis})")


#: The number of runs a claim's mean is read as when the claim does not say (the widest prediction interval).
UNSTATED_RUNS = 1


def future_runs_of(runs: Sequence[int] | None, claim_id: str | None) -> tuple[int, str]:
    """(r_p, where it comes from): the claim's ``runs`` condition when it names one number, else one run."""
    if runs is not None and len(runs) == 1:
        return int(runs[0]), f"r_p = {int(runs[0])}: the runs condition of {claim_id}"
    if claim_id is None:
        return UNSTATED_RUNS, "r_p = 1: no claim of the paper about this number, so one more run"
    return UNSTATED_RUNS, f"r_p = 1: {claim_id} does not say how many runs its number averages, so read as one"
