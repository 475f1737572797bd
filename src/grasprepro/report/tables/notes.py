"""The notes of the tables that state a finding, generated from the audit rows they summarise (and naming them), and
those that describe a setting, read from the results."""

from __future__ import annotations

from typing import Sequence

from grasprepro.paper.claims import Claim
from grasprepro.report.audit.data_backed import rows_of
from grasprepro.report.audit.rows import (
    ARCHITECTURE,
    BACK_SOLVED,
    CONSISTENT,
    INCONSISTENT,
    MEASURED,
    NOT_COMPARABLE,
    STATED_N,
    AuditRow,
)
from grasprepro.report.results import LoadedResults
from grasprepro.report.seeds import SPREAD_FLAG, SPREAD_RULE
from grasprepro.uncertainty import WILSON_ATTEMPTS_WORDS


def accuracy_note(results: LoadedResults) -> str:
    from grasprepro.evaluate.metric import MetricSettings

    metric = MetricSettings(**results.metric)
    return (f"Accuracy: rectangle metric ({metric.describe()}; exact polygon IoU), percent; mean ± std over trainings "
            "(folds x seeds), then the pooled Wilson 95% interval in brackets, which counts image sampling only (val "
            "folds added; repeated scores of the same test images averaged, never rounded). " + VERDICT_NOTE + " The paper's protocol reports the best-on-validation checkpoint scored on the "
            "fold that selected it; 'gap' = that minus the same checkpoint on the held-out test split (the selection "
            "bias). The centre baseline is one horizontal grasp at the crop's centre (the crop is centred on the "
            f"ground truth), its opening the median of the fold's training rectangles. {width_target_note(results)}")


VERDICT_NOTE = ("Verdict interval (columns verdict_lo, verdict_hi, verdict_rule; the run is the unit): a run is one "
                "seed of the whole protocol, its folds pooled; from the mean m and sd s (ddof = 1) of the r run "
                "accuracies, the prediction interval for another mean of r_p runs, m ± t(0.975, r - 1) * s * sqrt(1/r + 1/r_p), "
                "r_p from the runs condition of the claim about the row (claims.yaml; 1 where it states none, or "
                "without a claim); none from one run. The audit judges a claimed accuracy by it.")
SEED_NOTE = ("Across seeds (column 'across seeds'): each seed's accuracy is its folds pooled; mean and sd (ddof = 1) "
             "and range (min-max) of those per-seed accuracies, percent; the per-seed values and their Wilson 95% "
             f"intervals are in the table 'seeds'. Flag '{SPREAD_FLAG}': {SPREAD_RULE}.")


def seed_note(results: LoadedResults) -> str:
    """The across-seed definition, and which groups' spread exceeds the binomial interval (read from the results)."""
    flagged = results.seeds[results.seeds["seed_spread_exceeds"].astype(bool)] if not results.seeds.empty else results.seeds
    found = sorted({f"{r['model']} on {r['eval_dataset']} ({r['scoring']})" for r in flagged.to_dict("records")})
    return SEED_NOTE + (f" Flagged here: {'; '.join(found)}." if found else " No group is flagged here.")


WIDTH_TARGET_MEANINGS = {
    "public": "clip(length, 0, size/2) / (size/2), as GR-ConvNet's data code trains it",
    "scale150": "length / 150 (not the public code's: its post-processing's x150 then gives the opening in pixels)",
}


def width_target_note(results: LoadedResults) -> str:
    """Which width target the trained models used (``training.width_target``, from each run's checkpoint)."""
    used = sorted({str(w) for w in results.accuracy["width_target"] if isinstance(w, str) and w})
    if not used:
        return "Width target: no trained model in these results."
    return "Width target (training.width_target): " + "; ".join(
        f"{w} = {WIDTH_TARGET_MEANINGS.get(w, 'unknown setting')}" for w in used) + "."


def _verdict_summary(rows: Sequence[AuditRow]) -> str:
    counts = {v: sum(r.verdict == v for r in rows) for v in (CONSISTENT, INCONSISTENT, NOT_COMPARABLE)}
    return ", ".join(f"{n} {v}" for v, n in counts.items() if n) or "no verdict"


def params_note(audit: Sequence[AuditRow], table: str) -> str:
    """What the audit found about the parameter counts this table's claims print."""
    prefix = {"table2": "t2.", "table3": "t3.", "table4": "t4."}[table]
    rows = [r for r in rows_of(audit, prefix) if r.basis == ARCHITECTURE]
    found = "; ".join(f"{r.quantity}: {r.reproduced:,.0f} vs the printed {r.claimed:,.0f}, {r.verdict}" for r in rows)
    return ("Parameters: of the architecture at full width, as the paper counts them ('trained': the models this preset "
            f"trained). Audit ({', '.join(sorted({r.claim_id for r in rows}))}): {found}." if rows else
            "Parameters: of the architecture at full width, as the paper counts them.")


def timing_note(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow], table: str) -> str:
    """The devices timed on, and what the audit found about this table's timing claims."""
    devices = sorted(set(results.timing["device_name"] + " (" + results.timing["device"] + ")")) if not results.timing.empty else []
    timing_ids = {c.id for c in claims if "timing" in c.checks and c.bound is None and c.table == table}
    timing_rows = [r for r in audit if r.claim_id in timing_ids and r.basis == MEASURED]
    measured = f"measured on {', '.join(devices)}" if devices else "no timing in this preset"
    return (f"Time per image, median over repeats, {measured}, of the best-on-validation checkpoint on its dataset's own "
            "images: forward = the network alone (kernel time); pipeline = files to rectangles; re-implemented public loop = "
            f"a re-implementation of the public evaluation loop, timed the way that loop times itself. Audit of this table's timing claims "
            f"({', '.join(sorted(timing_ids)) or 'none'}): {_verdict_summary(timing_rows)}.")


SIMULATION_RATE_NOTE = (
    "Success rate = successful attempts over all attempts. Its interval counts trials: a bootstrap over trials (whole "
    "trials resampled with all their attempts; columns attempt_ci_lo, attempt_ci_hi, attempt_ci_method, percent), "
    "because the attempts of one trial are sequential on one scene, a failed attempt leaves the scene as it was and "
    "five successive failures end the trial. The Wilson 95% interval over attempts stands beside it (ci95_lo_pct, "
    f"ci95_hi_pct): it {WILSON_ATTEMPTS_WORDS}. The share of trials cleared has its Wilson interval over trials.")


def simulation_note(audit: Sequence[AuditRow]) -> str:
    """What the audit found about Table 5's intervals (the Wilson rows at the stated n and back-solved)."""
    stated = [r for r in rows_of(audit, "t5.sim.") if r.hypothesis == STATED_N]
    solved = [r for r in rows_of(audit, "t5.sim.") if r.hypothesis == BACK_SOLVED]
    if not stated:
        return SIMULATION_RATE_NOTE
    ok = sum(r.verdict == CONSISTENT for r in stated)
    return (f"{SIMULATION_RATE_NOTE} Audit of the paper's Table 5 (the paper's per-attempt Wilson intervals assume "
            f"independent attempts): {ok} of its {len(stated)} printed intervals are consistent with its stated number of trials "
            f"({', '.join(r.claim_id for r in stated)}); back-solved, {sum(r.verdict == CONSISTENT for r in solved)} of "
            f"{len(solved)} fit some number of attempts (see the audit's 'why' for each).")
