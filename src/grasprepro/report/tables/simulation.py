"""Table 5 and its paired comparison: the grasp trials of each policy and number of objects, beside the claimed success
rates."""

from __future__ import annotations

import math
from typing import Sequence

from grasprepro.layout import RUN
from grasprepro.paper.claims import Claim
from grasprepro.report.audit.rows import NOT_COMPARABLE, AuditRow
from grasprepro.report.results import LoadedResults
from grasprepro.report.tables.format import data_label, fmt_count, fmt_interval, fmt_number, fmt_p, is_missing
from grasprepro.report.tables.notes import simulation_note
from grasprepro.report.tables.table import Column, PaperTable, claim_ids, not_run_row, rows_frame, status_or


def _simulation_claims(claims: Sequence[Claim], objects: int) -> list[Claim]:
    return [c for c in claims if "simulation" in c.checks and c.objects == objects and c.interval is not None]


def table5(results: LoadedResults, claims: Sequence[Claim], audit: Sequence[AuditRow]) -> PaperTable:
    """PyBullet grasp trials per policy and number of objects, Wilson intervals beside the paper's."""
    rows = []
    if results.simulation is None:
        rows.append(not_run_row(objects=math.nan))
    else:
        for s in results.simulation.to_dict("records"):
            matched = _simulation_claims(claims, int(s["objects"]))
            claim = matched[0] if matched else None
            rows.append({
                "data": data_label(s["prov_synthetic"], s["prov_train_datasets"]), "status": RUN, "objects": s["objects"], "policy": s["policy"],
                "policy_architecture": s["policy_architecture"], "network": s["policy_architecture"],
                "policy_scale": s["policy_scale"],
                "trained_on": s["prov_train_datasets"], "weights": s["prov_weights"],
                "train_dtypes": s["prov_train_dtype"], "train_precisions": s["prov_train_precision"],
                "device": f"{s['prov_device_name']} ({s['prov_device']})", "torch": s["prov_torch"],
                "commit": s["prov_commit"], "trials": s["trials"],
                "attempts": s["attempts"], "successes": s["successes"], "trial_successes": s["trial_successes"],
                "trial_success_rate_pct": 100.0 * s["trial_success_rate"], "success_rate_pct": s["success_rate_pct"],
                "attempt_ci_lo": s["attempt_ci_lo_pct"], "attempt_ci_hi": s["attempt_ci_hi_pct"],
                "attempt_ci_method": s["attempt_ci_method"],
                "ci95_lo_pct": s["ci95_lo_pct"], "ci95_hi_pct": s["ci95_hi_pct"], "ci95_method": s["ci_method"],
                **{c: s[c] for c in ("slippage", "occlusion", "recognition")},
                "claimed_trials": claim.trials if claim else math.nan,
                "claimed_rate_pct": claim.claimed if claim and claim.claimed is not None else math.nan,
                "claimed_ci95_lo_pct": claim.interval[0] if claim else math.nan,
                "claimed_ci95_hi_pct": claim.interval[1] if claim else math.nan,
                "claim_ids": claim_ids(matched),
            })
    columns = [
        Column("data", lambda r: r["data"]),
        Column("objects", status_or(lambda r: fmt_count(r["objects"]))),
        Column("policy", lambda r: r.get("policy", "")),
        Column("trained on", lambda r: "" if is_missing(r.get("trained_on")) else str(r.get("trained_on") or "")),
        Column("trials", lambda r: fmt_count(r.get("trials"))),
        Column("attempts", lambda r: fmt_count(r.get("attempts"))),
        Column("successes", lambda r: fmt_count(r.get("successes"))),
        Column("success, % [bootstrap over trials]", lambda r: f"{fmt_number(r.get('success_rate_pct'))} "
               f"{fmt_interval(r.get('attempt_ci_lo'), r.get('attempt_ci_hi'))}".strip(), reproduced=True),
        Column("Wilson 95% over attempts (assumes independent attempts)",
               lambda r: fmt_interval(r.get("ci95_lo_pct"), r.get("ci95_hi_pct")), reproduced=True),
        Column("slippage", lambda r: fmt_count(r.get("slippage"))),
        Column("occlusion", lambda r: fmt_count(r.get("occlusion"))),
        Column("recognition", lambda r: fmt_count(r.get("recognition"))),
        Column("claimed trials", lambda r: fmt_count(r.get("claimed_trials"))),
        Column("claimed, % [95%]", lambda r: f"{fmt_number(r.get('claimed_rate_pct'))} "
               f"{fmt_interval(r.get('claimed_ci95_lo_pct'), r.get('claimed_ci95_hi_pct'))}".strip()),
    ]
    return PaperTable("table5", "Table 5: simulated grasping (PyBullet) per policy and number of objects.", rows_frame(rows),
                      tuple(columns), (simulation_note(audit),))


