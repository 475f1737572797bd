"""The image-level comparison of two models: per-image shares over runs, the sign-flip test on their differences,
the fitted random-intercept model and the simulated minimum detectable difference."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from grasprepro import GraspReproError
from grasprepro.report.paired_images import (
    ImageOutcomes,
    RandomInterceptFit,
    compare_images,
    fit_random_intercept,
    image_outcomes,
    minimum_detectable_difference,
    share_differences,
)


def rows(model: str, correct_by_seed: dict[int, list[bool]], fold: int = 0) -> pd.DataFrame:
    """Per-image rows of one model: image i's verdict in each seed."""
    return pd.DataFrame([{"image_id": f"img{i}", "correct": ok, "model": model, "fold": fold, "seed": seed}
                         for seed, verdicts in correct_by_seed.items() for i, ok in enumerate(verdicts)])


# A: shares 1, 1, 1, 1/2, 1/2, 0 over two seeds; B: 0, 1/2, 1/2, 1, 1/2, 0
SIX_A = {0: [True, True, True, True, False, False], 1: [True, True, True, False, True, False]}
SIX_B = {0: [False, True, False, True, True, False], 1: [False, False, True, True, False, False]}


def test_six_images_two_seeds_by_hand():
    """Differences +1, +1/2, +1/2, -1/2, 0, 0 (test_uncertainty enumerates the 16 assignments: p = 0.5); the mean
    is 1.5 / 6 = 25 points. Scaled by L = 2 x 2 = 4 they are the integers 4, 2, 2, -2, 0, 0."""
    outcomes = image_outcomes(rows("a", SIX_A), rows("b", SIX_B))
    assert outcomes.images == tuple(f"img{i}" for i in range(6)) and outcomes.runs_of(0) == outcomes.runs_of(1) == 2
    scaled, scale = share_differences(outcomes)
    assert scale == 4 and scaled.tolist() == [4, 2, 2, -2, 0, 0]
    comparison = compare_images(rows("a", SIX_A), rows("b", SIX_B))
    assert comparison.test.p == 0.5 and comparison.test.exact and comparison.test.nonzero == 4
    assert comparison.difference_pct == pytest.approx(25.0) and comparison.images == 6
    lo, hi = comparison.interval_pct
    assert lo < 25.0 < hi and -50.0 <= lo and hi <= 100.0  # a mean of six values in [-50, 100]


def test_unequal_run_counts_and_images_scored_by_one_model():
    a = rows("a", {0: [True, True, False], 1: [True, False, False], 2: [True, True, True]})  # 1, 2/3, 1/3
    b = rows("b", {0: [True, True, True, True]})  # one seed, and an image A never scored
    scaled, scale = share_differences(image_outcomes(a, b))
    assert scale == 3 and scaled.tolist() == [0, -1, -2]  # (1 - 1, 2/3 - 1, 1/3 - 1) x 3; img3 left out


def test_bad_per_image_rows_are_errors():
    twice = pd.concat([rows("a", {0: [True]}), rows("a", {0: [False]})])
    with pytest.raises(GraspReproError, match="image 'img0' scored twice by run"):
        image_outcomes(twice, rows("b", {0: [True]}))
    with pytest.raises(GraspReproError, match="no image in common"):
        compare_images(rows("a", {0: [True]}), rows("b", {0: [True]}).assign(image_id="other"))


def test_the_fit_recovers_a_known_image_spread_and_run_spread():
    """2,000 images, 3 runs per model: logit = run intercept + u_i, u_i ~ N(0, 1.2^2) (seeded). The true image variance
    is 1.44; the runs' variance within a model is (0.09 + 0.0533) / 2 = 0.0717 (intercepts 1.5, 1.8, 2.1 and 1.6, 1.6,
    2.0); over 20 such data sets the fit averages 1.44 and 0.070 (sd 0.11 and 0.019)."""
    rng = np.random.default_rng(11)
    intercepts = np.array([1.5, 1.8, 2.1, 1.6, 1.6, 2.0])
    u = rng.normal(0.0, 1.2, 2000)
    correct = (rng.random((2000, 6)) < 1 / (1 + np.exp(-(intercepts[None] + u[:, None])))).astype(float)
    outcomes = ImageOutcomes(tuple(range(2000)), tuple(range(6)), correct, np.ones((2000, 6), bool), np.array([0, 0, 0, 1, 1, 1]))
    fit = fit_random_intercept(outcomes)
    assert fit.image_variance == pytest.approx(1.44, rel=0.25)
    assert fit.intercepts == pytest.approx(intercepts, abs=0.3)
    assert 0.02 < fit.run_variance < 0.15 and all(0 < e < 0.2 for e in fit.standard_errors)
    one_run = fit_random_intercept(ImageOutcomes((), (), correct[:, [0, 3]], np.ones((2000, 2), bool), np.array([0, 1])))
    assert math.isnan(one_run.run_variance)  # one run per model: nothing to estimate it from


def test_minimum_detectable_difference_near_its_normal_approximation():
    """No image or run spread, 160 images scored by 3 runs of each model at about 85%.

    Per image d = mean of A's 3 verdicts - mean of B's, Var d = (pA (1 - pA) + pB (1 - pB)) / 3. The sign-flip test
    of sum d has null variance n E[d^2] = n (Var d + D^2), D = pA - pB, so power 0.8 at alpha 0.05 needs
    n D = 1.960 sqrt(n (Var d + D^2)) + 0.842 sqrt(n Var d); solved for the logit difference below: about 6.5
    points. The simulation (500 data sets) must land within its Monte-Carlo noise of that."""
    from scipy.optimize import brentq
    from scipy.special import expit, logit

    n, runs, centre = 160, 3, float(logit(0.85))

    def gap(delta: float) -> float:
        pa, pb = expit(centre + delta / 2), expit(centre - delta / 2)
        var = (pa * (1 - pa) + pb * (1 - pb)) / runs
        d = pa - pb
        return n * d - 1.959964 * math.sqrt(n * (var + d * d)) - 0.841621 * math.sqrt(n * var)

    delta = brentq(gap, 0.01, 3.0)
    by_hand = 100 * (expit(centre + delta / 2) - expit(centre - delta / 2))
    assert 6.0 < by_hand < 7.0
    outcomes = image_outcomes(rows("a", {s: [True] * n for s in range(runs)}), rows("b", {s: [True] * n for s in range(runs)}))
    fit = RandomInterceptFit(np.full(2 * runs, centre), 1e-12, 0.0, np.zeros(2 * runs))
    found = minimum_detectable_difference(outcomes, fit)
    assert found.difference_pct == pytest.approx(by_hand, rel=0.1)
    assert found.null_rejection < 0.08 and (found.data_sets, found.flips, found.seed) == (500, 999, 0)
    assert "6." in found.describe() or "7." in found.describe()
