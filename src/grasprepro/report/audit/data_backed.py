"""The data-backed audit: each claim against the harness's own results, decided from their fields.

Every kind of claim goes through one rule (:mod:`grasprepro.report.comparability`): a result gets
consistent / inconsistent only when every condition the claim states for its check matches;
otherwise it stands beside the claim as "not comparable", the row listing every condition that
differs (the ``mismatches`` field, and in words in *why*). A verdict carries what it rests on
(``rests_on``: "reconstructed architecture", assumed or unstated conditions).

- accuracy: the claim against every group of its architecture (and kernels) on its dataset's
  format, the run as the unit: the mean of the runs (seeds) and the prediction interval for another
  mean of as many runs as the claim's (:class:`grasprepro.report.seeds.RunVerdict`), each run's and
  the pooled Wilson interval beside it (image sampling only); no verdict from one run (the paper's
  protocol and the held-out test; best and last checkpoint for the transfer to a multi-object set);
- timing: the claim's conditions plus the FLOPs at the measured size and the timing's own
  ``valid`` flag. Kernel claims are compared with the forward pass, pipeline claims with the whole
  pipeline (the claim's ``measures``) and with the re-implementation of the public evaluation loop;
- simulation: the harness's simulator is not the paper's, so every rate is "not comparable: a
  different simulator"; the trial is the unit of its interval (a bootstrap over trials), the Wilson
  interval over attempts beside it (the data-free Wilson checks are in :mod:`grasprepro.report.audit.data_free`);
- paired: the two models of a paired claim on the same images, the image as the unit: per part, each
  image's share of correct scorings over each model's runs, the paired sign-flip test of the per-image
  differences, their mean with a bootstrap interval, and the minimum detectable difference
  (:mod:`grasprepro.report.paired_images`); beside it, descriptive rows of each run pair's exact McNemar
  table (per fold and seed, and a seed's disjoint val folds together), labelled per seed.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Iterable, Sequence

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.metrics import exact_mcnemar_p
from grasprepro.models.spec import FAMILY_LABELS, ModelSpec
from grasprepro.paper.claims import CLAIM_FORMATS, Claim
from grasprepro.report.audit.data_free import bound_verdict
from grasprepro.report.audit.paired import PairedRow, paired_finding
from grasprepro.report.audit.rows import (
    CONSISTENT,
    DATA_BACKED_CHECKS,
    IMAGE,
    INCONSISTENT,
    NO_BASIS,
    NOT_CHECKABLE,
    NOT_CLAIMED,
    NOT_COMPARABLE,
    PAIRED_ALPHA,
    RUN_UNIT,
    RUNS_POOLED,
    SCORED_ONCE,
    SYNTHETIC_WHY,
    TRIAL,
    AuditRow,
)
from grasprepro.report.comparability import (
    REHEARSAL,
    REHEARSAL_WORDS,
    Mismatch,
    accuracy_measured,
    mismatches,
    rehearsal_label,
    rests_on,
    simulation_measured,
    timing_mismatches,
)
from grasprepro.report.paired_images import ImageComparison, compare_images
from grasprepro.report.results import GROUP_KEYS, SCORING_LABELS, LoadedResults
from grasprepro.report.seeds import RunVerdict, future_runs_of
from grasprepro.uncertainty import WILSON_ATTEMPTS_WORDS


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
        return bound_verdict(claim.bound, claim.claimed, reproduced, None)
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
        return bound_verdict(claim.bound, claim.claimed, None, (lo, hi))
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


NOT_RUN = "not run in this preset"
#: The dataset format a claim's dataset is in.
TIMING_ROWS = {"kernel": ("forward_ms_median", "forward pass only (kernel time), median"),
               "pipeline": ("pipeline_ms_median", "the harness's whole pipeline (files to rectangles), median")}
REFERENCE_ROW = ("reference_pipeline_ms_median",
                 "a re-implementation of the public evaluation loop, timed the way that loop times itself, median")


def spec_of(group: dict) -> ModelSpec | None:
    """The model spec a result row records (None for the centre baseline)."""
    import json

    return ModelSpec.from_dict(json.loads(group["model_spec"])) if group.get("model_spec") else None


def claim_matches(claim: Claim, spec: ModelSpec | None) -> bool:
    """Is `spec` the architecture the claim is about (its kernels, where the claim names them)?"""
    if spec is None or spec.name != claim.model:
        return False
    return not claim.kernels or tuple(sorted(claim.kernels)) == tuple(sorted(spec.kernels or ()))


def _not_run(claim: Claim, what: str) -> AuditRow:
    return AuditRow(claim.id, claim.quantity, claim.claimed, None, None, NOT_CHECKABLE, f"{NOT_RUN}: {what}", "none",
                    claim.interval, basis=NO_BASIS)


def judged(claim: Claim, check: str, found: Sequence[Mismatch], reproduced: float, interval: tuple[float, float] | None,
           data: str, *, synthetic: bool, quantity: str) -> AuditRow:
    """The comparability rule: "not comparable" naming every mismatch, else the claim's verdict; both carry `rests_on`."""
    basis = rests_on(claim, check)
    if found:
        return AuditRow(claim.id, quantity, claim.claimed, reproduced, interval, NOT_COMPARABLE,
                        "not comparable: " + "; ".join(m.words for m in found), data, claim.interval, bool(synthetic),
                        mismatches=tuple(m.condition for m in found), rests_on=basis)
    row = check_value(claim, reproduced, interval, data, synthetic=synthetic, check=check)
    why = row.why + (f"; rests on: {'; '.join(basis)}" if basis and row.verdict in (CONSISTENT, INCONSISTENT) else "")
    return replace(row, quantity=quantity, why=why, rests_on=basis)


