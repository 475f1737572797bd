"""The audit: each claim of the paper against what the harness reproduced.

Data-free checks (every preset runs them): parameter counts of the architectures,
Table 5's Wilson intervals recomputed and the number of attempts behind them
back-solved, the "four times the trials" half-width, stated bounds against the
paper's own numbers, and whether a claimed improvement is distinguishable at the paper's
own sample size (:func:`audit_paired`). Data-backed checks (accuracy, timing, simulation,
the paired test on per-image results) live in :mod:`grasprepro.audit_results`; they go
through :func:`check_value`, which never lets a synthetic-data number read as a
reproduction (it decides from the result's provenance field, not from any text).

A claim can give several rows, one per hypothesis (e.g. both architecture variants,
or the stated n and the back-solved n); every claim gives at least one row.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Callable, Iterable, NamedTuple, Sequence

import numpy as np
import pandas as pd
from scipy.stats import norm

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.claims import DATA_FREE_CHECKS, Claim
from grasprepro.metrics import exact_mcnemar_p, wilson_interval
from grasprepro.models.spec import GRATTNET_VARIANTS

CONSISTENT = "consistent"
INCONSISTENT = "inconsistent"
NOT_CHECKABLE = "not checkable on this data"
#: Measured, but under conditions other than the claim's (device, weights, images): shown beside it, no verdict.
NOT_COMPARABLE = "not comparable"
#: Arithmetic on the paper's numbers about something the paper does not claim (the significance of a difference):
#: the row states what the arithmetic shows (its `finding`), never a verdict on the paper.
NOT_CLAIMED = "not claimed"
VERDICTS = (CONSISTENT, INCONSISTENT, NOT_CHECKABLE, NOT_COMPARABLE, NOT_CLAIMED)

SYNTHETIC_WHY = "reproduced on synthetic data: shows the pipeline runs, not a reproduction of the paper's number"
DATA_BACKED_CHECKS = ("accuracy", "timing", "simulation")
PARAM_ROUNDING_RULES = ("nearest", "truncate")
#: Residual blocks of each GR-AttNet variant (its preset in grasprepro.models.spec).
VARIANT_BLOCKS = {variant: preset.residual_blocks for variant, preset in GRATTNET_VARIANTS.items()}
PAIRED_ALPHA = 0.05
#: An audit row's basis: counted from the model definition, recomputed from the paper's printed numbers,
#: measured by this run (data, timing, simulation), or none (nothing was run).
ARCHITECTURE, ARITHMETIC, MEASURED, NO_BASIS = "architecture", "arithmetic", "measured", "none"
BASES = (ARCHITECTURE, ARITHMETIC, MEASURED, NO_BASIS)
STATED_N, BACK_SOLVED = "stated_n", "back_solved"
#: Paired rows: each image scored once, or the scorings of the claim's runs pooled.
SCORED_ONCE, RUNS_POOLED = "scored_once", "runs_pooled"
HYPOTHESES = ("", STATED_N, BACK_SOLVED, SCORED_ONCE, RUNS_POOLED)

ParamCounter = Callable[[str, tuple[int, ...], str], int]
"""(architecture name as in claims.yaml, attention kernel sizes, variant) -> number of parameters."""


@dataclass(frozen=True)
class AuditRow:
    """One verdict on one claim (under one hypothesis)."""

    claim_id: str
    quantity: str
    claimed: float | None
    reproduced: float | None
    interval: tuple[float, float] | None
    verdict: str
    why: str
    data: str
    claimed_interval: tuple[float, float] | None = None
    synthetic: bool = False  # the reproduced value rests on synthetic data (from its provenance)
    basis: str = "measured"  # where the reproduced value comes from: one of BASES (what tables select rows by)
    hypothesis: str = ""  # Wilson rows: "stated_n" (the paper's stated trials) or "back_solved"; else ""
    mismatches: tuple[str, ...] = ()  # not comparable: the conditions that differ (grasprepro.comparability names)
    rests_on: tuple[str, ...] = ()  # what the row rests on beyond the paper: reconstructions, assumptions, open conditions
    finding: str = ""  # not claimed: what the arithmetic shows
    detectable_pct: float | None = None  # paired rows pooled over seeds: minimum detectable difference (grasprepro.seeds)

    @property
    def verdict_text(self) -> str:
        """The verdict in words, carrying what it rests on: "consistent (reconstructed architecture)"."""
        if self.verdict == NOT_CLAIMED:
            return self.finding
        if self.verdict == NOT_COMPARABLE and self.mismatches:
            from grasprepro.comparability import CONDITION_WORDS

            return f"{NOT_COMPARABLE} ({', '.join(CONDITION_WORDS.get(m, m) for m in self.mismatches)})"
        if self.verdict in (CONSISTENT, INCONSISTENT) and self.rests_on:
            return f"{self.verdict} ({'; '.join(self.rests_on)})"
        return self.verdict

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")
        if self.basis not in BASES:
            raise ValueError(f"basis must be one of {BASES}, got {self.basis!r}")
        if self.hypothesis not in HYPOTHESES:
            raise ValueError(f"hypothesis must be one of {HYPOTHESES}, got {self.hypothesis!r}")
        if (self.verdict == NOT_CLAIMED) != bool(self.finding):
            raise ValueError("a 'not claimed' row states its finding, and only such a row has one")


# --------------------------------------------------------------------------- Wilson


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


def _fit(n: int, k: int, rate_pct: float | None, lo_pct: float, hi_pct: float, decimals: int, confidence: float) -> WilsonFit:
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
            fit = _fit(n_i, k_i, rate_pct, lo_pct, hi_pct, decimals, confidence)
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
    return _fit(int(nn[best]), int(kk[best]), rate_pct, lo_pct, hi_pct, decimals, confidence)


def wilson_halfwidth_pct(successes: int, trials: int, confidence: float = 0.95) -> float:
    """Half the width of the Wilson interval, in percent."""
    lo, hi = wilson_interval(successes, trials, confidence)
    return 50.0 * (hi - lo)


# --------------------------------------------------------------------------- formatting


def _pct(value: float) -> str:
    return f"{value:.1f}%"


def _pct_interval(lo: float, hi: float) -> str:
    return f"[{lo:.1f}%, {hi:.1f}%]"


def _count(value: float) -> str:
    return f"{value:,.0f}"


def _fit_text(fit: WilsonFit) -> str:
    return f"k={fit.k} of n={fit.n} ({_pct(100.0 * fit.k / fit.n)}) gives {_pct_interval(fit.lo_pct, fit.hi_pct)}"


# --------------------------------------------------------------------------- parameter counts


def _param_row(claim: Claim, variant: str, count: int, rule: str) -> AuditRow:
    """Compare the printed count (e.g. 2.8M, resolution 0.1M) with an exact count by `rule`.

    nearest: the printed value stands for [claimed - step/2, claimed + step/2);
    truncate: for [claimed, claimed + step). Both readings are stated in `why`.
    """
    claimed, step = float(claim.claimed), float(claim.resolution)
    covers = {
        "nearest": (claimed - step / 2, claimed + step / 2),
        "truncate": (claimed, claimed + step),
    }
    lo, hi = covers[rule]
    ok = lo <= count < hi
    scale, suffix = (1e6, "M") if step >= 1e4 else (1.0, "")
    rounded = math.floor(count / step + 0.5) * step / scale
    truncated = math.floor(count / step) * step / scale
    why = (
        f"{count:,} parameters = {count / scale:.3f}{suffix}: rounded to {step / scale:g}{suffix} it is "
        f"{rounded:g}{suffix}, truncated {truncated:g}{suffix}. Rule '{rule}': the printed "
        f"{claimed / scale:g}{suffix} stands for [{_count(lo)}, {_count(hi)}), so the count "
        f"{'matches' if ok else 'does not match'}"
    )
    blocks = VARIANT_BLOCKS.get(variant)
    described = f"variant '{variant}'" + (f" ({blocks} residual blocks)" if blocks else "")
    kernels = f", kernels {'+'.join(f'{k}x{k}' for k in claim.kernels)}" if claim.kernels else ""
    from grasprepro.models.spec import FAMILY_LABELS

    return AuditRow(
        claim_id=claim.id,
        quantity=f"parameter count of {FAMILY_LABELS[claim.model]}{kernels}, {described}",
        claimed=claimed,
        reproduced=float(count),
        interval=None,
        verdict=CONSISTENT if ok else INCONSISTENT,
        why=why,
        data="architecture",
        basis=ARCHITECTURE,
    )


def audit_params(claim: Claim, param_counter: ParamCounter, rule: str = "nearest") -> list[AuditRow]:
    """One row per architecture variant named in the claim; a count of a reconstructed architecture says so."""
    from grasprepro.comparability import rests_on

    if rule not in PARAM_ROUNDING_RULES:
        raise GraspReproError(f"parameter rounding rule must be one of {PARAM_ROUNDING_RULES}, got {rule!r}")
    rows = []
    basis = rests_on(claim, "params")
    for variant in claim.variants:
        count = int(param_counter(claim.model, tuple(claim.kernels), variant))
        row = _param_row(claim, variant, count, rule)
        if basis:
            row = replace(row, rests_on=basis, why=row.why + f". Rests on: {'; '.join(basis)}: the count is that of the "
                          "harness's reconstruction (grasprepro/models/grattnet.py), whose attention body is not released")
        rows.append(row)
    return rows


# --------------------------------------------------------------------------- Table 5


@dataclass(frozen=True)
class WilsonFindings:
    """What the Wilson arithmetic says about one (rate, interval) claim."""

    at_stated_n: WilsonFit
    stated_n_matches: bool
    backsolved: list[tuple[int, int]]
    closest: WilsonFit | None
    capped: list[tuple[int, int]] | None
    success_cap: int | None

    @property
    def implied(self) -> WilsonFit:
        """The fit the back-solve settles on: the smallest matching n (first k), else the closest fit."""
        if self.backsolved:
            n, k = self.backsolved[0]
            return WilsonFit(n, k, *self._interval(n, k), 0.0, True)
        return self.closest

    @staticmethod
    def _interval(n: int, k: int) -> tuple[float, float]:
        lo, hi = wilson_interval(k, n)
        return 100 * lo, 100 * hi


def wilson_findings(claim: Claim, n_max: int = 5000) -> WilsonFindings:
    """Recompute the claim's 95% interval at its stated n and back-solve the n (and k) behind it."""
    confidence = 0.95
    lo, hi = claim.interval
    d = claim.decimals
    stated = closest_wilson(claim.claimed, lo, hi, [claim.trials], d, confidence=confidence)
    stated_ok = stated.rate_matches and rounds_to(stated.lo_pct, lo, d) and rounds_to(stated.hi_pct, hi, d)
    solved = backsolve_wilson(claim.claimed, lo, hi, d, n_max, confidence=confidence)
    closest = None if solved else closest_wilson(claim.claimed, lo, hi, range(1, n_max + 1), d, confidence=confidence)
    cap = claim.trials * claim.objects if claim.objects else None
    capped = None
    if cap is not None and solved and solved[0][1] > cap:
        capped = backsolve_wilson(claim.claimed, lo, hi, d, n_max, k_max=cap, confidence=confidence)
    return WilsonFindings(stated, stated_ok, solved, closest, capped, cap)


