"""The statistics of grasprepro.uncertainty on cases small enough to derive by hand: the sign-flip test, the two
bootstraps over units, the prediction interval of a mean of runs, the Wilson interval of a fractional count."""

from __future__ import annotations

import math
from itertools import product

import numpy as np
import pytest

from grasprepro.metrics import wilson_interval
from grasprepro.uncertainty import (
    all_signs,
    bootstrap_mean_interval,
    bootstrap_ratio_interval,
    prediction_interval,
    random_signs,
    sign_flip_p_values,
    sign_flip_test,
    wilson_interval_of_count,
)

Z = 1.959963984540054


# --------------------------------------------------------------------------- the sign-flip test


def test_sign_flip_p_enumerated_by_hand():
    """Six images, two seeds per model: shares A = 1, 1, 1, 1/2, 1/2, 0 and B = 0, 1/2, 1/2, 1, 1/2, 0.

    Differences +1, +1/2, +1/2, -1/2, 0, 0; the zeros change no sum, so 2^4 = 16 assignments of the four others.
    The observed sum is 1.5. With +1 first, the three halves must add to at least +0.5: two or three of them
    positive, C(3, 2) + C(3, 3) = 4 assignments; with -1 first they would need +2.5, which is impossible. So
    P(sum >= 1.5) = 4/16; P(sum <= 1.5) = 15/16 (all but +1 +1/2 +1/2 +1/2); two-sided p = 2 x 4/16 = 0.5.
    """
    differences = [1, 0.5, 0.5, -0.5, 0, 0]
    sums = [1 * a + 0.5 * (b + c + d) for a, b, c, d in product((1, -1), repeat=4)]
    assert sum(t >= 1.5 for t in sums) == 4 and sum(t <= 1.5 for t in sums) == 15
    result = sign_flip_test(differences)
    assert (result.p, result.units, result.nonzero, result.exact, result.flips, result.seed) == (0.5, 6, 4, True, 16, None)
    assert result.mc_error == 0.0 and "exact over the 16 sign assignments of the 4 nonzero differences" in result.describe()


def test_sign_flip_edge_cases():
    assert sign_flip_test([0, 0, 0]).p == 1.0 and sign_flip_test([0, 0, 0]).nonzero == 0
    # one nonzero difference: +d and -d; P(sum >= d) = 1/2, P(sum <= d) = 1, p = 2 x 1/2 = 1
    assert sign_flip_test([0, 3, 0]).p == 1.0
    # five +1: only all-positive reaches 5 (1 of 32): p = 2/32; that is the exact McNemar p of (5, 0)
    assert sign_flip_test([1] * 5 + [0] * 10).p == pytest.approx(2 / 32)
    with pytest.raises(ValueError, match="not finite"):
        sign_flip_test([1.0, math.nan])


def test_sign_flip_random_flips_record_their_seed_and_error():
    differences = np.r_[np.ones(12), -np.ones(8)]  # 20 nonzero: 2^20 > 100,000, so random flips
    result = sign_flip_test(differences)
    assert not result.exact and result.flips == 100_000 and result.seed == 0
    # exactly: the sum 4 of twenty +-1 means 12 or more positive; P = sum_{k>=12} C(20, k) / 2^20, p twice that
    exact = 2 * sum(math.comb(20, k) for k in range(12, 21)) / 2**20
    assert result.p == pytest.approx(exact, abs=4 * result.mc_error)
    assert result.mc_error == pytest.approx(math.sqrt(result.p * (1 - result.p) / 100_000))
    assert sign_flip_test(differences).p == result.p  # seeded: the same flips again
    assert "100,000 random sign flips of the 20 nonzero differences, seed 0" in result.describe()


def test_the_matrix_form_equals_scipy_exactly_and_keeps_its_level():
    """sign_flip_p_values with every assignment gives scipy's exact p; with random flips, about the same."""
    rng = np.random.default_rng(5)
    data = rng.choice([-2, -1, 0, 1, 2, 3], size=(40, 8))
    exact = sign_flip_p_values(data, all_signs(8), exact=True)
    assert exact == pytest.approx([sign_flip_test(row).p for row in data], abs=1e-12)
    assert all_signs(2).tolist() == [[1, 1], [-1, 1], [1, -1], [-1, -1]]
    approximate = sign_flip_p_values(data, random_signs(20_000, 8, rng))
    assert np.abs(approximate - exact).max() < 0.03


# --------------------------------------------------------------------------- bootstraps over units


def test_bootstrap_mean_of_two_units_by_hand():
    # two units 0 and 100: a resample's mean is 0, 50 or 100 with probability 1/4, 1/2, 1/4, so its 2.5% and 97.5%
    # quantiles are 0 and 100
    assert bootstrap_mean_interval([0.0, 100.0]) == (0.0, 100.0)
    assert bootstrap_mean_interval([7.0, 7.0, 7.0]) == (7.0, 7.0)  # nothing varies
    assert bootstrap_mean_interval([0.0, 100.0]) == bootstrap_mean_interval([0.0, 100.0])  # seeded