def _dataset_label(group: dict, role: str = "eval") -> str:
    """The dataset behind a group's numbers; for a transfer, the training set too."""
    label = f"{group[f'{role}_dataset']} ({group[f'{role}_source']}, {group[f'{role}_images']} images)"
    if role == "eval" and group.get("transfer"):
        label += f", trained on {_dataset_label(group, 'train')}"
    return label


# --------------------------------------------------------------------------- accuracy


def run_verdict(claim: Claim | None, group: dict, scoring: str) -> RunVerdict:
    """The verdict interval of one group scored one way: its runs (seeds, each its folds pooled) against a mean of as
    many runs as `claim` states (one where it states none, or without a claim)."""
    runs = claim.condition("runs") if claim is not None else None
    future, basis = future_runs_of(runs.values if runs is not None else None, claim.id if claim else None)
    count = group[f"{scoring}_seeds"]
    return RunVerdict(0 if _missing(count) else int(count), group[f"{scoring}_seed_mean_pct"],
                      group[f"{scoring}_seed_sd_pct"], future, basis)


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def image_sampling_words(group: dict, scoring: str, per_run: Sequence[dict]) -> str:
    """Each run's Wilson interval and the pooled one, labelled as what they count (image sampling only)."""
    runs = "; ".join(f"seed {int(r['seed'])} {r['accuracy_pct']:.1f}% [{r['ci95_lo_pct']:.1f}, {r['ci95_hi_pct']:.1f}]"
                     for r in per_run)
    return (f"beside it, image sampling only (Wilson 95%): pooled {group[f'{scoring}_pooled_pct']:.1f}% "
            f"[{group[f'{scoring}_ci95_lo_pct']:.1f}, {group[f'{scoring}_ci95_hi_pct']:.1f}] of "
            f"{group[f'{scoring}_n']:.0f} images" + (f"; per run: {runs}" if runs else ""))


def judge_accuracy(claim: Claim, group: dict, scoring: str, per_run: Sequence[dict] = ()) -> AuditRow:
    """One accuracy group scored one way (val_best, test_best, ...: a key of SCORINGS) against the claim, the run as
    the unit: the mean of its runs, judged by the prediction interval for a mean of the claim's runs (`per_run`: the
    group's rows of :attr:`LoadedResults.seeds` for this scoring, whose Wilson intervals stand beside it)."""
    transfer = bool(group["transfer"])
    where = f"trained on {_dataset_label(group, 'train')}" if transfer else f"split {group['split']} ({group['split_mode']})"
    verdict = run_verdict(claim, group, scoring)
    quantity = (f"{claim.quantity}: {group['model']} on {group['eval_dataset']} ({where}, {verdict.runs} run(s), "
                f"n={group[f'{scoring}_n']:.0f}); {SCORING_LABELS[scoring]}; mean of the runs, prediction interval "
                "(the run as the unit)")
    found = mismatches(claim, "accuracy", accuracy_measured(group, scoring))
    row = judged(claim, "accuracy", found, verdict.mean_pct, verdict.interval, _dataset_label(group),
                 synthetic=bool(group["synthetic"]), quantity=quantity)
    why = row.why
    if verdict.interval is None and row.verdict == NOT_CHECKABLE and not group["synthetic"]:
        why = f"{verdict.rule} ({_dataset_label(group)})"
    row = replace(row, why=f"{why}; {verdict.rule}; {image_sampling_words(group, scoring, per_run)}",
                  unit=RUN_UNIT, interval_method=verdict.rule)
    return with_precisions(row, group["dtypes"], group["train_dtypes"], group["train_precisions"])