def _wilson_rows(claim: Claim, found: WilsonFindings, n_max: int) -> list[AuditRow]:
    lo, hi = claim.interval
    d = claim.decimals
    target = f"{'' if claim.claimed is None else _pct(claim.claimed) + ' with '}{_pct_interval(lo, hi)}"
    fit = found.at_stated_n
    if found.stated_n_matches:
        why_stated = f"with the stated n={claim.trials}: {_fit_text(fit)}, which rounds to the claim at {d} decimal(s)"
    else:
        rate_note = ""
        if claim.claimed is not None and not fit.rate_matches:
            rate_note = f"no k out of {claim.trials} gives {_pct(claim.claimed)}; "
        why_stated = (
            f"with the stated n={claim.trials}: {rate_note}the closest, {_fit_text(fit)}, "
            f"not {target} (ends compared at {d} decimal(s))"
        )
    rows = [
        AuditRow(
            claim_id=claim.id,
            quantity=f"Wilson 95% interval at the stated n={claim.trials} trials",
            claimed=claim.claimed,
            reproduced=100.0 * fit.k / fit.n,
            interval=(fit.lo_pct, fit.hi_pct),
            verdict=CONSISTENT if found.stated_n_matches else INCONSISTENT,
            why=why_stated,
            data="arithmetic",
            claimed_interval=(lo, hi),
            basis=ARITHMETIC,
            hypothesis=STATED_N,
        )
    ]
    rows.append(_backsolved_row(claim, found, n_max))
    return rows


