"""The paired tests keep their level: seeded simulations of data sets with no true difference (at least 2,000 each),
at the CPU preset's shape, and the simulations' own parts on cases derived by hand. The old tests' rates on the same
data sets are in docs/calibration/ (scripts/calibration.py writes them)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from grasprepro.report.calibration import (
    CALIBRATION_DATA_SETS,
    ImageDesign,
    SimulatedTrials,
    TrialDesign,
    attempts_cmh_p_values,
    cleared_p_values,
    image_levels,
    pooled_seed_p_values,
    run_level_p_values,
    simulate_trials,
    trial_levels,
)

LEVEL = (0.03, 0.07)


def test_the_image_level_test_keeps_its_level_at_the_cpu_presets_shape():
    """160 test images, 3 seeds per model, a per-image difficulty shared by every seed of both models, no true
    difference: the image-level sign-flip test rejects at alpha = 0.05 in 3-7% of 2,000 data sets, with or without an
    image x model effect shared by a model's seeds (which the old pooled test mistakes for a difference)."""
    assert CALIBRATION_DATA_SETS >= 2000
    for interaction in (0.0, 1.0):
        design = ImageDesign(images=160, seeds=3, interaction_sd=interaction)
        level = image_levels(design)["image-level sign-flip test"]
        assert level.data_sets >= 2000 and LEVEL[0] <= level.rate <= LEVEL[1], (interaction, level.rate)


def test_with_a_run_effect_the_image_level_test_compares_runs_and_the_run_level_test_keeps_its_level():
    """A run effect (sd 0.5 on the logit scale per seed of each model, no true difference between the models): the
    image-level test, which holds the runs fixed, rejects in most data sets, so it is no test of the architectures;
    the run-label permutation test rejects in 3-7% at the paper preset's shape (885 images, 5 seeds a side: 252
    reassignments), and never with 3 seeds a side (its smallest p is 0.1)."""
    paper = image_levels(ImageDesign(images=885, seeds=5, run_sd=0.5))
    assert paper["image-level sign-flip test"].rate > 0.3
    assert LEVEL[0] <= paper["run-label permutation test"].rate <= LEVEL[1]
    cpu = image_levels(ImageDesign(run_sd=1.3))  # the CPU preset's fitted between-run variance on its test part: 1.73
    assert cpu["image-level sign-flip test"].rate > 0.3 and cpu["run-label permutation test"].rejections == 0


def test_the_run_level_test_by_hand():
    """Two data sets of 2 images x 3 seeds. First: GR-AttNet's seeds 100, 100, 100%, GR-CNN's 50, 0, 0%: only the
    observed reassignment and its mirror reach the difference, p = 2/20. Second: every seed 50%: p = 1."""
    a = np.array([[[1, 1, 1], [1, 1, 1]], [[1, 0, 1], [0, 1, 0]]], dtype=bool)
    b = np.array([[[0, 0, 0], [1, 0, 0]], [[0, 1, 1], [1, 0, 0]]], dtype=bool)
    assert run_level_p_values(a, b) == pytest.approx([0.1, 1.0])


def test_the_trial_level_comparison_keeps_its_level():
    """20 trials per case, both policies on the same scenes (a difficulty per scene and per object shared by both),
    sequential attempts retrying a failed object: the per-scene sign-flip test rejects in 3-7% of 2,000 data sets
    at 5, 10 and 15 objects. (At 1 object most scenes are cleared at the first attempt by both, so few differences
    are nonzero and the test is conservative: docs/calibration/ shows its rate.)"""
    for objects in (5, 10, 15):
        level = trial_levels(TrialDesign(objects=objects, trials=20))["per-scene sign-flip test"]
        assert level.data_sets >= 2000 and LEVEL[0] <= level.rate <= LEVEL[1], (objects, level.rate)


def test_the_old_pooled_test_by_hand():
    """One data set, 2 images, 2 seeds: seed 0 b = 1 (image 0), c = 0; seed 1 b = 1 (image 0), c = 1 (image 1).
    Summed: b = 2 of 3 discordant pairs; two-sided binomial at 1/2: 2 x P(X <= 1) = 2 x 4/8 = 1."""
    a = np.array([[[True, True], [False, False]]])  # data set x image x seed
    b = np.array([[[False, False], [False, True]]])
    assert pooled_seed_p_values(a, b).tolist() == [1.0]
    # seeds 0-2 each b = 3 (images 0-2), c = 0: b = 9 of 9, p = 2 / 2^9
    a = np.ones((1, 3, 3), bool)
    assert pooled_seed_p_values(a, ~a).tolist() == [pytest.approx(2 / 512)]


def trials_of(a: list[tuple[int, int, bool]], b: list[tuple[int, int, bool]]) -> SimulatedTrials:
    """One data set: per scene (attempts, successes, cleared) of policies A and B."""
    attempts = np.array([[[x[0], y[0]] for x, y in zip(a, b)]])
    successes = np.array([[[x[1], y[1]] for x, y in zip(a, b)]])
    cleared = np.array([[[x[2], y[2]] for x, y in zip(a, b)]])
    return SimulatedTrials(attempts, successes, cleared, np.zeros((*attempts.shape, 0), dtype=np.int8))


def test_the_old_attempt_cmh_by_hand():
    """Strata (A yes, A no, B yes, B no): (3, 1, 1, 3): n = 8, E[a] = 2, Var = 4^4 / (64 x 7) = 4/7;
    (2, 0, 1, 2): n = 5, E[a] = 6/5, Var = 2 x 3 x 3 x 2 / (25 x 4) = 9/25; (2, 0, 3, 0): no failure, skipped.
    sum a - sum E = 5 - 16/5 = 1.8, corrected 1.3: chi2 = 1.69 / (4/7 + 9/25), p = erfc(sqrt(chi2 / 2))."""
    sim = trials_of([(4, 3, False), (2, 2, True), (2, 2, True)], [(4, 1, False), (3, 1, False), (3, 3, True)])
    statistic = 1.69 / (4 / 7 + 9 / 25)
    assert attempts_cmh_p_values(sim).tolist() == [pytest.approx(math.erfc(math.sqrt(statistic / 2)))]
    # tables cleared: only A clears scene 1, both scene 2: one discordant trial, p = 1
    assert cleared_p_values(sim).tolist() == [1.0]


def test_simulated_trials_follow_the_stopping_rules():
    rng = np.random.default_rng(0)
    sure = simulate_trials(TrialDesign(objects=4, trials=3, base_logit=50.0), 2, rng)  # every attempt succeeds
    assert (sure.attempts == 4).all() and (sure.successes == 4).all() and sure.cleared.all()
    never = simulate_trials(TrialDesign(objects=4, trials=3, base_logit=-50.0), 2, rng)  # none does
    assert (never.attempts == 5).all() and (never.successes == 0).all() and not never.cleared.any()
    some = simulate_trials(TrialDesign(objects=3, trials=50), 4, rng)
    steps = some.outcomes
    for outcome in steps.reshape(-1, steps.shape[-1]):
        made = outcome[outcome >= 0]
        runs, run = [], 0
        for ok in made:  # the lengths of the failure streaks, attempt by attempt
            run = 0 if ok else run + 1
            runs.append(run)
        assert max(runs[:-1], default=0) < 5, made  # five successive failures end the trial at once
        assert (made == 1).sum() == 3 or runs[-1] == 5, made  # it ends cleared or after five failures
        assert (outcome[len(made):] == -1).all()