def _per_run(results: LoadedResults, group: dict, scoring: str) -> list[dict]:
    """The group's per-seed rows of one scoring (:attr:`LoadedResults.seeds`)."""
    seeds = results.seeds
    if seeds.empty:
        return []
    same = (seeds[GROUP_KEYS] == pd.Series({k: group[k] for k in GROUP_KEYS})).all(axis=1)
    return seeds[same & (seeds["scoring"] == scoring)].to_dict("records")


def with_precisions(row: AuditRow, dtype: Any, train_dtype: Any, train_precision: Any) -> AuditRow:
    """`row` carrying the dtype its value was measured in and the dtype (and its choice) its networks trained in."""
    def text(value: Any) -> str:
        return "" if value is None or (isinstance(value, float) and math.isnan(value)) else str(value)

    return replace(row, prov_dtype=text(dtype), prov_train_dtype=text(train_dtype),
                   prov_train_precision=text(train_precision))


def audit_accuracy(claim: Claim, results: LoadedResults) -> list[AuditRow]:
    """The claim against every group of its architecture (and kernels) on its dataset's format."""
    transfer = claim.dataset == "multi-cornell"
    rows = []
    for group in results.protocols.to_dict("records"):
        if group["transfer"] != transfer or group["eval_format"] != CLAIM_FORMATS[claim.dataset]:
            continue
        if not claim_matches(claim, spec_of(group)):
            continue
        for scoring in (("test_best", "test_last") if transfer else ("val_best", "test_best")):
            if not math.isnan(group[f"{scoring}_pooled_pct"]):
                rows.append(judge_accuracy(claim, group, scoring, _per_run(results, group, scoring)))
    if not rows:
        kernels = f" with kernels {'+'.join(map(str, claim.kernels))}" if claim.kernels else ""
        kind = "transfer to a multi-object dataset" if transfer else f"in-dataset runs on a {claim.dataset}-format dataset"
        rows.append(_not_run(claim, f"no {kind} of a {FAMILY_LABELS[claim.model]} model{kernels}"))
    return rows


# --------------------------------------------------------------------------- timing


def _timing_candidates(claim: Claim, results: LoadedResults) -> list[dict]:
    import json

    found = []
    for t in results.timing.to_dict("records"):
        if claim_matches(claim, ModelSpec.from_dict(json.loads(t["model_spec"]))):
            found.append(t)
    wanted = CLAIM_FORMATS.get(claim.dataset)
    same_format = [t for t in found if t["images_format"] == wanted]
    return same_format or found


def audit_timing(claim: Claim, results: LoadedResults) -> list[AuditRow]:
    """The claim against the matching timing(s): its own row (kernel or pipeline) and the re-implemented public loop."""
    rows = []
    keys = [TIMING_ROWS[claim.measures]] + ([REFERENCE_ROW] if claim.measures == "pipeline" else [])
    for t in _timing_candidates(claim, results):
        found = timing_mismatches(claim, t)
        data = (f"timing on {t['device']} ({t['device_name']}, {t['dtype']}, torch {t['torch']}), images "
                f"{t['dataset'] or 'bench-written'} ({t['images_source']}, {t['image_shape']}), weights {t['weights'][:19]}")
        for key, label in keys:
            if math.isnan(t[key]):
                continue  # a row the bench skipped
            row = judged(claim, "timing", found, float(t[key]), None, data, synthetic=bool(t["synthetic"]),
                         quantity=f"{claim.quantity}: {t['model']}, {label}")
            rows.append(with_precisions(row, t["dtype"], t["train_dtype"], t["train_precision"]))
    if not rows:
        rows.append(_not_run(claim, f"no timing of a {FAMILY_LABELS[claim.model]} model"))
    return rows