def _backsolved_row(claim: Claim, found: WilsonFindings, n_max: int) -> AuditRow:
    lo, hi = claim.interval
    d = claim.decimals
    rate_part = "" if claim.claimed is None else f"k/n rounds to {_pct(claim.claimed)} and "
    if not found.backsolved:
        fit = found.closest
        verdict = INCONSISTENT
        why = (
            f"no n <= {n_max:,} has a k whose {rate_part}Wilson interval rounds to {_pct_interval(lo, hi)} "
            f"at {d} decimal(s); the closest: {_fit_text(fit)}"
        )
    else:
        n, k = found.backsolved[0]
        fit = found.implied
        others = [kk for nn, kk in found.backsolved if nn == n and kk != k]
        why = (
            f"smallest n whose {rate_part}Wilson interval rounds to the claim: {_fit_text(fit)}"
            + (f" (also k={others} at that n)" if others else "")
            + f"; the paper states {claim.trials} trials, so n would count grasp attempts, not trials"
        )
        verdict = CONSISTENT
        if found.success_cap is not None and k > found.success_cap:
            cap_text = (
                f"{k} successes exceed the {found.success_cap} objects of {claim.trials} trials x "
                f"{claim.objects} object(s) (each object is grasped at most once)"
            )
            if found.capped:
                n2, k2 = found.capped[0]
                fit = _fit(n2, k2, claim.claimed, lo, hi, d, 0.95)
                why += f"; but {cap_text}; with k <= {found.success_cap}: {_fit_text(fit)}"
            else:
                verdict = INCONSISTENT
                why += f"; but {cap_text}, and no n <= {n_max:,} fits with k <= {found.success_cap}"
    return AuditRow(
        claim_id=claim.id,
        quantity="Wilson 95% interval, n (attempts) back-solved from the printed numbers",
        claimed=claim.claimed,
        reproduced=100.0 * fit.k / fit.n,
        interval=(fit.lo_pct, fit.hi_pct),
        verdict=verdict,
        why=why,
        data="arithmetic",
        claimed_interval=(lo, hi),
        basis=ARITHMETIC,
        hypothesis=BACK_SOLVED,
    )


