"""Uncertainty with its unit named: the paired sign-flip test, bootstraps over units, the prediction interval of a
mean of runs, and the Wilson interval of a (possibly fractional) count.

Each function counts one kind of unit, and its caller says which (an image, a run, a trial, a scene):

- :func:`sign_flip_test`: the paired sign-flip (permutation) test of per-unit differences (scipy's
  ``permutation_test`` with ``permutation_type='samples'``): exact over every sign assignment where the nonzero
  differences are few enough to enumerate, otherwise :data:`SIGN_FLIPS` random flips with a recorded seed and the
  Monte-Carlo standard error of p;
- :func:`sign_flip_p_values`: the same statistic and p-value rule for many simulated data sets at once, through one
  matrix product over shared random sign flips (the simulations of :mod:`grasprepro.report.paired_images` and
  :mod:`grasprepro.report.calibration` test thousands of data sets; a test shows it equals scipy's exact p);
- :func:`run_permutation_test`: two sets of runs compared with the run as the unit: the difference of their mean
  accuracies, p from reassigning whole runs between the two sides (scipy's ``permutation_test`` with
  ``permutation_type='independent'``; exact over every reassignment where they are few enough);
- :func:`bootstrap_mean_interval` and :func:`bootstrap_ratio_interval`: percentile intervals of a bootstrap over
  units (scipy's ``bootstrap``), the latter resampling whole units with both of their counts (a trial with its
  attempts);
- :func:`prediction_interval`: where the mean of `future` more runs would fall, from the mean and sd of r runs;
- :func:`wilson_interval_of_count`: the Wilson score interval of a count that may be a mean over runs (no rounding).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

ALPHA = 0.05
CONFIDENCE = 0.95
#: Random sign flips of :func:`sign_flip_test` where the nonzero differences are too many to enumerate (exact while
#: 2^m <= SIGN_FLIPS, i.e. m <= 16).
SIGN_FLIPS = 100_000
#: Draws of every bootstrap over units.
BOOTSTRAP_DRAWS = 10_000
#: The seed of every resampling the report does (each result records it).
REPORT_SEED = 0
#: What a Wilson interval over simulated grasp attempts assumes (the paper's method for Table 5): its label wherever
#: it stands beside the bootstrap over trials.
WILSON_ATTEMPTS_WORDS = "assumes independent attempts (the paper's method)"


def _sum(x: np.ndarray, axis: int = -1) -> np.ndarray:
    return np.sum(x, axis=axis)


@dataclass(frozen=True)
class SignFlipResult:
    """A paired sign-flip test of per-unit differences: two-sided p, how it was computed, and the units counted."""

    p: float
    units: int  # differences tested (units with a value from both sides)
    nonzero: int  # of them, differences that are not zero (the only ones a sign flip changes)
    exact: bool  # every one of the 2^nonzero sign assignments enumerated
    flips: int  # sign assignments used: 2^nonzero when exact, else the random flips drawn
    seed: int | None  # the random flips' seed (None when exact)

    @property
    def mc_error(self) -> float:
        """Monte-Carlo standard error of p (0 when exact): sqrt(p (1 - p) / flips)."""
        return 0.0 if self.exact else math.sqrt(self.p * (1.0 - self.p) / self.flips)

    def describe(self) -> str:
        """How p was computed, in words a reader can check."""
        test = "paired sign-flip test (scipy permutation_test, permutation_type='samples', statistic: the sum)"
        if self.nonzero == 0:
            return f"{test}: no nonzero difference among {self.units}"
        if self.exact:
            return f"{test}: exact over the {self.flips:,} sign assignments of the {self.nonzero} nonzero differences"
        return (f"{test}: {self.flips:,} random sign flips of the {self.nonzero} nonzero differences, seed {self.seed}, "
                f"Monte-Carlo standard error of p {self.mc_error:.2g}")


def sign_flip_test(differences: Sequence[float], flips: int = SIGN_FLIPS, seed: int = REPORT_SEED) -> SignFlipResult:
    """Two-sided paired sign-flip test of H0 "each unit's difference is as likely positive as negative".

    Zero differences are left out (flipping their sign changes nothing); on the m nonzero ones scipy's
    ``permutation_test`` enumerates all 2^m sign assignments when 2^m <= `flips`, else draws `flips` random ones
    (seeded; p then counts the observed assignment, so it is never 0). Two-sided p: twice the smaller tail, at most 1.
    Integer differences compare exactly; float ones within scipy's relative tolerance.
    """
    from scipy.stats import permutation_test

    values = np.asarray(differences)
    if values.ndim != 1:
        raise ValueError(f"sign_flip_test: expected one difference per unit, got shape {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError("sign_flip_test: a difference is not finite")
    nonzero = values[values != 0]
    m = int(nonzero.size)
    if m == 0:
        return SignFlipResult(1.0, int(values.size), 0, True, 1, None)
    if m == 1:  # scipy needs two observations; the two assignments +d and -d give p = 2 x min(1/2, 1), at most 1
        return SignFlipResult(1.0, int(values.size), 1, True, 2, None)
    exact = 2**m <= flips
    result = permutation_test((nonzero,), _sum, permutation_type="samples", vectorized=True, n_resamples=flips,
                              batch=min(flips, 10_000), alternative="two-sided", rng=np.random.default_rng(seed))
    return SignFlipResult(float(result.pvalue), int(values.size), m, exact, 2**m if exact else flips,
                          None if exact else seed)


def random_signs(flips: int, units: int, rng: np.random.Generator) -> np.ndarray:
    """`flips` x `units` random signs (+1 or -1, each with probability 1/2)."""
    return np.where(rng.random((flips, units)) < 0.5, -1.0, 1.0)


def all_signs(units: int) -> np.ndarray:
    """Every one of the 2^units sign assignments, one per row."""
    codes = np.arange(2**units)[:, None] >> np.arange(units)[None, :]
    return np.where(codes & 1, -1.0, 1.0)


def sign_flip_p_values(differences: np.ndarray, signs: np.ndarray, exact: bool = False) -> np.ndarray:
    """Two-sided sign-flip p of every row of `differences` (data sets x units), the statistic the sum, its null
    distribution the rows of `signs` (flips x units: random signs, or with `exact` every assignment).

    The same rule as scipy's ``permutation_test``: each tail counts the null sums at least as extreme as the observed
    one (within a relative tolerance of 100 machine epsilons), plus one in numerator and denominator for random flips;
    p is twice the smaller tail, at most 1. One matrix product gives every data set's null distribution, so
    thousands of simulated data sets are tested in a second, every one against the same flips."""
    d = np.asarray(differences, dtype=float)
    observed = d.sum(axis=1)
    null = d @ np.asarray(signs, dtype=float).T  # data sets x flips
    gamma = np.abs(np.finfo(float).eps * 100 * observed)[:, None]
    adjustment = 0 if exact else 1
    total = null.shape[1] + adjustment
    less = ((null <= observed[:, None] + gamma).sum(axis=1) + adjustment) / total
    greater = ((null >= observed[:, None] - gamma).sum(axis=1) + adjustment) / total
    return np.clip(2 * np.minimum(less, greater), 0.0, 1.0)


#: Reassignments of :func:`run_permutation_test` where there are too many to enumerate.
RUN_PERMUTATIONS = 100_000


@dataclass(frozen=True)
class RunPermutationResult:
    """Two sets of runs compared by reassigning whole runs between them: the difference of the mean run values, p."""

    difference: float  # mean of the first side's runs minus the second's
    p: float
    runs: tuple[int, int]  # runs on each side
    exact: bool
    assignments: int  # reassignments used: all of them when exact, else the random ones drawn
    seed: int | None

    @property
    def smallest_p(self) -> float:
        """The smallest two-sided p this design can give (exact): 2 / C(n1 + n2, n1) with equal sides, at most 1."""
        return min(1.0, 2.0 / math.comb(sum(self.runs), self.runs[0]))

    @property
    def mc_error(self) -> float:
        return 0.0 if self.exact else math.sqrt(self.p * (1.0 - self.p) / self.assignments)

    def describe(self) -> str:
        test = ("run-label permutation test (scipy permutation_test, permutation_type='independent', statistic: the "
                "difference of the mean run accuracies)")
        how = (f"exact over the {self.assignments:,} reassignments of the {sum(self.runs)} runs" if self.exact else
               f"{self.assignments:,} random reassignments, seed {self.seed}, Monte-Carlo standard error of p "
               f"{self.mc_error:.2g}")
        return f"{test}: {self.runs[0]} against {self.runs[1]} runs, {how}; the smallest p it can give is {self.smallest_p:.3g}"


def run_permutation_test(first: Sequence[float], second: Sequence[float], permutations: int = RUN_PERMUTATIONS,
                         seed: int = REPORT_SEED) -> RunPermutationResult | None:
    """Two-sided test of H0 "the runs of both sides are exchangeable" (each run one training, scored on the same
    units): the difference of the two sides' mean run values against its distribution over reassignments of whole
    runs. Exact where C(n1 + n2, n1) <= `permutations`. None with fewer than one run on a side."""
    from scipy.stats import permutation_test

    a, b = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    if a.ndim != 1 or b.ndim != 1 or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("run_permutation_test: expected one finite value per run on each side")
    if a.size == 0 or b.size == 0:
        return None
    difference = float(a.mean() - b.mean())
    total = math.comb(a.size + b.size, a.size)
    exact = total <= permutations
    if a.size + b.size < 3 or np.all(np.concatenate([a, b]) == a[0]):
        return RunPermutationResult(difference, 1.0, (int(a.size), int(b.size)), True, total, None)

    def statistic(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
        return np.mean(x, axis=axis) - np.mean(y, axis=axis)

    result = permutation_test((a, b), statistic, permutation_type="independent", vectorized=True,
                              n_resamples=permutations, alternative="two-sided", rng=np.random.default_rng(seed))
    return RunPermutationResult(difference, min(1.0, float(result.pvalue)), (int(a.size), int(b.size)), exact,
                                total if exact else permutations, None if exact else seed)


def bootstrap_mean_interval(values: Sequence[float], draws: int = BOOTSTRAP_DRAWS, seed: int = REPORT_SEED,
                            confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Percentile interval of the mean over a bootstrap of the units (scipy's ``bootstrap``, `draws` resamples of
    the units with replacement, seeded). A single unit, or all units alike, give the value itself at both ends."""
    from scipy.stats import bootstrap

    x = np.asarray(values, dtype=float)
    if x.size == 0:
        raise ValueError("bootstrap_mean_interval: no units")
    if np.all(x == x[0]):
        return float(x[0]), float(x[0])
    result = bootstrap((x,), np.mean, n_resamples=draws, vectorized=True, method="percentile",
                       confidence_level=confidence, rng=np.random.default_rng(seed))
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def bootstrap_ratio_interval(numerators: Sequence[float], denominators: Sequence[float], draws: int = BOOTSTRAP_DRAWS,
                             seed: int = REPORT_SEED, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Percentile interval of sum(numerators) / sum(denominators) over a bootstrap of whole units: each resample
    draws units with replacement and keeps both of a unit's counts together (a trial with all of its attempts)."""
    from scipy.stats import bootstrap

    num, den = np.asarray(numerators, dtype=float), np.asarray(denominators, dtype=float)
    if num.shape != den.shape or num.ndim != 1 or num.size == 0:
        raise ValueError("bootstrap_ratio_interval: need one numerator and one denominator per unit")
    if den.sum() <= 0:
        return math.nan, math.nan
    ratios = np.divide(num, den, out=np.full(num.shape, np.nan), where=den > 0)
    if num.size == 1 or (np.all(den > 0) and np.all(ratios == ratios[0])):
        value = float(num.sum() / den.sum())
        return value, value

    def ratio(n: np.ndarray, d: np.ndarray, axis: int = -1) -> np.ndarray:
        total = d.sum(axis=axis)
        return np.divide(n.sum(axis=axis), total, out=np.full(np.shape(total), np.nan), where=total > 0)

    result = bootstrap((num, den), ratio, n_resamples=draws, vectorized=True, paired=True, method="percentile",
                       confidence_level=confidence, rng=np.random.default_rng(seed))
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def prediction_interval(mean: float, sd: float, runs: int, future: int, confidence: float = CONFIDENCE
                        ) -> tuple[float, float] | None:
    """Where the mean of `future` more runs falls with probability `confidence`, from the mean and sd (ddof = 1) of
    `runs` runs: mean ± t(1 - (1 - confidence) / 2, runs - 1) · sd · sqrt(1 / runs + 1 / future). None with fewer
    than two runs (no estimate of the spread between runs)."""
    from scipy.stats import t

    if future < 1:
        raise ValueError(f"prediction_interval: the future mean needs at least one run, got {future}")
    if runs < 2 or not math.isfinite(sd):
        return None
    half = float(t.ppf(0.5 + confidence / 2, runs - 1)) * sd * math.sqrt(1.0 / runs + 1.0 / future)
    return mean - half, mean + half


def wilson_interval_of_count(successes: float, trials: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval of `successes` of `trials`, where `successes` may be a mean over runs scoring the same
    units (a fraction: never rounded). The closed form; for a whole count it equals scipy's ``method='wilson'``."""
    from scipy.stats import norm

    if trials <= 0 or not 0 <= successes <= trials:
        raise ValueError(f"wilson_interval_of_count: need 0 <= successes ({successes}) <= trials ({trials}), trials > 0")
    z = float(norm.ppf(0.5 + confidence / 2))
    share = successes / trials
    centre = (share + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z / (1 + z * z / trials) * math.sqrt(share * (1 - share) / trials + z * z / (4 * trials * trials))
    return max(0.0, centre - half), min(1.0, centre + half)