# --------------------------------------------------------------------------- simulation



def audit_simulation(claim: Claim, results: LoadedResults, claims_by_id: dict[str, Claim]) -> list[AuditRow]:
    """Rates per number of objects against the claim (its own `objects`, or those of its `refs` for a bound);
    a 'trials' count is a protocol setting, reported without a verdict."""
    sim = results.simulation
    if sim is None:
        return [_not_run(claim, "no simulation summary")]
    if claim.unit == "count":
        return [AuditRow(claim.id, f"{claim.quantity}: trials per case in this run", claim.claimed, float(sim["trials"].max()),
                         None, NOT_CHECKABLE, f"the number of trials is a protocol setting of the run (here "
                         f"{sorted(set(sim['trials']))}), not a result; the Wilson rows test it against the paper's intervals",
                         "simulation", synthetic=bool(sim["prov_synthetic"].any()))]
    objects = [claim.objects] if claim.objects else [claims_by_id[r].objects for r in claim.refs if claims_by_id[r].objects]
    rows = []
    for s in sim[sim["objects"].isin(objects)].to_dict("records"):
        quantity = (f"{claim.quantity}: {s['objects']} object(s), policy {s['policy']} ({s['policy_architecture']}), "
                    f"{s['successes']} of {s['attempts']} attempts in {s['trials']} trials; bootstrap over trials "
                    "(the trial as the unit)")
        data = f"simulation, policy trained on {s['prov_train_datasets'] or 'nothing'}"
        found = mismatches(claim, "simulation", simulation_measured(s))
        interval = (s["attempt_ci_lo_pct"], s["attempt_ci_hi_pct"])
        row = judged(claim, "simulation", found, s["success_rate_pct"], None if any(map(_missing, interval)) else interval,
                     data, synthetic=bool(s["prov_synthetic"]), quantity=quantity)
        beside = (f"beside it, Wilson 95% over the {s['attempts']} attempts [{s['ci95_lo_pct']:.1f}, "
                  f"{s['ci95_hi_pct']:.1f}]: {WILSON_ATTEMPTS_WORDS}")
        row = replace(row, why=f"{row.why}; {beside}", unit=TRIAL, interval_method=s["attempt_ci_method"])
        rows.append(with_precisions(row, "", s["prov_train_dtype"], s["prov_train_precision"]))
    if not rows:
        rows.append(_not_run(claim, f"no simulation with {objects} object(s)"))
    return rows


# --------------------------------------------------------------------------- paired tests on per-image results


def discordant(first: pd.DataFrame, second: pd.DataFrame) -> tuple[int, int, int]:
    """(b, c, n): images only `first` gets right, images only `second` gets right, images compared."""
    joined = first[["image_id", "correct"]].merge(second[["image_id", "correct"]], on="image_id", suffixes=("_a", "_b"))
    b = int((joined["correct_a"] & ~joined["correct_b"]).sum())
    c = int((~joined["correct_a"] & joined["correct_b"]).sum())
    return b, c, len(joined)


def _paired_groups(claim: Claim, results: LoadedResults, by_id: dict[str, Claim]) -> list[tuple[str, str, dict]]:
    """(model key of refs[0], model key of refs[1], a group row) per dataset and split where both were run; the
    group row's ``synthetic`` is true when either model's results are synthetic."""
    a, b = (by_id[r] for r in claim.refs)
    protocols = results.protocols
    in_format = protocols[~protocols["transfer"] & (protocols["eval_format"] == CLAIM_FORMATS[claim.dataset])]
    pairs = []
    for (dataset, split), group in in_format.groupby(["train_dataset", "split"], sort=True):
        firsts = [g for g in group.to_dict("records") if claim_matches(a, spec_of(g))]
        seconds = [g for g in group.to_dict("records") if claim_matches(b, spec_of(g))]
        for one in firsts:
            for other in seconds:
                found = _paired_mismatches(a, one) + _paired_mismatches(b, other)
                basis = tuple(dict.fromkeys(rests_on(a, "accuracy") + rests_on(b, "accuracy")))
                both = {key: "; ".join(sorted({str(v) for g in (one, other) for v in str(g[key]).split("; ") if v}))
                        for key in ("dtypes", "train_dtypes", "train_precisions")}
                pairs.append((one["model"], other["model"], {**one, **both, "mismatches": found, "rests_on": basis,
                                                             "synthetic": bool(one["synthetic"] or other["synthetic"])}))
    return pairs