def _halfwidth_rows(claim: Claim, refs: Sequence[Claim], findings: dict[str, WilsonFindings]) -> list[AuditRow]:
    """The claimed half-width against the Wilson half-width at `factor` x n, for n stated and n back-solved."""
    rows = []
    d = claim.decimals
    for ref in refs:
        found = findings[ref.id]
        implied = found.implied
        rate = ref.claimed if ref.claimed is not None else 100.0 * implied.k / implied.n
        rate_note = "stated" if ref.claimed is not None else f"implied by the back-solve, k={implied.k} of n={implied.n}"
        hypotheses = [
            (ref.trials, round(rate / 100.0 * claim.factor * ref.trials), f"the stated n={ref.trials} trials"),
            (
                implied.n,
                claim.factor * implied.k,
                f"the back-solved n={implied.n}" if found.backsolved else f"n={implied.n} (closest fit; none matches)",
            ),
        ]
        for n, k_scaled, label in hypotheses:
            trials = claim.factor * n
            halfwidth = wilson_halfwidth_pct(k_scaled, trials)
            ok = rounds_to(halfwidth, claim.claimed, d)
            rows.append(
                AuditRow(
                    claim_id=claim.id,
                    quantity=f"Wilson 95% half-width at {claim.factor} x {label} ({ref.id})",
                    claimed=claim.claimed,
                    reproduced=halfwidth,
                    interval=None,
                    verdict=CONSISTENT if ok else INCONSISTENT,
                    why=(
                        f"rate {_pct(rate)} ({rate_note}); k={k_scaled} of n={trials} gives a half-width of "
                        f"±{halfwidth:.2f}%, which {'rounds' if ok else 'does not round'} to ±{claim.claimed:g}% "
                        f"at {d} decimal(s)"
                    ),
                    data="arithmetic",
                    basis=ARITHMETIC,
                )
            )
    return rows


# --------------------------------------------------------------------------- bounds


def _bound_verdict(bound: str, limit: float, value: float | None, interval: tuple[float, float] | None) -> tuple[str, str]:
    """Lower bound: the claim says 'more than limit'; upper: 'at most limit'."""
    unit_free = f"{limit:g}"
    if interval is not None:
        lo, hi = interval
        if bound == "lower":
            if lo > limit:
                return CONSISTENT, f"the whole interval [{lo:g}, {hi:g}] lies above {unit_free}"
            if hi < limit:
                return INCONSISTENT, f"the whole interval [{lo:g}, {hi:g}] lies below {unit_free}"
        else:
            if hi <= limit:
                return CONSISTENT, f"the whole interval [{lo:g}, {hi:g}] lies at or below {unit_free}"
            if lo > limit:
                return INCONSISTENT, f"the whole interval [{lo:g}, {hi:g}] lies above {unit_free}"
        return NOT_CHECKABLE, f"the interval [{lo:g}, {hi:g}] contains {unit_free}: it does not decide"
    if value is None:
        return NOT_CHECKABLE, "no value to compare"
    ok = value > limit if bound == "lower" else value <= limit
    relation = "above" if value > limit else ("equal to" if value == limit else "below")
    return (CONSISTENT if ok else INCONSISTENT), f"{value:g} is {relation} {unit_free}"


def _bound_rows(claim: Claim, refs: Sequence[Claim]) -> list[AuditRow]:
    rows = []
    word = "above" if claim.bound == "lower" else "at most"
    for ref in refs:
        verdict, reason = _bound_verdict(claim.bound, claim.claimed, ref.claimed, ref.interval)
        rows.append(
            AuditRow(
                claim_id=claim.id,
                quantity=f"bound '{word} {claim.claimed:g} {claim.unit}' against the paper's own {ref.id}",
                claimed=claim.claimed,
                reproduced=ref.claimed,
                interval=ref.interval,
                verdict=verdict,
                why=f"the paper's own numbers ({ref.table}, {ref.quantity}): {reason}",
                data="arithmetic",
                basis=ARITHMETIC,
            )
        )
    return rows


