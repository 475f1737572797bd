"""Two architectures on the same images, the image as the unit.

Each image's scorings by one model's runs (its seeds, and its folds wherever several score the same image) make one
number: the model's share of correct scorings of that image. The comparison is a paired sign-flip test on the
per-image differences of the two shares (:func:`grasprepro.uncertainty.sign_flip_test`), with the mean difference
and its bootstrap-over-images interval. An image is one unit however many runs scored it, so the same image is never
counted twice, and no seed of one model is paired with a seed of the other.

The smallest difference this design detects comes from simulation under a model fitted to the same per-image
results (:func:`fit_random_intercept`): logit P(run r scores image i correctly) = a_r + u_i, one intercept per run
and a per-image difficulty u_i ~ N(0, s_image^2) shared by every run of both models (marginal likelihood,
Gauss-Hermite quadrature over u_i). The between-run variance is the spread of the run intercepts within each model,
less their sampling variance. :func:`minimum_detectable_difference` draws data sets of the same shape (the same
images scored by the same runs) with a true logit difference between the models, a new u_i per image and a new
run effect per run, tests each, and finds the difference whose rejection rate at alpha reaches the power.

The sign-flip test holds the runs fixed: it asks whether these trained runs differ on these images. Where runs of one
architecture differ among themselves (seed, fold), a difference between two sets of runs is not a difference between
the architectures, and the simulated rejection rate at no true difference (drawn with new run effects) shows how far
the image-level test then overstates it. The architectures are compared with the run as the unit
(:func:`run_level_test`): each whole run (a seed, its folds together) is one value, its mean per-image share on the
images, and whole runs are reassigned between the two models (:func:`grasprepro.uncertainty.run_permutation_test`);
images pair the runs, since every run scores the same images, so the difference tested is the image-level one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache, reduce

import numpy as np
import pandas as pd

from grasprepro import GraspReproError
from grasprepro.uncertainty import (
    ALPHA,
    BOOTSTRAP_DRAWS,
    REPORT_SEED,
    RunPermutationResult,
    SignFlipResult,
    bootstrap_mean_interval,
    random_signs,
    run_permutation_test,
    sign_flip_p_values,
    sign_flip_test,
)

POWER = 0.8
#: Simulated data sets per difference tried, and the random sign flips each is tested against (shared).
DETECT_DATA_SETS = 500
DETECT_FLIPS = 999
#: Gauss-Hermite nodes of the marginal likelihood over the per-image difficulty.
QUADRATURE_NODES = 30
#: The run key of a per-image row: which training scored it.
RUN_KEYS = ["model", "fold", "seed"]


# --------------------------------------------------------------------------- the per-image outcomes


@dataclass(frozen=True)
class ImageOutcomes:
    """Which run scored which image and whether correctly: images x runs, and each run's model (0: first, 1: second)."""

    images: tuple[str, ...]
    runs: tuple[tuple, ...]  # (model, fold, seed) of each column
    correct: np.ndarray  # images x runs, 0/1 (0 where not scored)
    scored: np.ndarray  # images x runs, bool
    model_of_run: np.ndarray  # runs, 0 or 1

    def counts(self, model: int) -> tuple[np.ndarray, np.ndarray]:
        """Per image: the model's correct scorings and its scorings."""
        columns = self.model_of_run == model
        return (self.correct[:, columns] * self.scored[:, columns]).sum(axis=1), self.scored[:, columns].sum(axis=1)

    def runs_of(self, model: int) -> int:
        return int((self.model_of_run == model).sum())


def image_outcomes(first: pd.DataFrame, second: pd.DataFrame) -> ImageOutcomes:
    """The per-image rows (``image_id``, ``correct`` and :data:`RUN_KEYS`) of two models' runs on one image set, as
    an :class:`ImageOutcomes` of the images both scored. A run scoring an image twice is an error."""
    frames = []
    for model, rows in ((0, first), (1, second)):
        repeated = rows.duplicated(["image_id", *RUN_KEYS])
        if repeated.any():
            row = rows[repeated].iloc[0]
            raise GraspReproError(f"per-image results: image {row['image_id']!r} scored twice by run "
                                  f"{tuple(row[k] for k in RUN_KEYS)}")
        frames.append(rows.assign(_model=model))
    both = sorted(set(first["image_id"]) & set(second["image_id"]))
    rows = pd.concat(frames, ignore_index=True)
    rows = rows[rows["image_id"].isin(both)]
    runs = rows[["_model", *RUN_KEYS]].drop_duplicates().sort_values(["_model", *RUN_KEYS])
    # a run is keyed by its side too: the two sides may hold the same model (one architecture in two runs of a preset)
    run_index = {r: i for i, r in enumerate(runs.itertuples(index=False, name=None))}
    image_index = {image: i for i, image in enumerate(both)}
    correct = np.zeros((len(both), len(run_index)))
    scored = np.zeros((len(both), len(run_index)), dtype=bool)
    for image, correct_value, *key in rows[["image_id", "correct", "_model", *RUN_KEYS]].itertuples(index=False, name=None):
        i, r = image_index[image], run_index[tuple(key)]
        correct[i, r], scored[i, r] = float(bool(correct_value)), True
    return ImageOutcomes(tuple(both), tuple(run[1:] for run in run_index), correct, scored, runs["_model"].to_numpy())