def _paired_mismatches(claim: Claim, group: dict) -> list[Mismatch]:
    """The accuracy conditions on which a group differs from its claim, named by model (runs aside: the test is per
    image, whatever the number of runs)."""
    found = mismatches(claim, "accuracy", accuracy_measured(group, "val_best"))
    return [replace(m, words=f"{group['model']}: {m.words}") for m in found if m.condition != "runs"]


def audit_paired_results(claim: Claim, results: LoadedResults, by_id: dict[str, Claim]) -> list[AuditRow]:
    """Per part, the image-level comparison of the two models' best-on-val checkpoints (these runs on these images),
    the run-level comparison (the architectures, each whole run one unit), and beside them the descriptive exact McNemar table of each run pair: per fold and seed, and per seed over its disjoint
    val folds."""
    rows = []
    per_image = results.per_image
    for first, second, group in _paired_groups(claim, results, by_id):
        chosen = per_image[(per_image["train_dataset"] == group["train_dataset"]) & (per_image["split"] == group["split"])
                           & (per_image["eval_dataset"] == group["eval_dataset"]) & (per_image["checkpoint"] == "best")]
        for part, images in chosen.groupby("part", sort=True):
            one, other = images[images["model"] == first], images[images["model"] == second]
            if one.empty or other.empty:
                continue
            comparison = compare_images(one, other)
            rows.append(_image_level_row(claim, group, (first, second), str(part), comparison))
            rows.append(_run_level_row(claim, group, (first, second), str(part), comparison))
            rows += _run_pair_rows(claim, group, f"{first} vs {second}", str(part), one, other)
    if not rows:
        rows.append(_not_run(claim, "no per-image results of both models on the same images"))
    return rows


def _runs_words(comparison: ImageComparison, model: int, name: str) -> str:
    """Which runs make a model's per-image shares, in words."""
    runs = [run for run, m in zip(comparison.outcomes.runs, comparison.outcomes.model_of_run) if m == model]
    seeds, folds = sorted({seed for _, _, seed in runs}), sorted({fold for _, fold, _ in runs})
    return f"{name} over {len(runs)} run(s) (seeds {', '.join(map(str, seeds))}; folds {', '.join(map(str, folds))})"


def _image_level_row(claim: Claim, group: dict, models: tuple[str, str], part: str,
                     comparison: ImageComparison) -> PairedRow:
    """The image-level row: per-image shares over each model's runs, the sign-flip test, the bootstrap interval."""
    test, fit, detectable = comparison.test, comparison.fit, comparison.detectable
    first, second = models
    quantity = (f"{claim.quantity}: {first} vs {second}, {part} part, best-on-val checkpoints: each image's share of correct "
                f"scorings over each model's runs, paired sign-flip test on the {comparison.images} images")
    lo, hi = comparison.interval_pct
    numbers = (f"mean per-image difference {comparison.difference_pct:+.2f} percentage points, 95% interval "
               f"[{lo:+.2f}, {hi:+.2f}] ({comparison.interval_method}); {comparison.images} images, {test.nonzero} with "
               f"a nonzero difference; {test.describe()}: p = {test.p:.3g}; shares: {_runs_words(comparison, 0, first)}, "
               f"{_runs_words(comparison, 1, second)}; each image is one unit however many runs scored it, and no "
               f"seed is paired with a seed of the other model; the test holds the runs fixed: it compares these "
               f"runs on these images, and the architectures only where runs do not differ among themselves (the "
               f"rejection rate at no true difference below, simulated with the fitted between-run variance, says how "
               f"far it then overstates; the run-level row tests the architectures); {detectable.describe()}; "
               f"{fit.describe()}")
    fields = dict(test="paired sign-flip test on per-image share differences", n_units=comparison.images,
                  nonzero=test.nonzero, difference_pct=comparison.difference_pct, p_value=test.p,
                  p_mc_error=test.mc_error, image_variance=fit.image_variance,
                  run_variance=None if math.isnan(fit.run_variance) else fit.run_variance,
                  detectable_pct=None if math.isnan(detectable.difference_pct) else detectable.difference_pct,
                  unit=IMAGE, interval_method=comparison.interval_method, hypothesis=RUNS_POOLED)
    return _paired_audit_row(claim, group, quantity, comparison.difference_pct, (lo, hi), numbers,
                             f"these runs: {paired_finding(comparison.difference_pct, test.p)}", fields)