# --------------------------------------------------------------------------- paired: distinguishable at the paper's n?


def counts_printed_as(rate_pct: float, n: int, decimals: int) -> list[int]:
    """Every k whose k/n, in percent, rounds to the printed rate at `decimals` places."""
    return [k for k in range(n + 1) if rounds_to(100.0 * k / n, rate_pct, decimals)]


def largest_other_way(difference: int, alpha: float = PAIRED_ALPHA) -> int | None:
    """The most images the other model may win (c) with the first winning c + `difference`, and p < alpha; None if none."""
    if difference <= 0 or exact_mcnemar_p(difference, 0) >= alpha:
        return None
    c = 0
    while exact_mcnemar_p(difference + c + 1, c + 1) < alpha:
        c += 1
    return c


@dataclass(frozen=True)
class PairedReading:
    """The printed accuracies as counts of n scorings: the difference range and the best-case exact McNemar p."""

    n: int
    counts_a: list[int]
    counts_b: list[int]

    @property
    def printable(self) -> bool:
        return bool(self.counts_a and self.counts_b)

    @property
    def difference(self) -> tuple[int, int]:
        return min(self.counts_a) - max(self.counts_b), max(self.counts_a) - min(self.counts_b)

    @property
    def best_p(self) -> float:
        return exact_mcnemar_p(self.difference[1], 0)

    @property
    def can_be_significant(self) -> bool:
        return self.printable and self.best_p < PAIRED_ALPHA


def paired_reading(a: Claim, b: Claim, n: int) -> PairedReading:
    """Every count k of n whose k/n prints as each claim's accuracy."""
    return PairedReading(n, counts_printed_as(a.claimed, n, a.decimals), counts_printed_as(b.claimed, n, b.decimals))


def paired_finding(once: PairedReading, pooled: PairedReading | None, runs: int | None) -> str:
    """What the arithmetic shows, in the words a row's verdict carries."""
    first = f"{'can' if once.can_be_significant else 'cannot'} be significant if each image is scored once"
    if pooled is None:
        return first + "; the number of runs is not stated"
    return first + f"; {'can' if pooled.can_be_significant else 'cannot'} be if {runs} runs are pooled"


def _paired_row(claim: Claim, a: Claim, b: Claim, images, reading: PairedReading, hypothesis: str, finding: str,
                runs: int | None) -> AuditRow:
    from grasprepro.models.spec import FAMILY_LABELS

    scored = (f"each of the {images.count:,} images scored once" if hypothesis == SCORED_ONCE else
              f"{runs} runs x {images.count:,} images = {reading.n:,} scorings pooled")
    where = f"n = {images.count:,} images ({images.basis}: {images.reason})"
    reading_words = "each image scored once" if hypothesis == SCORED_ONCE else f"{runs} runs' scorings pooled"
    quantity = f"{claim.quantity}: n = {images.count:,} images ({images.basis}), {reading_words}; best-case exact McNemar p"
    pooled_note = ("; pooling takes the runs' scorings of the same image as independent trials, which they are not: it "
                   "shows the most a test over pooled scorings could reach" if hypothesis == RUNS_POOLED else "")
    if not reading.printable:
        which = a if not reading.counts_a else b
        why = f"{where}, {scored}: no count k of {reading.n:,} prints as {which.claimed:g}%{pooled_note}"
        return AuditRow(claim.id, quantity, claim.claimed, None, None, NOT_CLAIMED, why, "arithmetic", basis=ARITHMETIC,
                        hypothesis=hypothesis, finding=finding)
    low, high = reading.difference
    other = largest_other_way(high)
    tail = (f"; with b = c + {high}, p < {PAIRED_ALPHA:g} only while {FAMILY_LABELS[b.model]} is right on at most "
            f"c = {other} {'scorings' if hypothesis == RUNS_POOLED else 'images'} {FAMILY_LABELS[a.model]} gets wrong"
            if other is not None else "")
    ka, kb = reading.counts_a, reading.counts_b
    why = (f"{where}, {scored}: {a.claimed:g}% and {b.claimed:g}% of {reading.n:,} are {ka[0]}..{ka[-1]} and "
           f"{kb[0]}..{kb[-1]} correct: a difference of {low}..{high}. Best case for a difference (every disagreement "
           f"favours {FAMILY_LABELS[a.model]}: b = {high}, c = 0): exact McNemar p = {reading.best_p:.3g} "
           f"({'below' if reading.best_p < PAIRED_ALPHA else 'not below'} {PAIRED_ALPHA:g}){tail}{pooled_note}. "
           "The paper claims a higher accuracy, not a significant difference: no verdict")
    return AuditRow(claim.id, quantity, claim.claimed, float(high), (float(low), float(high)), NOT_CLAIMED, why,
                    "arithmetic", basis=ARITHMETIC, hypothesis=hypothesis, finding=finding)