def share_differences(outcomes: ImageOutcomes) -> tuple[np.ndarray, int]:
    """Per image: (first model's share of correct scorings - the second's) x L, as integers, and L (the least common
    multiple of the products of the two run counts per image), so that the test compares sums exactly."""
    correct_a, scored_a = outcomes.counts(0)
    correct_b, scored_b = outcomes.counts(1)
    scale = reduce(math.lcm, {int(a) * int(b) for a, b in zip(scored_a, scored_b)}, 1)
    scaled = (correct_a * (scale // scored_a) - correct_b * (scale // scored_b)).astype(np.int64)
    return scaled, scale


# --------------------------------------------------------------------------- the run as the unit


@dataclass(frozen=True)
class RunLevel:
    """The architectures compared with the run as the unit: each whole run's mean per-image share (percent) and the
    run-label permutation test, or why there is none."""

    first_runs: tuple[float, ...]
    second_runs: tuple[float, ...]
    test: RunPermutationResult | None
    why_none: str = ""


def whole_run_values(outcomes: ImageOutcomes, model: int) -> tuple[list[float], str]:
    """Each whole run of a model (a seed, its folds together): its mean over the images of its share of correct
    scorings of each (percent). Empty, with the reason, where the whole runs do not score every image alike."""
    columns = np.flatnonzero(outcomes.model_of_run == model)
    seeds = sorted({outcomes.runs[c][2] for c in columns})
    values, coverage = [], None
    for seed in seeds:
        mine = [c for c in columns if outcomes.runs[c][2] == seed]
        scored = outcomes.scored[:, mine].sum(axis=1)
        if coverage is None:
            coverage = scored
        if np.any(scored == 0) or not np.array_equal(scored, coverage):
            return [], f"seed {seed}'s runs do not score every image as often as the other whole runs"
        values.append(100.0 * float(np.mean((outcomes.correct[:, mine] * outcomes.scored[:, mine]).sum(axis=1) / scored)))
    return values, ""


def run_level_test(outcomes: ImageOutcomes) -> RunLevel:
    """The run-label permutation test of the two models' whole runs on the images both scored (see the module)."""
    first, why_first = whole_run_values(outcomes, 0)
    second, why_second = whole_run_values(outcomes, 1)
    if why_first or why_second:
        return RunLevel(tuple(first), tuple(second), None, why_first or why_second)
    if len(first) < 2 or len(second) < 2:
        return RunLevel(tuple(first), tuple(second), None,
                        f"{len(first)} and {len(second)} whole run(s): a side needs two runs to show the spread between "
                        "runs, so the architectures are not tested (the image-level test compares these runs)")
    return RunLevel(tuple(first), tuple(second), run_permutation_test(first, second))


# --------------------------------------------------------------------------- the fitted model


@dataclass(frozen=True)
class RandomInterceptFit:
    """logit P(correct) = intercept[run] + u_image, u ~ N(0, image_variance); the runs' spread within each model."""

    intercepts: np.ndarray  # per run (logit)
    image_variance: float  # s_image^2 (logit scale)
    run_variance: float  # between-run variance within a model (logit scale); NaN with one run per model
    standard_errors: np.ndarray  # per run intercept (from the Fisher information given the images)

    @property
    def centre(self) -> float:
        return float(np.mean(self.intercepts))

    def describe(self) -> str:
        run = "not estimable (one run per model)" if math.isnan(self.run_variance) else f"{self.run_variance:.3g}"
        return (f"fitted logistic model with a random intercept per image (marginal likelihood, {QUADRATURE_NODES}-node "
                f"Gauss-Hermite): between-image variance {self.image_variance:.3g}, between-run variance {run} "
                "(logit scale; the run intercepts' variance within each model less their sampling variance)")


def _gauss_hermite() -> tuple[np.ndarray, np.ndarray]:
    nodes, weights = np.polynomial.hermite_e.hermegauss(QUADRATURE_NODES)
    return nodes, np.log(weights / math.sqrt(2 * math.pi))


def _softplus(x: np.ndarray) -> np.ndarray:
    return np.logaddexp(0.0, x)


def fit_random_intercept(outcomes: ImageOutcomes) -> RandomInterceptFit:
    """Maximum marginal likelihood of the run intercepts and the between-image variance (L-BFGS-B, analytic
    gradient; intercepts bounded to [-12, 12] logits and the image sd to [1e-3, 20] for data all right or all
    wrong)."""
    from scipy.optimize import minimize
    from scipy.special import expit, logsumexp, softmax

    y = outcomes.correct * outcomes.scored
    mask = outcomes.scored.astype(float)
    nodes, log_weights = _gauss_hermite()
    runs = y.shape[1]

    def negative(params: np.ndarray) -> tuple[float, np.ndarray]:
        a, sigma = params[:runs], math.exp(params[runs])
        eta = a[:, None] + sigma * nodes[None, :]  # runs x nodes
        joint = y @ eta - mask @ _softplus(eta) + log_weights[None, :]  # images x nodes
        posterior = softmax(joint, axis=1)
        residual = posterior.T @ y - (posterior.T @ mask) * expit(eta).T  # nodes x runs
        grad_a = residual.sum(axis=0)
        grad_log_sigma = float((residual * nodes[:, None]).sum()) * sigma
        return -float(logsumexp(joint, axis=1).sum()), -np.append(grad_a, grad_log_sigma)

    share = (y.sum(axis=0) + 0.5) / (mask.sum(axis=0) + 1.0)
    start = np.append(np.log(share / (1 - share)), 0.0)
    bounds = [(-12.0, 12.0)] * runs + [(math.log(1e-3), math.log(20.0))]
    fitted = minimize(negative, start, jac=True, method="L-BFGS-B", bounds=bounds)
    a, sigma = fitted.x[:runs], math.exp(fitted.x[runs])
    eta = a[:, None] + sigma * nodes[None, :]
    posterior = softmax(y @ eta - mask @ _softplus(eta) + log_weights[None, :], axis=1)
    p = expit(eta).T  # nodes x runs
    information = ((posterior.T @ mask) * p * (1 - p)).sum(axis=0)
    errors = 1.0 / np.sqrt(np.maximum(information, 1e-12))
    return RandomInterceptFit(a, sigma**2, _run_variance(a, errors, outcomes.model_of_run), errors)


def _run_variance(intercepts: np.ndarray, errors: np.ndarray, model_of_run: np.ndarray) -> float:
    """Pooled within-model variance of the run intercepts (ddof = 1) less their mean sampling variance, at least 0;
    NaN when no model has two runs."""
    sums, dof, noise = 0.0, 0, []
    for model in (0, 1):
        values = intercepts[model_of_run == model]
        if values.size > 1:
            sums += float(((values - values.mean()) ** 2).sum())
            dof += values.size - 1
            noise += list(errors[model_of_run == model] ** 2)
    if dof == 0:
        return math.nan
    return max(0.0, sums / dof - float(np.mean(noise)))


# --------------------------------------------------------------------------- the detectable difference


@dataclass(frozen=True)
class Detectable:
    """The smallest difference in accuracy (percentage points) the design detects, and how it was simulated."""

    difference_pct: float  # NaN: no difference up to the largest tried reaches the power
    logit_difference: float
    null_rejection: float  # the simulated test's rejection rate at no true difference (the run effects drawn)
    data_sets: int
    flips: int
    seed: int

    def describe(self) -> str:
        how = (f"simulated: {self.data_sets} data sets of the same images and runs per difference tried, each tested "
               f"against {self.flips} random sign flips, seed {self.seed}; rejection rate at no true difference "
               f"{100 * self.null_rejection:.1f}%")
        if math.isnan(self.difference_pct):
            return f"minimum detectable difference at alpha = {ALPHA:g}, power {POWER:g}: none found ({how})"
        return (f"minimum detectable difference at alpha = {ALPHA:g} (two-sided), power {POWER:g}: "
                f"{self.difference_pct:.1f} percentage points (a logit difference of {self.logit_difference:.2f}; {how})")


def accuracy_difference(fit: RandomInterceptFit, logit_difference: float) -> float:
    """Percentage points of accuracy between two models whose logits differ by `logit_difference` around the fitted
    centre, averaged over the fitted image difficulty and run spread (Gauss-Hermite)."""
    from scipy.special import expit

    nodes, log_weights = _gauss_hermite()
    spread = math.sqrt(fit.image_variance + (0.0 if math.isnan(fit.run_variance) else fit.run_variance))
    eta = fit.centre + spread * nodes
    half = logit_difference / 2
    return 100.0 * float(np.sum(np.exp(log_weights) * (expit(eta + half) - expit(eta - half))))


#: Simulated outcomes held in memory at once (data sets x images x runs), so a large design is simulated in chunks.
DETECT_CHUNK = 2_000_000


def minimum_detectable_difference(outcomes: ImageOutcomes, fit: RandomInterceptFit, alpha: float = ALPHA,
                                  power: float = POWER, data_sets: int = DETECT_DATA_SETS, flips: int = DETECT_FLIPS,
                                  seed: int = REPORT_SEED) -> Detectable:
    """Simulate the design under `fit` with a true logit difference between the models and find the smallest
    difference whose sign-flip test rejects at `alpha` in at least `power` of the data sets (common random numbers
    across the differences tried: each chunk of data sets redraws the same numbers from its own seed; bracketing by
    doubling from 0.25 logits up to 8, then 14 bisections)."""
    from scipy.special import expit

    scored = outcomes.scored
    images, runs = scored.shape
    run_sd = 0.0 if math.isnan(fit.run_variance) else math.sqrt(fit.run_variance)
    signs = random_signs(flips, images, np.random.default_rng([seed, 0]))
    side = np.where(outcomes.model_of_run == 0, 0.5, -0.5)[None, None, :]
    scored_a, scored_b = (scored & (outcomes.model_of_run == m)[None, :] for m in (0, 1))
    count_a, count_b = scored_a.sum(axis=1), scored_b.sum(axis=1)
    per_chunk = max(1, DETECT_CHUNK // (images * runs))
    chunks = [(k, min(per_chunk, data_sets - start)) for k, start in enumerate(range(0, data_sets, per_chunk))]

    def rejection(delta: float) -> float:
        rejected = 0
        for k, size in chunks:
            rng = np.random.default_rng([seed, 1 + k])
            difficulty = rng.normal(0.0, math.sqrt(fit.image_variance), (size, images, 1))
            run_effects = rng.normal(0.0, run_sd, (size, 1, runs))
            uniforms = rng.random((size, images, runs), dtype=np.float32)
            correct = uniforms < expit(fit.centre + delta * side + difficulty + run_effects)
            d = (correct & scored_a[None]).sum(axis=2) / count_a - (correct & scored_b[None]).sum(axis=2) / count_b
            rejected += int((sign_flip_p_values(d, signs) < alpha).sum())
        return rejected / data_sets

    null = rejection(0.0)
    lo, hi = 0.0, 0.25
    while rejection(hi) < power:
        lo, hi = hi, 2 * hi
        if hi > 8.0:
            return Detectable(math.nan, math.nan, null, data_sets, flips, seed)
    for _ in range(14):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if rejection(mid) >= power else (mid, hi)
    return Detectable(accuracy_difference(fit, hi), hi, null, data_sets, flips, seed)


# --------------------------------------------------------------------------- the comparison


@dataclass(frozen=True)
class ImageComparison:
    """Two models on the same images: the per-image share differences, their test, interval and detectable difference."""

    outcomes: ImageOutcomes
    difference_pct: float  # mean over images of (first's share - second's), percentage points
    interval_pct: tuple[float, float]  # bootstrap over images, percentile 95%
    test: SignFlipResult
    fit: RandomInterceptFit
    detectable: Detectable
    run_level: RunLevel
    draws: int = BOOTSTRAP_DRAWS
    seed: int = REPORT_SEED

    @property
    def images(self) -> int:
        return len(self.outcomes.images)

    @property
    def interval_method(self) -> str:
        return f"bootstrap over images, {self.draws:,} draws, seed {self.seed}, percentile 95%"


def compare_images(first: pd.DataFrame, second: pd.DataFrame) -> ImageComparison:
    """The image-level comparison of two models' per-image rows on one image set (see the module's docstring)."""
    outcomes = image_outcomes(first, second)
    if not outcomes.images:
        raise GraspReproError("per-image results: the two models scored no image in common")
    scaled, scale = share_differences(outcomes)
    differences = 100.0 * scaled / scale
    fit, detectable = _fit_and_detect(outcomes.correct.tobytes(), outcomes.scored.tobytes(),
                                      outcomes.model_of_run.astype(np.int64).tobytes(), outcomes.correct.shape)
    return ImageComparison(outcomes, float(differences.mean()), bootstrap_mean_interval(differences),
                           sign_flip_test(scaled), fit, detectable, run_level_test(outcomes))


@lru_cache(maxsize=32)
def _fit_and_detect(correct: bytes, scored: bytes, model_of_run: bytes, shape: tuple[int, int]
                    ) -> tuple[RandomInterceptFit, Detectable]:
    """The fit and the simulated detectable difference of one design's outcomes (a deterministic function of them,
    seeded, so the same outcomes are fitted and simulated once per process)."""
    outcomes = ImageOutcomes((), (), np.frombuffer(correct).reshape(shape), np.frombuffer(scored, dtype=bool).reshape(shape),
                             np.frombuffer(model_of_run, dtype=np.int64))
    fit = fit_random_intercept(outcomes)
    return fit, minimum_detectable_difference(outcomes, fit)
