"""The level of the paired tests, shown by seeded simulation of data sets with no true difference.

**Images** (:class:`ImageDesign`; the CPU preset's shape by default: 160 test images, 3 seeds per model). Each image
has a difficulty u_i ~ N(0, image_sd^2) shared by every seed of both models; optionally an image x model effect
g_im ~ N(0, interaction_sd^2) shared by the seeds of one model (an image that suits one architecture in every seed),
mean zero, so neither model is better; optionally a run effect r_ms ~ N(0, run_sd^2) per seed of each model (one
training better than another of the same architecture). Seed s of model m scores image i correctly with
probability expit(base_logit + u_i + g_im + r_ms). Each data set is tested by

- the image-level test (:mod:`grasprepro.report.paired_images`): the paired sign-flip test of the per-image
  differences of the two models' shares of correct scorings over their seeds;
- the run-label permutation test (:func:`run_level_p_values`): each seed's accuracy one unit, whole runs reassigned
  between the models, exact (the architectures' test; with 3 seeds a side its smallest p is 0.1);
- the test the harness used before (:func:`pooled_seed_p_values`): per-seed discordant pairs, seed s paired with
  seed s, summed over seeds, sum b ~ Binomial(sum (b + c), 1/2). It counts an image once per seed.

With a run effect the image-level test, which holds the runs fixed, rejects far more often than alpha: it compares the
runs, not the architectures; the run-level test keeps its level.

**Trials** (:class:`TrialDesign`; 20 trials per case, both policies on the same scenes). Each scene's objects have
a difficulty shared by both policies (scene effect plus object effect on the logit of an attempt's success); a
policy takes the objects in an order of its own and, as a failed attempt leaves the scene as it was, retries the
same object after a failure; a trial ends when the table is clear or after five successive failures. Each data set
is tested by the per-scene sign-flip test (:func:`grasprepro.simulation.paired.scene_shares`' test), the exact
McNemar test of tables cleared, and the Cochran-Mantel-Haenszel test of attempts stratified by scene (the test the
harness used before: it counts attempts as independent trials).

Every rate is the share of data sets whose p < alpha, with its Monte-Carlo standard error; every simulation is
seeded. ``tests/report/test_calibration.py`` holds the new tests' rates to [0.03, 0.07]; ``scripts/calibration.py`` writes
the old tests' rates beside them (docs/calibration/).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from grasprepro.uncertainty import ALPHA, random_signs, sign_flip_p_values

CALIBRATION_SEED = 20_250_033
CALIBRATION_DATA_SETS = 2_000
#: Random sign flips per simulated data set (shared by the data sets of one simulation).
CALIBRATION_FLIPS = 1_999


@dataclass(frozen=True)
class Level:
    """How often a test rejected at alpha over simulated data sets with no true difference."""

    test: str
    rejections: int
    data_sets: int

    @property
    def rate(self) -> float:
        return self.rejections / self.data_sets

    @property
    def standard_error(self) -> float:
        return math.sqrt(self.rate * (1 - self.rate) / self.data_sets)


def _binomial_half_p(successes: np.ndarray, trials: np.ndarray) -> np.ndarray:
    """Two-sided exact binomial p at 1/2, vectorised: min(1, 2 P(X <= min(k, n - k))) (the distribution is
    symmetric, so this is scipy's ``binomtest``); 1 where there are no trials."""
    from scipy.stats import binom

    low = np.minimum(successes, trials - successes)
    return np.where(trials > 0, np.minimum(1.0, 2 * binom.cdf(low, trials, 0.5)), 1.0)


# --------------------------------------------------------------------------- images


@dataclass(frozen=True)
class ImageDesign:
    """The shape and the effects of simulated per-image results (logit scale); no true difference between models."""

    images: int = 160
    seeds: int = 3  # per model
    base_logit: float = 1.7  # about 85% correct
    image_sd: float = 1.5
    interaction_sd: float = 0.0  # image x model, shared by a model's seeds
    run_sd: float = 0.0  # per seed of each model: one training better than another of the same architecture


def simulate_images(design: ImageDesign, data_sets: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Correct (True) per data set x image x seed, for each of the two models."""
    from scipy.special import expit

    shape = (data_sets, design.images, 1)
    difficulty = rng.normal(0.0, design.image_sd, shape)
    models = []
    for _ in range(2):
        interaction = rng.normal(0.0, design.interaction_sd, shape) if design.interaction_sd else 0.0
        runs = rng.normal(0.0, design.run_sd, (data_sets, 1, design.seeds)) if design.run_sd else 0.0
        p = expit(design.base_logit + difficulty + interaction + runs)
        models.append(rng.random((data_sets, design.images, design.seeds)) < p)
    return models[0], models[1]


def run_level_p_values(correct_a: np.ndarray, correct_b: np.ndarray) -> np.ndarray:
    """The run-label permutation test of each data set, exact: each seed's accuracy one unit, the difference of the two
    models' mean run accuracies against its value over every reassignment of the 2 x seeds runs (as
    :func:`grasprepro.uncertainty.run_permutation_test`)."""
    from itertools import combinations

    accuracy = np.concatenate([correct_a.mean(axis=1), correct_b.mean(axis=1)], axis=1)  # data sets x runs
    runs, first = accuracy.shape[1], correct_a.shape[2]
    weights = np.array([[1.0 / first if r in chosen else -1.0 / (runs - first) for r in range(runs)]
                        for chosen in map(set, combinations(range(runs), first))])
    statistics = accuracy @ weights.T  # data sets x reassignments; the first is the observed one
    observed = np.abs(statistics[:, :1])
    return (np.abs(statistics) >= observed - 1e-12).mean(axis=1)


def image_level_p_values(correct_a: np.ndarray, correct_b: np.ndarray, rng: np.random.Generator,
                         flips: int = CALIBRATION_FLIPS) -> np.ndarray:
    """The image-level test of each data set: sign flips of the per-image share differences."""
    differences = correct_a.mean(axis=2) - correct_b.mean(axis=2)
    return sign_flip_p_values(differences, random_signs(flips, differences.shape[1], rng))


def pooled_seed_p_values(correct_a: np.ndarray, correct_b: np.ndarray) -> np.ndarray:
    """The test the harness used before: seed s of one model against seed s of the other, the discordant pairs
    summed over seeds, sum b ~ Binomial(sum (b + c), 1/2), exact two-sided (an image counted once per seed)."""
    b = (correct_a & ~correct_b).sum(axis=(1, 2))
    c = (~correct_a & correct_b).sum(axis=(1, 2))
    return _binomial_half_p(b, b + c)


def image_levels(design: ImageDesign = ImageDesign(), data_sets: int = CALIBRATION_DATA_SETS,
                 seed: int = CALIBRATION_SEED, alpha: float = ALPHA) -> dict[str, Level]:
    """The rejection rate at `alpha` of the image-level test, the run-level test and the old pooled test on the same
    data sets."""
    rng = np.random.default_rng(seed)
    correct_a, correct_b = simulate_images(design, data_sets, rng)
    found = {"image-level sign-flip test": image_level_p_values(correct_a, correct_b, rng),
             "run-label permutation test": run_level_p_values(correct_a, correct_b),
             "seeds pooled (old)": pooled_seed_p_values(correct_a, correct_b)}
    return {name: Level(name, int((p < alpha).sum()), data_sets) for name, p in found.items()}


# --------------------------------------------------------------------------- trials


@dataclass(frozen=True)
class TrialDesign:
    """Simulated grasp trials of two policies on the same scenes (logit scale); no true difference between them."""

    objects: int = 10
    trials: int = 20
    base_logit: float = 1.4  # an attempt succeeds about 80% of the time
    scene_sd: float = 0.5
    object_sd: float = 1.0
    max_failures: int = 5


@dataclass(frozen=True)
class SimulatedTrials:
    """Per data set x scene x policy: attempts, successes, cleared; per attempt (in order) its success, -1 after."""

    attempts: np.ndarray
    successes: np.ndarray
    cleared: np.ndarray
    outcomes: np.ndarray  # data sets x scenes x policies x steps: 1 success, 0 failure, -1 no attempt


def simulate_trials(design: TrialDesign, data_sets: int, rng: np.random.Generator) -> SimulatedTrials:
    """Sequential attempts: each policy grasps its scene's objects in its own random order, retrying an object after
    a failure (the scene is as it was), until the table is clear or `max_failures` successive failures."""
    from scipy.special import expit

    shape = (data_sets, design.trials)
    logits = (design.base_logit + rng.normal(0.0, design.scene_sd, shape)[..., None]
              + rng.normal(0.0, design.object_sd, (*shape, design.objects)))
    probability = expit(logits)  # per object, shared by both policies
    steps = design.objects * design.max_failures + design.max_failures
    outcomes = np.full((*shape, 2, steps), -1, dtype=np.int8)
    order = np.argsort(rng.random((*shape, 2, design.objects)), axis=-1)
    done = np.zeros((*shape, 2), dtype=int)
    failures = np.zeros((*shape, 2), dtype=int)
    active = np.ones((*shape, 2), dtype=bool)
    for step in range(steps):
        current = np.take_along_axis(order, np.minimum(done, design.objects - 1)[..., None], axis=-1)[..., 0]
        p = np.take_along_axis(np.broadcast_to(probability[:, :, None, :], order.shape), current[..., None], axis=-1)[..., 0]
        success = rng.random(p.shape) < p
        outcomes[..., step] = np.where(active, success, -1)
        done += active & success
        failures = np.where(active & success, 0, failures + (active & ~success))
        active &= (done < design.objects) & (failures < design.max_failures)
    attempts = (outcomes >= 0).sum(axis=-1)
    successes = (outcomes == 1).sum(axis=-1)
    return SimulatedTrials(attempts, successes, successes == design.objects, outcomes)


def scene_p_values(sim: SimulatedTrials, rng: np.random.Generator, flips: int = CALIBRATION_FLIPS) -> np.ndarray:
    """The per-scene test of each data set: sign flips of A's share of successful attempts minus B's, per scene
    (scenes where a policy made no attempt count as zero differences: they change no sum)."""
    share = np.divide(sim.successes, sim.attempts, out=np.zeros(sim.successes.shape), where=sim.attempts > 0)
    usable = (sim.attempts > 0).all(axis=-1)
    differences = np.where(usable, share[..., 0] - share[..., 1], 0.0)
    return sign_flip_p_values(differences, random_signs(flips, differences.shape[1], rng))


def cleared_p_values(sim: SimulatedTrials) -> np.ndarray:
    """The exact McNemar test of tables cleared by one policy only."""
    only_a = (sim.cleared[..., 0] & ~sim.cleared[..., 1]).sum(axis=1)
    only_b = (~sim.cleared[..., 0] & sim.cleared[..., 1]).sum(axis=1)
    return _binomial_half_p(only_a, only_a + only_b)


def attempts_cmh_p_values(sim: SimulatedTrials) -> np.ndarray:
    """The test the harness used before: Cochran-Mantel-Haenszel on attempts, one 2x2 stratum per scene (policy x
    attempt succeeded or failed), continuity-corrected (as R's mantelhaen.test); strata without variance skipped."""
    from scipy.stats import chi2

    a, b = sim.successes[..., 0], sim.attempts[..., 0] - sim.successes[..., 0]
    c, d = sim.successes[..., 1], sim.attempts[..., 1] - sim.successes[..., 1]
    n = a + b + c + d
    usable = (a + b > 0) & (c + d > 0) & (a + c > 0) & (b + d > 0) & (n > 1)
    safe = np.where(usable, n, 2)
    expected = np.where(usable, (a + b) * (a + c) / safe, 0.0)
    variance = np.where(usable, (a + b) * (c + d) * (a + c) * (b + d) / (safe**2 * (safe - 1)), 0.0)
    delta = np.abs(np.where(usable, a, 0).sum(axis=1) - expected.sum(axis=1))
    total = variance.sum(axis=1)
    corrected = np.where(delta >= 0.5, delta - 0.5, delta)
    statistic = np.divide(corrected**2, total, out=np.zeros(total.shape), where=total > 0)
    return np.where(total > 0, chi2.sf(statistic, 1), 1.0)


def trial_levels(design: TrialDesign = TrialDesign(), data_sets: int = CALIBRATION_DATA_SETS,
                 seed: int = CALIBRATION_SEED, alpha: float = ALPHA) -> dict[str, Level]:
    """The rejection rate at `alpha` of the per-scene test, the McNemar test of tables cleared and the old CMH test
    on attempts, on the same simulated trials."""
    rng = np.random.default_rng(seed)
    sim = simulate_trials(design, data_sets, rng)
    found = {"per-scene sign-flip test": scene_p_values(sim, rng), "tables cleared, exact McNemar": cleared_p_values(sim),
             "attempts by scene, CMH (old)": attempts_cmh_p_values(sim)}
    return {name: Level(name, int((p < alpha).sum()), data_sets) for name, p in found.items()}