def audit_paired(claim: Claim, by_id: dict[str, Claim]) -> list[AuditRow]:
    """Could the difference between refs[0] and refs[1] be significant, for each image count the claim lists?

    The printed accuracies are counts of n scorings (every k whose k/n rounds to the printed value);
    their difference is a number of scorings. Best case: every disagreement favours the first model
    (b = difference, c = 0). Two readings per image count: each image scored once (n = images), and
    the claim's `runs` runs pooled (n = runs x images). The paper claims a higher accuracy, not a
    significant difference, so no row is a verdict (``NOT_CLAIMED``): each states what the arithmetic
    shows, "cannot be significant if each image is scored once; can be if five runs are pooled".
    """
    a, b = (by_id[r] for r in claim.refs)
    runs_condition = claim.condition("runs")
    runs = runs_condition.values[0] if runs_condition is not None and runs_condition.stated else None
    rows = []
    for images in claim.images:
        once = paired_reading(a, b, images.count)
        pooled = paired_reading(a, b, runs * images.count) if runs else None
        finding = paired_finding(once, pooled, runs)
        rows.append(_paired_row(claim, a, b, images, once, SCORED_ONCE, finding, runs))
        if pooled is not None:
            rows.append(_paired_row(claim, a, b, images, pooled, RUNS_POOLED, finding, runs))
    return rows


# --------------------------------------------------------------------------- the data-free audit


def _pending_row(claim: Claim) -> AuditRow:
    needs = ", ".join(c for c in claim.checks if c not in DATA_FREE_CHECKS)
    return AuditRow(
        claim_id=claim.id,
        quantity=claim.quantity,
        claimed=claim.claimed,
        reproduced=None,
        interval=None,
        verdict=NOT_CHECKABLE,
        why=f"needs data for check(s) {needs}; the data-free audit does not run them",
        data="none",
        claimed_interval=claim.interval,
        basis=NO_BASIS,
    )


def audit_data_free(
    claims: Sequence[Claim],
    param_counter: ParamCounter,
    *,
    param_rounding: str = "nearest",
    n_max: int = 5000,
) -> list[AuditRow]:
    """Rows for every claim: the data-free checks where they apply, a 'not checkable' row otherwise."""
    by_id = {c.id: c for c in claims}
    findings: dict[str, WilsonFindings] = {}

    def wilson_of(claim: Claim) -> WilsonFindings:
        if claim.id not in findings:
            findings[claim.id] = wilson_findings(claim, n_max)
        return findings[claim.id]

    rows: list[AuditRow] = []
    for claim in claims:
        claim_rows: list[AuditRow] = []
        if "params" in claim.checks:
            claim_rows += audit_params(claim, param_counter, param_rounding)
        if "wilson" in claim.checks:
            claim_rows += _wilson_rows(claim, wilson_of(claim), n_max)
        if "halfwidth" in claim.checks:
            refs = [by_id[r] for r in claim.refs]
            for ref in refs:
                if "wilson" not in ref.checks:
                    raise GraspReproError(f"claim {claim.id}: key 'refs': {ref.id} has no 'wilson' check")
                wilson_of(ref)
            claim_rows += _halfwidth_rows(claim, refs, findings)
        if "bound" in claim.checks:
            claim_rows += _bound_rows(claim, [by_id[r] for r in claim.refs])
        if "paired" in claim.checks:
            claim_rows += audit_paired(claim, by_id)
        rows += claim_rows or [_pending_row(claim)]
    return rows


# --------------------------------------------------------------------------- data-backed checks


def _pick_check(claim: Claim, check: str | None) -> str:
    backed = [c for c in claim.checks if c in DATA_BACKED_CHECKS]
    if check is not None:
        if check not in backed:
            raise GraspReproError(f"claim {claim.id}: key 'checks': has no data-backed check {check!r} (has {backed})")
        return check
    if len(backed) != 1:
        raise GraspReproError(f"claim {claim.id}: key 'checks': name the check to apply, one of {backed}")
    return backed[0]