def test_bootstrap_over_trials_keeps_a_trials_attempts_together():
    """20 trials of 5 attempts each: 10 succeed in all five, 10 fail all five, so 50 of 100 attempts succeed.

    Resampling whole trials, the rate is K/20 with K ~ Binomial(20, 1/2) (the number of all-success trials drawn);
    P(K <= 5) = 0.021 and P(K <= 6) = 0.058, so its 2.5% quantile is 6 (30%); by symmetry the 97.5% one is 14 (70%).
    The Wilson interval over the 100 attempts, as if independent, is [40.4%, 59.6%]: much narrower."""
    from scipy.stats import binom

    assert binom.cdf(5, 20, 0.5) < 0.025 < binom.cdf(6, 20, 0.5) and binom.cdf(13, 20, 0.5) < 0.975 < binom.cdf(14, 20, 0.5)
    successes, attempts = [5] * 10 + [0] * 10, [5] * 20
    assert bootstrap_ratio_interval(successes, attempts) == pytest.approx((0.30, 0.70))
    assert wilson_interval(50, 100) == pytest.approx((0.4038, 0.5962), abs=1e-4)
    # one trial, or trials of the same rate: every resample has that rate
    assert bootstrap_ratio_interval([3], [4]) == (0.75, 0.75)
    assert bootstrap_ratio_interval([1, 2], [2, 4]) == (0.5, 0.5)
    assert all(math.isnan(v) for v in bootstrap_ratio_interval([0, 0], [0, 0]))


# --------------------------------------------------------------------------- runs and counts


def test_prediction_interval_by_hand():
    # runs 1, 2, 3: m = 2, s = 1; another 3-run mean: 2 ± t(0.975, 2) x 1 x sqrt(1/3 + 1/3) = 2 ± 4.3027 x 0.8165
    lo, hi = prediction_interval(2.0, 1.0, 3, 3)
    assert (lo, hi) == pytest.approx((2 - 3.5131, 2 + 3.5131), abs=1e-4)
    assert prediction_interval(2.0, math.nan, 1, 5) is None and prediction_interval(2.0, 1.0, 1, 5) is None
    with pytest.raises(ValueError, match="at least one run"):
        prediction_interval(2.0, 1.0, 3, 0)


def test_wilson_of_a_fractional_count_by_hand():
    assert wilson_interval_of_count(7, 20) == pytest.approx(wilson_interval(7, 20), abs=1e-12)  # a whole count: scipy's
    # 91.5 of 96 (a mean over two runs): p = 0.953125; centre (p + z²/192) / (1 + z²/96), half-width
    # z / (1 + z²/96) sqrt(p (1 - p) / 96 + z² / (4 x 96²))
    p = 91.5 / 96
    centre = (p + Z * Z / 192) / (1 + Z * Z / 96)
    half = Z / (1 + Z * Z / 96) * math.sqrt(p * (1 - p) / 96 + Z * Z / (4 * 96 * 96))
    assert wilson_interval_of_count(91.5, 96) == pytest.approx((centre - half, centre + half))
    assert wilson_interval_of_count(91.5, 96) != pytest.approx(wilson_interval(91, 96))
    with pytest.raises(ValueError):
        wilson_interval_of_count(5, 4)


# --------------------------------------------------------------------------- whole runs reassigned


def test_run_permutation_by_hand():
    from grasprepro.uncertainty import run_permutation_test

    # 3 against 3 runs, every run of the first side above every run of the second: of the C(6, 3) = 20 reassignments
    # only the observed one and its mirror reach |difference| = 10, so p = 2 / 20, the smallest this design can give
    three = run_permutation_test([90.0, 95.0, 92.0], [80.0, 85.0, 82.0])
    assert (three.p, three.assignments, three.exact, three.smallest_p) == (pytest.approx(0.1), 20, True, 0.1)
    assert three.difference == pytest.approx(10.0) and three.mc_error == 0.0
    assert "3 against 3 runs, exact over the 20 reassignments of the 6 runs" in three.describe()
    five = run_permutation_test([90, 95, 92, 91, 93], [80, 85, 82, 84, 83])
    assert five.p == pytest.approx(2 / 252) and five.smallest_p == pytest.approx(2 / 252)
    # no spread at all, or a side without runs
    assert run_permutation_test([90.0, 90.0], [90.0, 90.0]).p == 1.0
    assert run_permutation_test([], [90.0]) is None
    with pytest.raises(ValueError, match="one finite value per run"):
        run_permutation_test([math.nan, 1.0], [1.0, 2.0])
