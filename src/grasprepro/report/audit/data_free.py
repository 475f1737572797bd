"""The data-free audit (every preset runs it): parameter counts, Table 5's Wilson intervals and the attempts
behind them, stated bounds, and whether a claimed improvement is distinguishable at the paper's own n."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

from grasprepro import GraspReproError
from grasprepro.metrics import exact_mcnemar_p, wilson_interval
from grasprepro.paper.claims import DATA_FREE_CHECKS, RELEASED_CHECKS, Claim
from grasprepro.report.audit.paired import PairedRow
from grasprepro.report.audit.rows import (
    ARCHITECTURE,
    ARITHMETIC,
    BACK_SOLVED,
    CONSISTENT,
    INCONSISTENT,
    NO_BASIS,
    NOT_CHECKABLE,
    NOT_CLAIMED,
    PAIRED_ALPHA,
    PARAM_ROUNDING_RULES,
    RUNS_POOLED,
    SCORED_ONCE,
    STATED_N,
    VARIANT_BLOCKS,
    AuditRow,
    ParamCounter,
    count_text,
    pct,
    pct_interval,
)
from grasprepro.report.audit.wilson import (
    WilsonFit,
    backsolve_wilson,
    closest_wilson,
    fit_text,
    rounds_to,
    wilson_fit,
    wilson_halfwidth_pct,
)
from grasprepro.uncertainty import WILSON_ATTEMPTS_WORDS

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
        f"{claimed / scale:g}{suffix} stands for [{count_text(lo)}, {count_text(hi)}), so the count "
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
    from grasprepro.report.comparability import rests_on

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
    target = f"{'' if claim.claimed is None else pct(claim.claimed) + ' with '}{pct_interval(lo, hi)}"
    fit = found.at_stated_n
    if found.stated_n_matches:
        why_stated = f"with the stated n={claim.trials}: {fit_text(fit)}, which rounds to the claim at {d} decimal(s)"
    else:
        rate_note = ""
        if claim.claimed is not None and not fit.rate_matches:
            rate_note = f"no k out of {claim.trials} gives {pct(claim.claimed)}; "
        why_stated = (
            f"with the stated n={claim.trials}: {rate_note}the closest, {fit_text(fit)}, "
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
            interval_method=f"Wilson 95% (scipy) of k of the stated n = {claim.trials} trials",
        )
    ]
    rows.append(_backsolved_row(claim, found, n_max))
    return rows


def _backsolved_row(claim: Claim, found: WilsonFindings, n_max: int) -> AuditRow:
    lo, hi = claim.interval
    d = claim.decimals
    rate_part = "" if claim.claimed is None else f"k/n rounds to {pct(claim.claimed)} and "
    if not found.backsolved:
        fit = found.closest
        verdict = INCONSISTENT
        why = (
            f"no n <= {n_max:,} has a k whose {rate_part}Wilson interval rounds to {pct_interval(lo, hi)} "
            f"at {d} decimal(s); the closest: {fit_text(fit)}"
        )
    else:
        n, k = found.backsolved[0]
        fit = found.implied
        others = [kk for nn, kk in found.backsolved if nn == n and kk != k]
        why = (
            f"smallest n whose {rate_part}Wilson interval rounds to the claim: {fit_text(fit)}"
            + (f" (also k={others} at that n)" if others else "")
            + f"; the paper states {claim.trials} trials, so n would count grasp attempts, not trials, and a Wilson "
            "interval over attempts assumes independent attempts, which the attempts of one trial are not (they are "
            "sequential on one scene)"
        )
        verdict = CONSISTENT
        if found.success_cap is not None and k > found.success_cap:
            cap_text = (
                f"{k} successes exceed the {found.success_cap} objects of {claim.trials} trials x "
                f"{claim.objects} object(s) (each object is grasped at most once)"
            )
            if found.capped:
                n2, k2 = found.capped[0]
                fit = wilson_fit(n2, k2, claim.claimed, lo, hi, d, 0.95)
                why += f"; but {cap_text}; with k <= {found.success_cap}: {fit_text(fit)}"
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
        interval_method=f"Wilson 95% (scipy) of k of the back-solved n: {WILSON_ATTEMPTS_WORDS}",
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
                        f"rate {pct(rate)} ({rate_note}); k={k_scaled} of n={trials} gives a half-width of "
                        f"±{halfwidth:.2f}%, which {'rounds' if ok else 'does not round'} to ±{claim.claimed:g}% "
                        f"at {d} decimal(s)"
                    ),
                    data="arithmetic",
                    basis=ARITHMETIC,
                )
            )
    return rows


# --------------------------------------------------------------------------- bounds


def bound_verdict(bound: str, limit: float, value: float | None, interval: tuple[float, float] | None) -> tuple[str, str]:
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
        verdict, reason = bound_verdict(claim.bound, claim.claimed, ref.claimed, ref.interval)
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
    test = "best-case exact McNemar"
    if not reading.printable:
        which = a if not reading.counts_a else b
        why = f"{where}, {scored}: no count k of {reading.n:,} prints as {which.claimed:g}%{pooled_note}"
        return PairedRow(claim.id, quantity, claim.claimed, None, None, NOT_CLAIMED, why, "arithmetic", basis=ARITHMETIC,
                         hypothesis=hypothesis, finding=finding, test=test, n_units=reading.n)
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
    return PairedRow(claim.id, quantity, claim.claimed, float(high), (float(low), float(high)), NOT_CLAIMED, why,
                     "arithmetic", basis=ARITHMETIC, hypothesis=hypothesis, finding=finding, test=test,
                     n_units=reading.n, nonzero=high, difference_pct=100.0 * high / reading.n, p_value=reading.best_p,
                     p_mc_error=0.0)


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
    needed = [c for c in claim.checks if c not in DATA_FREE_CHECKS]
    needs = ", ".join(needed)
    why = f"needs data for check(s) {needs}; the data-free audit does not run them"
    if set(needed) <= RELEASED_CHECKS:
        why = (f"needs the records of the paper's released evidence for check(s) {needs} (paper_tables/released/, "
               "given by --released-logs and --object-list); none was given")
    return AuditRow(
        claim_id=claim.id,
        quantity=claim.quantity,
        claimed=claim.claimed,
        reproduced=None,
        interval=None,
        verdict=NOT_CHECKABLE,
        why=why,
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


def param_counter_from_models() -> ParamCounter:
    """A counter built on :class:`grasprepro.models.spec.ModelSpec` (claims name architectures as specs do)."""
    from grasprepro.models.spec import ModelSpec

    def count(model: str, kernels: tuple[int, ...], variant: str) -> int:
        if model == "grattnet":
            return ModelSpec(model, tuple(kernels) or None, variant).parameters()
        return ModelSpec(model).parameters()

    return count