def _comparison_claims(claims: Sequence[Claim]) -> list[Claim]:
    """Simulation claims about GR-CNN (a GR-AttNet-beats-GR-CNN claim would name it); claims.yaml holds none today."""
    return [c for c in claims if "simulation" in c.checks and c.model == "grcnn"]


def table5_paired(results: LoadedResults, claims: Sequence[Claim]) -> PaperTable:
    """Every two CNN policies on the same scenes per number of objects: McNemar on tables cleared (the trial as the
    unit), the sign-flip test on per-scene success shares (the scene as the unit)."""
    from grasprepro.report.comparability import SIMULATOR_WORDS

    linked = _comparison_claims(claims)
    verdict = f"{NOT_COMPARABLE}: {SIMULATOR_WORDS}" if linked else ""
    paired = results.simulation_paired
    if paired is None:
        rows = [not_run_row(n_objects=math.nan)]
    else:
        rows = [{**r, "data": data_label(r["prov_synthetic"]) if r["status"] == RUN else "",
                 "claim_ids": claim_ids(linked), "verdict": verdict} for r in paired.to_dict("records")]

    def scene_cell(r: dict) -> str:
        if r["status"] != RUN or is_missing(r.get("scene_difference_pct")):
            return ""
        return (f"{r['scene_difference_pct']:+.1f} {fmt_interval(r.get('scene_ci95_lo'), r.get('scene_ci95_hi'))}, "
                f"p = {fmt_p(r.get('scene_p'))} ({fmt_count(r.get('scenes'))} scenes)")

    columns = [
        Column("data", lambda r: r["data"]),
        Column("objects", status_or(lambda r: r["status"] if r["status"] != RUN else fmt_count(r["n_objects"]))),
        Column("policy A", lambda r: r.get("policy_a", "") if r["status"] == RUN else ""),
        Column("policy B", lambda r: r.get("policy_b", "") if r["status"] == RUN else ""),
        Column("trials", lambda r: fmt_count(r.get("trials"))),
        Column("both cleared", lambda r: fmt_count(r.get("both_cleared"))),
        Column("only A", lambda r: fmt_count(r.get("only_a")), reproduced=True),
        Column("only B", lambda r: fmt_count(r.get("only_b")), reproduced=True),
        Column("neither", lambda r: fmt_count(r.get("neither"))),
        Column("McNemar p", lambda r: fmt_p(r.get("mcnemar_p")), reproduced=True),
        Column("attempts A / B", lambda r: f"{fmt_count(r['attempts_a'])} / {fmt_count(r['attempts_b'])}"
               if r["status"] == RUN else ""),
        Column("successes A / B", lambda r: f"{fmt_count(r['successes_a'])} / {fmt_count(r['successes_b'])}"
               if r["status"] == RUN else ""),
        Column("per-scene share, A - B, pp [95%], sign-flip p", scene_cell, reproduced=True),
    ]
    claim_words = (f"Linked claims ({claim_ids(linked)}): {verdict}." if linked else
                   "The paper states no simulated comparison of GR-AttNet with GR-CNN (claims.yaml has no simulation "
                   "claim about GR-CNN), so no row carries a verdict.")
    return PaperTable("table5_paired", "Table 5, paired: two CNN policies on the same simulated scenes.", rows_frame(rows),
                      tuple(columns), (f"{SIMULATION_PAIRED_NOTE} {claim_words}",))


SIMULATION_PAIRED_NOTE = (
    "Paired by scene: trial i of every policy starts from the same objects in the same poses (the scene depends only on "
    "the seed, the number of objects and the trial index). Tables cleared, the trial as the unit: 'cleared' = the "
    "table was cleared before five successive failures; exact McNemar test (scipy's binomial test of 'only A' against "
    "'only B' at 1/2). Per-scene success share, the scene as the unit: each scene's successful attempts over its "
    "attempts, A's minus B's (percentage points); their mean with a bootstrap interval over scenes (scene_ci95_lo, "
    "scene_ci95_hi, scene_interval_method) and the paired sign-flip test of the per-scene differences (scene_p, "
    "scene_test; a scene where a policy made no attempt is skipped and counted). No test counts attempts as units: the "
    "attempts of one trial are sequential on one scene, a failed attempt leaves the scene as it was, and the stop "
    "after five successive failures ties the number of attempts to their outcomes.")