def check_value(
    claim: Claim,
    reproduced: float | None,
    interval: tuple[float, float] | None,
    data: str,
    *,
    synthetic: bool,
    check: str | None = None,
    rel_tolerance: float | None = None,
) -> AuditRow:
    """Compare a reproduced value (in the claim's unit) with the claim.

    - `synthetic` (the result's provenance says synthetic data trained or evaluated it): never a
      verdict on the paper ("not checkable on this data"). `data` only names the source.
    - no reproduced value: "not checkable on this data".
    - accuracy / simulation: consistent when the claimed value lies in the reproduced interval
      (interval-only claims: when the two intervals overlap; bound claims: when the reproduced
      interval lies wholly on the claimed side); no interval: not checkable.
    - timing: consistent when within the relative tolerance (`rel_tolerance`, else the claim's);
      an upper-bound claim: when the reproduced value is at most the bound.
    """
    name = _pick_check(claim, check)
    row = dict(
        claim_id=claim.id, quantity=claim.quantity, claimed=claim.claimed, reproduced=reproduced,
        interval=interval, data=data, claimed_interval=claim.interval, synthetic=bool(synthetic),
    )
    if not data or not data.strip():
        raise GraspReproError(f"claim {claim.id}: the data source of the reproduced value must be named")
    if synthetic:
        return AuditRow(**row, verdict=NOT_CHECKABLE, why=SYNTHETIC_WHY)
    if reproduced is None or (isinstance(reproduced, float) and math.isnan(reproduced)):
        return AuditRow(**row, verdict=NOT_CHECKABLE, why=f"no reproduced value from {data}")
    if name == "timing":
        verdict, why = _timing_verdict(claim, float(reproduced), rel_tolerance)
    else:
        verdict, why = _interval_verdict(claim, interval)
    return AuditRow(**row, verdict=verdict, why=f"{why} ({data})")


def _timing_verdict(claim: Claim, reproduced: float, rel_tolerance: float | None) -> tuple[str, str]:
    if claim.bound is not None:
        return _bound_verdict(claim.bound, claim.claimed, reproduced, None)
    tol = claim.tolerance if rel_tolerance is None else rel_tolerance
    if tol is None:
        raise GraspReproError(f"claim {claim.id}: key 'tolerance': a timing check needs a relative tolerance")
    error = abs(reproduced - claim.claimed) / claim.claimed
    ok = error <= tol + 1e-12
    reason = f" ({claim.tolerance_reason})" if rel_tolerance is None and claim.tolerance_reason else ""
    return (
        CONSISTENT if ok else INCONSISTENT,
        f"{reproduced:g} ms is {100 * error:.1f}% from {claim.claimed:g} ms; tolerance {100 * tol:g}%{reason}",
    )


def _interval_verdict(claim: Claim, interval: tuple[float, float] | None) -> tuple[str, str]:
    if interval is None:
        return NOT_CHECKABLE, "no interval for the reproduced value: a point value alone does not decide"
    lo, hi = interval
    if claim.bound is not None:
        return _bound_verdict(claim.bound, claim.claimed, None, (lo, hi))
    if claim.claimed is not None:
        inside = lo <= claim.claimed <= hi
        where = "inside" if inside else "outside"
        return (CONSISTENT if inside else INCONSISTENT), f"claimed {claim.claimed:g} lies {where} [{lo:g}, {hi:g}]"
    c_lo, c_hi = claim.interval
    overlap = lo <= c_hi and c_lo <= hi
    return (
        CONSISTENT if overlap else INCONSISTENT,
        f"claimed interval [{c_lo:g}, {c_hi:g}] {'overlaps' if overlap else 'does not overlap'} [{lo:g}, {hi:g}]",
    )


# --------------------------------------------------------------------------- output


def param_counter_from_models() -> ParamCounter:
    """A counter built on :class:`grasprepro.models.spec.ModelSpec` (claims name architectures as specs do)."""
    from grasprepro.models.spec import ModelSpec

    def count(model: str, kernels: tuple[int, ...], variant: str) -> int:
        if model == "grattnet":
            return ModelSpec(model, tuple(kernels) or None, variant).parameters()
        return ModelSpec(model).parameters()

    return count


def _flat(row: AuditRow) -> dict:
    record = asdict(row)
    for key in ("interval", "claimed_interval"):
        pair = record.pop(key)
        record[f"{key}_lo"], record[f"{key}_hi"] = pair if pair is not None else (None, None)
    for key in ("mismatches", "rests_on"):
        record[key] = "; ".join(record[key])
    record["verdict_text"] = row.verdict_text
    return record


CSV_COLUMNS = [
    "claim_id", "quantity", "claimed", "claimed_interval_lo", "claimed_interval_hi", "reproduced",
    "interval_lo", "interval_hi", "verdict", "verdict_text", "why", "data", "synthetic", "basis", "hypothesis",
    "mismatches", "rests_on", "finding", "detectable_pct",
]