def _run_level_row(claim: Claim, group: dict, models: tuple[str, str], part: str,
                   comparison: ImageComparison) -> PairedRow:
    """The run-level row: each whole run's mean per-image share, whole runs reassigned between the two models."""
    level, first, second = comparison.run_level, *models
    runs = ", ".join(f"{name} {', '.join(f'{v:.2f}' for v in values)}"
                     for name, values in ((first, level.first_runs), (second, level.second_runs)))
    quantity = (f"{claim.quantity}: {first} vs {second}, {part} part, whole runs as units, best-on-val checkpoints: the "
                "architectures, each whole run (a seed, its folds together) one unit, run-label permutation test")
    if level.test is None:
        both = bool(level.first_runs) and bool(level.second_runs)
        difference = (sum(level.first_runs) / len(level.first_runs) - sum(level.second_runs) / len(level.second_runs)
                      if both else None)
        numbers = f"no run-level test: {level.why_none}; whole runs' mean per-image share, %: {runs or 'none'}"
        fields = dict(test="run-label permutation test (not run)", n_units=len(level.first_runs) + len(level.second_runs),
                      difference_pct=difference, unit=RUN_UNIT)
        return _paired_audit_row(claim, group, quantity, difference, None, numbers,
                                 "the architectures: not tested", fields)
    test = level.test
    numbers = (f"difference of the mean whole-run accuracies {test.difference:+.2f} percentage points (the image-level "
               f"difference: every run scores the same images); whole runs' mean per-image share, %: {runs}; "
               f"{test.describe()}: p = {test.p:.3g}")
    if test.smallest_p >= PAIRED_ALPHA:
        numbers += f"; with {test.runs[0]} and {test.runs[1]} runs no reassignment can reach p < {PAIRED_ALPHA:g}"
    fields = dict(test="run-label permutation test on whole-run accuracies", n_units=sum(test.runs),
                  difference_pct=test.difference, p_value=test.p, p_mc_error=test.mc_error, unit=RUN_UNIT,
                  interval_method="")
    return _paired_audit_row(claim, group, quantity, test.difference, None, numbers,
                             f"the architectures: {paired_finding(test.difference, test.p)}", fields)


def _run_pair_rows(claim: Claim, group: dict, pair: str, part: str, one: pd.DataFrame, other: pd.DataFrame) -> list[PairedRow]:
    """Descriptive rows, one per run pair (same fold, same seed index) and one per seed over its disjoint val folds:
    the exact McNemar table of that pair alone. No test pools them."""
    rows, pooled = [], {}
    runs = sorted(set(map(tuple, one[["fold", "seed"]].drop_duplicates().to_numpy())) &
                  set(map(tuple, other[["fold", "seed"]].drop_duplicates().to_numpy())))
    for fold, seed in runs:
        b, c, n = discordant(*(model[(model["fold"] == fold) & (model["seed"] == seed)] for model in (one, other)))
        rows.append(_mcnemar_row(claim, group, f"{pair}, seed {seed} alone (fold {fold}), {part} part", seed, b, c, n))
        if part == "val":
            total = pooled.setdefault(int(seed), [0, 0, 0, 0])
            total[:] = [total[0] + b, total[1] + c, total[2] + n, total[3] + 1]
    for seed, (b, c, n, folds) in sorted(pooled.items()):
        if folds > 1:
            rows.append(_mcnemar_row(claim, group, f"{pair}, seed {seed} alone, its {folds} val folds together "
                                     "(disjoint images)", seed, b, c, n))
    return rows