MARKDOWN_PREFACE = """\
# Audit of the paper's claims

How to read this: each row compares one number the paper claims (see
`paper_tables/claims.yaml` for the sentence it comes from) with what the harness
computed. A claim can have several rows, one per hypothesis (an architecture
variant, the stated or the back-solved number of trials).

- **consistent**: the reproduced value agrees with the claim under the rule in *why*.
- **inconsistent**: it does not.
- **not checkable on this data**: no verdict: the preset did not run what the claim needs, or
  the number is a protocol setting. (A value from synthetic data is "not comparable", its data
  source named: *synthetic numbers show that the pipeline runs; they are never a reproduction of
  the paper's number.*)
- **not comparable**: measured, but under other conditions than the claim's (each claim states its
  conditions in `paper_tables/claims.yaml`: architecture, width, input size, dataset, split mode,
  protocol, weights, device, runs, simulator); the number is shown beside the claim, the verdict
  names each condition that differs and *why* says how (the CSV's `mismatches` lists them).
- **not claimed**: arithmetic on the paper's numbers about something the paper does not claim (the
  significance of a difference); the verdict column states what the arithmetic shows.

A verdict that rests on a reconstruction or an assumption says so in brackets, e.g.
"consistent (reconstructed architecture; assumed input size)"; the CSV's `rests_on` holds it.

*data* says where the reproduced value comes from: `architecture` (counted from the
model definition), `arithmetic` (recomputed from the paper's own printed numbers), or the
dataset or measurement; *synthetic* in the CSV is the provenance flag. Percentages are in
percent, times in ms.

"""


def _cell(value: object) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, tuple):
        return "[" + ", ".join(_cell(v) for v in value) + "]"
    if isinstance(value, float):
        if value.is_integer() and abs(value) >= 1000:
            return f"{value:,.0f}"
        return f"{value:.2f}".rstrip("0").rstrip(".")
    return str(value).replace("|", "\\|").replace("\n", " ")


def audit_markdown(rows: Sequence[AuditRow]) -> str:
    """The audit as a Markdown table with its preface."""
    header = ["claim", "quantity", "claimed", "reproduced", "interval", "verdict", "why", "data"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        claimed = _cell(row.claimed)
        if row.claimed_interval is not None:
            claimed = f"{claimed} {_cell(row.claimed_interval)}".strip()
        reproduced = _cell(row.reproduced)
        if reproduced and row.synthetic:
            reproduced += " (synthetic)"
        cells = [row.claim_id, row.quantity, claimed, reproduced, _cell(row.interval), row.verdict_text, row.why, row.data]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    counts = verdict_counts(rows)
    summary = ", ".join(f"{n} {v}" for v, n in counts.items())
    return MARKDOWN_PREFACE + f"{len(rows)} rows: {summary}.\n\n" + "\n".join(lines) + "\n"


def verdict_counts(rows: Iterable[AuditRow]) -> dict[str, int]:
    """How many rows have each verdict."""
    counts = dict.fromkeys(VERDICTS, 0)
    for row in rows:
        counts[row.verdict] += 1
    return counts


def write_audit(rows: Sequence[AuditRow], out_dir: str | Path) -> tuple[Path, Path]:
    """Write `audit.csv` and `audit.md` into `out_dir` atomically; return their paths."""
    out_dir = Path(out_dir)
    csv_path, md_path = out_dir / "audit.csv", out_dir / "audit.md"
    frame = pd.DataFrame([_flat(r) for r in rows], columns=CSV_COLUMNS)
    with atomic_path(csv_path) as tmp:
        frame.to_csv(tmp, index=False)
    write_text_atomic(md_path, audit_markdown(rows))
    return csv_path, md_path


# --------------------------------------------------------------------------- the full audit


def merge_audit_rows(
    claims: Sequence[Claim], data_free: Sequence[AuditRow], data_backed: Sequence[AuditRow]
) -> list[AuditRow]:
    """Data-free and data-backed rows, claim by claim in the claims' order.

    A claim's placeholder row from :func:`audit_data_free` (data "none": the data-free audit
    did not run its data-backed checks) is dropped when data-backed rows for it are given.
    Rows for an unknown claim id are an error.
    """
    known = {c.id for c in claims}
    for row in list(data_free) + list(data_backed):
        if row.claim_id not in known:
            raise GraspReproError(f"audit row for unknown claim id {row.claim_id!r}")
    backed_ids = {r.claim_id for r in data_backed}
    merged: list[AuditRow] = []
    for claim in claims:
        free = [r for r in data_free if r.claim_id == claim.id]
        if claim.id in backed_ids:
            free = [r for r in free if r.data != "none"]
        merged += free + [r for r in data_backed if r.claim_id == claim.id]
    return merged