def _mcnemar_row(claim: Claim, group: dict, where: str, seed: int, b: int, c: int, n: int) -> PairedRow:
    p = exact_mcnemar_p(b, c)
    difference = 100.0 * (b - c) / n if n else math.nan
    quantity = f"{claim.quantity}: {where}, best-on-val checkpoints, exact McNemar on the same {n} images (descriptive)"
    numbers = (f"{b} images only the first model gets right, {c} only the second: exact McNemar p = {p:.3g}; one seed "
               "pair of the runs, described, not a test of the architectures (the run-level row tests them)")
    finding = f"seed {seed} alone: {paired_finding(b - c, p)} (descriptive)"
    fields = dict(test="exact McNemar, one run pair (descriptive)", n_units=n, nonzero=b + c, difference_pct=difference,
                  p_value=p, p_mc_error=0.0, unit=IMAGE, hypothesis=SCORED_ONCE)
    return _paired_audit_row(claim, group, quantity, difference, None, numbers, finding, fields)


def _paired_audit_row(claim: Claim, group: dict, quantity: str, reproduced: float, interval, numbers: str,
                      finding: str, fields: dict) -> PairedRow:
    """A paired row: "not comparable" naming the mismatches, else "not claimed" with what the test shows."""
    data = _dataset_label(group)
    found = group["mismatches"]
    precisions = (group["dtypes"], group["train_dtypes"], group["train_precisions"])
    if found:
        names = tuple(dict.fromkeys(m.condition for m in found))
        return with_precisions(PairedRow(claim.id, quantity, claim.claimed, reproduced, interval, NOT_COMPARABLE,
                                         f"{numbers}; not comparable: " + "; ".join(m.words for m in found), data,
                                         synthetic=bool(group["synthetic"]), mismatches=names, **fields), *precisions)
    why = (f"{numbers} ({finding}). The paper claims a higher accuracy, not a significant difference: no verdict (the "
           "accuracy rows judge each claimed accuracy)")
    return with_precisions(PairedRow(claim.id, quantity, claim.claimed, reproduced, interval, NOT_CLAIMED, why, data,
                                     synthetic=bool(group["synthetic"]), rests_on=group["rests_on"], finding=finding,
                                     **fields), *precisions)


# --------------------------------------------------------------------------- everything


def audit_data_backed(claims: Sequence[Claim], results: LoadedResults) -> list[AuditRow]:
    """Rows for every data-backed check of every claim (a 'not run in this preset' row where no data exist)."""
    by_id = {c.id: c for c in claims}
    rows: list[AuditRow] = []
    for claim in claims:
        if "accuracy" in claim.checks:
            rows += audit_accuracy(claim, results)
        if "timing" in claim.checks:
            rows += audit_timing(claim, results)
        if "simulation" in claim.checks:
            rows += audit_simulation(claim, results, by_id)
        if "paired" in claim.checks:
            rows += audit_paired_results(claim, results, by_id)
    return rows


def is_not_run(row: AuditRow) -> bool:
    """A placeholder row: the preset ran nothing this check could use."""
    return row.verdict == NOT_CHECKABLE and row.why.startswith(NOT_RUN)


def as_rehearsal(rows: Iterable[AuditRow]) -> list[AuditRow]:
    """Data-backed rows of a rehearsal: every row that measured something is not comparable, its reason saying
    rehearsal first (then any other difference), its data 'rehearsal (...)'; 'not run' rows keep their verdict."""
    out = []
    for row in rows:
        data = rehearsal_label(row.data) or REHEARSAL
        if is_not_run(row):
            out.append(replace(row, data=data))
            continue
        why = REHEARSAL_WORDS + (f"; {row.why}" if row.verdict == NOT_COMPARABLE and row.why else "") \
            + (f"; what the arithmetic on this rehearsal shows: {row.finding}" if row.finding else "")
        found = (REHEARSAL, *(m for m in row.mismatches if m != REHEARSAL))
        out.append(replace(row, verdict=NOT_COMPARABLE, why=why, data=data, mismatches=found, synthetic=True, finding=""))
    return out


def rows_of(rows: Iterable[AuditRow], prefix: str) -> list[AuditRow]:
    """The audit rows whose claim id starts with `prefix`."""
    return [r for r in rows if r.claim_id.startswith(prefix)]
