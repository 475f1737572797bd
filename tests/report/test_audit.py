"""The audit: Wilson arithmetic, back-solving, parameter counts, the paired test, verdict rules,
the data-backed checks (decided from provenance fields), output files and the CLI."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import resultfiles as rf

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.metrics import exact_mcnemar_p, wilson_interval
from grasprepro.paper.claims import RELEASED_CHECKS, Claim, ImageCount, load_claims
from grasprepro.report.audit.data_backed import (
    NOT_RUN,
    audit_accuracy,
    audit_data_backed,
    audit_paired_results,
    audit_simulation,
    audit_timing,
    check_value,
    judge_accuracy,
)
from grasprepro.report.audit.data_free import (
    audit_data_free,
    audit_paired,
    audit_params,
    counts_printed_as,
    largest_other_way,
    param_counter_from_models,
)
from grasprepro.report.audit.report import merge_audit_rows, write_audit
from grasprepro.report.audit.rows import (
    CONSISTENT,
    INCONSISTENT,
    NOT_CHECKABLE,
    NOT_CLAIMED,
    NOT_COMPARABLE,
    SYNTHETIC_WHY,
    AuditRow,
)
from grasprepro.report.audit.wilson import backsolve_wilson, closest_wilson, wilson_halfwidth_pct
from grasprepro.report.comparability import timing_mismatches
from grasprepro.report.results import discover_inputs, load_results, load_simulation, load_timing
from grasprepro.simulation.summary import ATTEMPT_CI_METHOD

ROOT = Path(__file__).resolve().parents[2]
CLAIMS = ROOT / "paper_tables" / "claims.yaml"
from resultfiles import known_counter, wilson_pct  # noqa: E402


def rounded_wilson(k: int, n: int, decimals: int = 1) -> tuple[float, float, float]:
    lo, hi = wilson_pct(k, n)
    return round(100 * k / n, decimals), round(lo, decimals), round(hi, decimals)


def binomial_two_sided(b: int, c: int) -> float:
    """Exact McNemar by hand: 2 x the tail of Binomial(b + c, 1/2) beyond the larger count (capped at 1)."""
    n, k = b + c, max(b, c)
    return min(1.0, 2 * sum(math.comb(n, i) for i in range(k, n + 1)) / 2**n) if n else 1.0


CLAIMS_BY_ID = {c.id: c for c in load_claims(CLAIMS)}


def make_claim(**fields) -> Claim:
    """An accuracy claim with the conditions of claims.yaml's t3.grattnet.cornell.acc (following the given fields)."""
    base = dict(id="test.claim", table="Table 9", quantity="accuracy", model="grattnet", dataset="cornell",
                claimed=98.1, unit="percent", source="-", checks=("accuracy",), resolution=0.1, kernels=())
    return rf.with_claim_fields(CLAIMS_BY_ID["t3.grattnet.cornell.acc"], **(base | fields))


def timing_claim(**fields) -> Claim:
    """A timing claim with the conditions of claims.yaml's t3.grattnet.cornell.time."""
    base = dict(id="t.time", table="Table 3", quantity="inference time", source="-")
    return rf.with_claim_fields(CLAIMS_BY_ID["t3.grattnet.cornell.time"], **(base | fields))


@pytest.fixture(scope="module")
def claims() -> list[Claim]:
    return load_claims(CLAIMS)


@pytest.fixture(scope="module")
def by_id(claims) -> dict[str, Claim]:
    return {c.id: c for c in claims}


@pytest.fixture(scope="module")
def rows(claims) -> list[AuditRow]:
    return audit_data_free(claims, known_counter)


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    return load_results(discover_inputs(rf.write_preset(tmp_path_factory.mktemp("real"))))


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    return load_results(discover_inputs(rf.write_preset(tmp_path_factory.mktemp("syn"), synthetic=True)))


def rows_of(rows: list[AuditRow], claim_id: str) -> list[AuditRow]:
    return [r for r in rows if r.claim_id == claim_id]


# --------------------------------------------------------------------------- Wilson


@pytest.mark.parametrize("k, n", [(0, 10), (1, 1), (40, 50), (39, 50), (150, 200), (670, 1566), (50, 50)])
def test_wilson_interval_is_the_score_formula(k, n):
    assert 100 * np.array(wilson_interval(k, n)) == pytest.approx(wilson_pct(k, n), abs=1e-9)


def test_halfwidth_by_hand():
    # k=159 of n=200: z / (n + z²) * sqrt(k (n - k) / n + z²/4) = 0.0556976...
    assert wilson_halfwidth_pct(159, 200) == pytest.approx(5.56976, abs=1e-4)


@pytest.mark.parametrize("k, n", [(40, 50), (150, 200)])
def test_backsolve_recovers_known_pairs(k, n):
    rate, lo, hi = rounded_wilson(k, n)
    assert backsolve_wilson(rate, lo, hi, decimals=1)[0] == (n, k)


def test_backsolve_recovers_random_pairs():
    rng = np.random.default_rng(20250101)
    for _ in range(12):
        n = int(rng.integers(5, 1500))
        k = int(rng.integers(0, n + 1))
        rate, lo, hi = rounded_wilson(k, n)
        everything = backsolve_wilson(rate, lo, hi, decimals=1, n_max=n, n_values=None)
        assert (n, k) in everything
        smallest = backsolve_wilson(rate, lo, hi, decimals=1, n_max=n)
        assert smallest and smallest[0][0] <= n
        for n_i, k_i in smallest + everything:
            lo_i, hi_i = wilson_pct(k_i, n_i)
            assert abs(100 * k_i / n_i - rate) <= 0.05 + 1e-9
            assert abs(lo_i - lo) <= 0.05 + 1e-7 and abs(hi_i - hi) <= 0.05 + 1e-7


def test_backsolve_without_rate_recovers_the_pair():
    _, lo, hi = rounded_wilson(409, 607)
    assert (607, 409) in backsolve_wilson(None, lo, hi, decimals=1, n_max=607, n_values=None)


def test_backsolve_agrees_with_brute_force_on_small_n():
    rng = np.random.default_rng(7)
    for _ in range(5):
        n0 = int(rng.integers(5, 40))
        k0 = int(rng.integers(0, n0 + 1))
        rate, lo, hi = rounded_wilson(k0, n0, decimals=0)
        brute = [
            (n, k) for n in range(1, 61) for k in range(n + 1)
            if abs(100 * k / n - rate) <= 0.5 + 1e-9
            and abs(wilson_pct(k, n)[0] - lo) <= 0.5 + 1e-9 and abs(wilson_pct(k, n)[1] - hi) <= 0.5 + 1e-9
        ]
        assert backsolve_wilson(rate, lo, hi, decimals=0, n_max=60, n_values=None) == brute


def test_backsolve_respects_k_max_and_n_values():
    rate, lo, hi = rounded_wilson(150, 200)
    assert backsolve_wilson(rate, lo, hi, k_max=149, n_max=400) == []
    first_two = backsolve_wilson(None, *rounded_wilson(409, 607)[1:], n_values=2)
    assert len({n for n, _ in first_two}) == 2


def test_closest_wilson_at_fixed_n():
    fit = closest_wilson(79.7, 68.1, 87.8, [50])
    assert (fit.n, fit.k) == (50, 40) and not fit.rate_matches
    exact = closest_wilson(*rounded_wilson(40, 50), [50])
    assert (exact.n, exact.k, exact.rate_matches) == (50, 40, True) and exact.deviation < 0.05


# --------------------------------------------------------------------------- parameter counts


def test_wrong_parameter_claim_is_inconsistent():
    claim = make_claim(id="fake.params", claimed=1_200_000, unit="params", resolution=100_000,
                       kernels=(3, 7), variants=("paper", "released"), checks=("params",))
    rows = audit_params(claim, known_counter)
    assert [r.verdict for r in rows] == [INCONSISTENT, INCONSISTENT]
    assert [r.reproduced for r in rows] == [2_864_516, 2_273_156]
    assert all(r.data == "architecture" for r in rows)
    assert "GR-AttNet" in rows[0].quantity and "5 residual blocks" in rows[0].quantity


def test_parameter_rounding_rule_decides_the_verdict(by_id):
    claim = by_id["t3.grattnet.params"]
    nearest = {r.quantity.split("variant ")[1][:10]: r for r in audit_params(claim, known_counter, "nearest")}
    truncate = {r.quantity.split("variant ")[1][:10]: r for r in audit_params(claim, known_counter, "truncate")}
    assert nearest["'paper' (5"].verdict == INCONSISTENT  # 2.86M rounds to 2.9M
    assert truncate["'paper' (5"].verdict == CONSISTENT  # ... and truncates to 2.8M
    assert nearest["'released'"].verdict == INCONSISTENT and truncate["'released'"].verdict == INCONSISTENT
    why = nearest["'paper' (5"].why
    assert "rounded to 0.1M it is 2.9M" in why and "truncated 2.8M" in why and "Rule 'nearest'" in why
    with pytest.raises(GraspReproError, match="rounding rule"):
        audit_params(claim, known_counter, "banker")


def test_data_free_parameter_rows(rows):
    verdicts = {(r.claim_id, r.reproduced): r.verdict for r in rows if r.data == "architecture"}
    assert verdicts == {
        ("t2.grattnet.k3-7.params", 2_864_516): INCONSISTENT,
        ("t2.grattnet.k3-7.params", 2_273_156): INCONSISTENT,
        ("t2.grattnet.k5-7.params", 3_126_660): CONSISTENT,
        ("t2.grattnet.k5-7.params", 2_535_300): INCONSISTENT,
        ("t3.grattnet.params", 2_864_516): INCONSISTENT,
        ("t3.grattnet.params", 2_273_156): INCONSISTENT,
        ("t3.grcnn.params", 1_900_900): CONSISTENT,
    }


def test_param_counter_from_models_counts_the_architectures():
    count = param_counter_from_models()
    assert count("grcnn", (), "paper") == 1_900_900
    assert count("grattnet", (3, 7), "released") == 2_273_156
    assert count("ggcnn", (), "paper") == 62_420


# --------------------------------------------------------------------------- Table 5 and bounds


def test_every_claim_has_a_row_with_a_valid_verdict(claims, rows):
    assert {c.id for c in claims} == {r.claim_id for r in rows}
    assert all(r.verdict in (CONSISTENT, INCONSISTENT, NOT_CHECKABLE, NOT_CLAIMED) for r in rows)  # nothing measured
    assert [r.verdict for r in rows_of(rows, "t3.grattnet.cornell.acc")] == [NOT_CHECKABLE]
    assert "needs data for check(s) accuracy" in rows_of(rows, "t3.grattnet.cornell.acc")[0].why


def test_table5_single_object_fits_no_n(rows):
    stated, solved = rows_of(rows, "t5.sim.1obj.success")
    assert stated.verdict == INCONSISTENT and "no k out of 50 gives 79.7%" in stated.why
    assert stated.interval == pytest.approx(wilson_pct(40, 50))
    assert solved.verdict == INCONSISTENT and "no n <= 5,000" in solved.why
    assert backsolve_wilson(79.7, 68.1, 87.8, n_max=5000) == []


def test_table5_backsolved_attempts(rows):
    _, five = rows_of(rows, "t5.sim.5obj.success")
    assert "k=256 of n=330" in five.why and five.verdict == INCONSISTENT  # 256 successes > 250 objects
    _, ten = rows_of(rows, "t5.sim.10obj.success")
    assert ten.verdict == CONSISTENT and "k=409 of n=607" in ten.why
    _, fifteen = rows_of(rows, "t5.sim.15obj.success")
    assert fifteen.verdict == CONSISTENT and "k=670 of n=1566" in fifteen.why
    for claim_id in ("t5.sim.5obj.success", "t5.sim.10obj.success", "t5.sim.15obj.success"):
        assert rows_of(rows, claim_id)[0].verdict == INCONSISTENT  # no k of 50 gives such a narrow interval


def test_halfwidth_statement_fits_only_n50_single_object(rows):
    half = rows_of(rows, "t5.sim.halfwidth_4x")
    assert len(half) == 8
    consistent = [r for r in half if r.verdict == CONSISTENT]
    assert len(consistent) == 1
    assert "stated n=50" in consistent[0].quantity and "t5.sim.1obj.success" in consistent[0].quantity
    assert consistent[0].reproduced == pytest.approx(5.56976, abs=1e-4)  # 159 of 200 (79.7% of 4 x 50)


def test_bounds_against_the_papers_own_numbers(rows):
    over50 = rows_of(rows, "abstract.sim.success_over_50")
    assert [r.verdict for r in over50] == [CONSISTENT, CONSISTENT, CONSISTENT, INCONSISTENT]
    assert [r.verdict for r in rows_of(rows, "conclusion.sim.severe_occlusion_50")] == [INCONSISTENT]
    assert [r.verdict for r in rows_of(rows, "t4.latency_bound")] == [CONSISTENT, CONSISTENT]


# --------------------------------------------------------------------------- paired: distinguishable at the paper's n?


@pytest.mark.parametrize("b, c, p", [
    (3, 0, 0.25),  # 2 * (1/2)^3
    (5, 1, 0.21875),  # 2 * (1 + 6) / 64
    (1, 5, 0.21875),
    (2, 1, 1.0),  # 2 * (3 + 1) / 8, capped
    (10, 0, 2 / 1024),
    (0, 0, 1.0),
    (21, 0, 2 * 0.5**21),
])
def test_exact_mcnemar_p_by_hand(b, c, p):
    assert exact_mcnemar_p(b, c) == pytest.approx(p, rel=1e-12)


def test_counts_printed_as():
    assert counts_printed_as(98.1, 885, 1) == [868]  # 867.7 .. 868.6
    assert counts_printed_as(97.7, 885, 1) == [865]  # 864.2 .. 865.1
    assert counts_printed_as(94.9, 5400, 1) == list(range(5122, 5128))  # 5121.9 .. 5127.3
    assert counts_printed_as(94.6, 5400, 1) == list(range(5106, 5112))  # 5105.7 .. 5111.1
    assert counts_printed_as(50.0, 3, 1) == []


def test_largest_other_way():
    assert largest_other_way(0) is None and largest_other_way(5) is None  # p(5, 0) = 1/16 >= 0.05
    assert largest_other_way(6) == 0  # p(6, 0) = 1/32; p(7, 1) = 18/256 = 0.070
    assert largest_other_way(8) == 2  # p(10, 2) = 158/4096 = 0.039; p(11, 3) = 940/16384 = 0.057
    by_hand = next(c for c in range(200) if binomial_two_sided(21 + c + 1, c + 1) >= 0.05)
    assert largest_other_way(21) == by_hand == 41


def test_paired_cornell_under_both_counts_and_both_readings(rows, by_id):
    """1,035 (stated) and 885 (derived), each scored once and five runs pooled; never a verdict on the paper."""
    found = audit_paired(by_id["t3.grattnet_vs_grcnn.cornell.paired"], by_id)
    assert [(r.hypothesis, r.reproduced) for r in found] == [
        ("scored_once", 4), ("runs_pooled", 25), ("scored_once", 3), ("runs_pooled", 21)]
    assert {r.verdict for r in found} == {NOT_CLAIMED} and {r.data for r in found} == {"arithmetic"}
    finding = "cannot be significant if each image is scored once; can be if 5 runs are pooled"
    assert {r.finding for r in found} == {finding} and {r.verdict_text for r in found} == {finding}
    stated_once, stated_pooled, derived_once, derived_pooled = found
    assert "n = 1,035 images (stated" in stated_once.quantity and "1,035 RGB-D images" in stated_once.why
    assert "1015..1015 and 1011..1011 correct" in stated_once.why and "p = 0.125 (not below 0.05)" in stated_once.why
    assert "885 images (derived" in derived_once.quantity and "public code" in derived_once.why
    assert derived_once.interval == (3, 3) and "868..868 and 865..865" in derived_once.why
    assert "p = 0.25 (not below 0.05)" in derived_once.why and "at most c =" not in derived_once.why
    assert "5 runs x 885 images = 4,425 scorings pooled" in derived_pooled.why
    assert f"p = {exact_mcnemar_p(21, 0):.3g} (below 0.05)" in derived_pooled.why
    assert "not independent" not in derived_pooled.why and "which they are not" in derived_pooled.why
    assert "no verdict" in stated_once.why
    assert rows_of(rows, "t3.grattnet_vs_grcnn.cornell.paired") == found


def test_paired_jacquard_reads_both_ways(by_id):
    """The presets' Jacquard validation part: the last 10% of 53,500 sorted files, 5,350 images."""
    once, pooled = audit_paired(by_id["t4.grattnet_vs_grcnn.jacquard.paired"], by_id)
    # 94.9% of 5,350 prints for 5,075..5,079 (5,074.5 .. 5,079.8), 94.6% for 5,059..5,063 (5,058.4 .. 5,063.8)
    assert once.verdict == NOT_CLAIMED and once.reproduced == 20 and once.interval == (12, 20)
    assert "5075..5079 and 5059..5063" in once.why and "difference of 12..20" in once.why
    assert f"p = {2 * 0.5 ** 20:.3g} (below 0.05)" in once.why
    assert "GR-CNN is right on at most c = 37 images GR-AttNet gets wrong" in once.why
    assert "(assumed" in once.why  # the sample size's basis is stated
    assert once.finding == "can be significant if each image is scored once; can be if 5 runs are pooled"
    assert pooled.hypothesis == "runs_pooled" and "26,750 scorings" in pooled.why
    # the paired-tests table's numbers: the best case's difference in percentage points and its p
    assert (once.n_units, once.nonzero, once.p_value) == (5350, 20, 2 * 0.5 ** 20)
    assert once.difference_pct == pytest.approx(100 * 20 / 5350) and once.unit == ""  # arithmetic counts no unit


def test_paired_with_a_rate_no_count_can_print(by_id):
    a = make_claim(id="a.acc", claimed=50.0)
    b = make_claim(id="b.acc", claimed=33.3, model="grcnn")
    claim = replace(make_claim(id="x.paired", claimed=16.7, checks=("paired",), refs=("a.acc", "b.acc"),
                               images=(ImageCount(4, "assumed", "a guess"),)),
                    conditions=by_id["t3.grattnet_vs_grcnn.cornell.paired"].conditions)
    once, pooled = audit_paired(claim, {"a.acc": a, "b.acc": b, "x.paired": claim})
    assert once.verdict == NOT_CLAIMED and "no count k of 4 prints as 33.3%" in once.why
    assert once.finding.startswith("cannot be significant if each image is scored once")
    assert pooled.reproduced is None and "of 20 prints" in pooled.why  # 5 runs x 4 images


def test_a_not_claimed_row_states_its_finding():
    with pytest.raises(ValueError, match="finding"):
        AuditRow("a", "q", 1.0, 1.0, None, NOT_CLAIMED, "why", "arithmetic")
    with pytest.raises(ValueError, match="finding"):
        AuditRow("a", "q", 1.0, 1.0, None, CONSISTENT, "why", "arithmetic", finding="can be")


# --------------------------------------------------------------------------- check_value: the rules


def test_synthetic_is_decided_by_the_field_not_by_the_text():
    claim = make_claim()
    row = check_value(claim, 98.1, (97.0, 99.0), "cornell (download, 885 images)", synthetic=True)
    assert row.verdict == NOT_CHECKABLE and row.why == SYNTHETIC_WHY and row.synthetic
    named = check_value(claim, 98.1, (97.0, 99.0), "synthetic-looking name", synthetic=False)
    assert named.verdict == CONSISTENT and not named.synthetic


def test_missing_reproduced_value_is_not_checkable():
    row = check_value(make_claim(), None, None, "cornell", synthetic=False)
    assert row.verdict == NOT_CHECKABLE and "no reproduced value" in row.why
    assert check_value(make_claim(), math.nan, None, "cornell", synthetic=False).verdict == NOT_CHECKABLE


def test_accuracy_rule():
    claim = make_claim()
    assert check_value(claim, 97.5, (96.9, 98.4), "cornell", synthetic=False).verdict == CONSISTENT
    assert check_value(claim, 92.7, (90.0, 95.0), "cornell", synthetic=False).verdict == INCONSISTENT
    assert check_value(claim, 98.0, None, "cornell", synthetic=False).verdict == NOT_CHECKABLE


def test_interval_only_and_bound_claims():
    interval_only = make_claim(claimed=None, interval=(72.8, 81.7), checks=("simulation",))
    assert check_value(interval_only, 70.0, (65.0, 75.0), "simulation", synthetic=False).verdict == CONSISTENT
    assert check_value(interval_only, 60.0, (55.0, 65.0), "simulation", synthetic=False).verdict == INCONSISTENT
    lower = make_claim(claimed=50.0, bound="lower", refs=("x",), checks=("bound", "simulation"))
    assert check_value(lower, 60.0, (55.0, 65.0), "simulation", synthetic=False).verdict == CONSISTENT
    assert check_value(lower, 42.0, (38.0, 46.0), "simulation", synthetic=False).verdict == INCONSISTENT
    assert check_value(lower, 50.0, (45.0, 55.0), "simulation", synthetic=False).verdict == NOT_CHECKABLE


def test_timing_rule():
    claim = timing_claim()
    assert check_value(claim, 160.0, None, "cornell", synthetic=False).verdict == CONSISTENT  # 8.1%
    assert check_value(claim, 170.0, None, "cornell", synthetic=False).verdict == INCONSISTENT  # 14.9%
    assert check_value(claim, 170.0, None, "cornell", synthetic=False, rel_tolerance=0.2).verdict == CONSISTENT
    bound = timing_claim(claimed=200.0, bound="upper", refs=("x",), checks=("bound", "timing"), tolerance=None)
    assert check_value(bound, 136.0, None, "cornell", synthetic=False).verdict == CONSISTENT
    assert check_value(bound, 236.0, None, "cornell", synthetic=False).verdict == INCONSISTENT


def test_check_must_be_named_when_ambiguous():
    claim = make_claim(checks=("accuracy", "simulation"))
    with pytest.raises(GraspReproError, match="name the check"):
        check_value(claim, 98.0, (97.0, 99.0), "cornell", synthetic=False)
    assert check_value(claim, 98.0, (97.0, 99.0), "cornell", synthetic=False, check="accuracy").verdict == CONSISTENT
    with pytest.raises(GraspReproError, match="no data-backed check 'timing'"):
        check_value(claim, 98.0, None, "cornell", synthetic=False, check="timing")
    with pytest.raises(GraspReproError, match="data source"):
        check_value(make_claim(), 98.0, (97.0, 99.0), " ", synthetic=False)


def test_verdicts_outside_the_four_are_refused():
    assert AuditRow("a", "q", 1.0, 1.0, None, NOT_COMPARABLE, "not comparable: cpu", "timing").verdict == NOT_COMPARABLE
    with pytest.raises(ValueError):
        AuditRow("a", "q", 1.0, 1.0, None, "probably", "", "cornell")


# --------------------------------------------------------------------------- data-backed: accuracy


T_975_4 = 2.776445105  # Student's t, 97.5% quantile, 4 degrees of freedom (printed tables: 2.776)


def test_real_accuracy_against_the_verdict_interval(real, by_id):
    claim = by_id["t3.grattnet.cornell.acc"]
    group = rf.matching_group(real)  # five runs, sd 1 point; the claim: a mean of five runs (r_p = 5)
    right = [judge_accuracy(claim, group, p) for p in ("val_best", "test_best")]
    # val: mean 97.5 (39 of 40); 97.5 ± 2.776 x 1 x sqrt(1/5 + 1/5) = [95.74, 99.26] holds 98.1; the test part is
    # another quantity than the claim's (its scoring: best-on-val on the validation fold), shown beside it, no verdict
    assert [(r.reproduced, r.verdict) for r in right] == [(97.5, CONSISTENT), (80.0, NOT_COMPARABLE)]
    assert right[1].mismatches == ("scoring",) and "scoring: test_best, the claim: val_best" in right[1].why
    half = T_975_4 * 1.0 * math.sqrt(1 / 5 + 1 / 5)
    assert right[0].interval == pytest.approx((97.5 - half, 97.5 + half), abs=1e-6) and not right[0].synthetic
    assert right[0].unit == "run" and right[0].interval_method.startswith(
        "prediction interval for a 5-run mean over 5 runs: m ± t(0.975, 4)·s·√(1/5 + 1/5) = 97.50 ± 1.76")
    lo, hi = wilson_pct(39, 40)  # beside it: the pooled Wilson interval, labelled as what it counts
    assert f"image sampling only (Wilson 95%): pooled 97.5% [{lo:.1f}, {hi:.1f}] of 40 images" in right[0].why
    assert right[0].data == "cornell (download, 885 images)" and right[0].mismatches == ()
    assert "paper's protocol" in right[0].quantity and "held-out test" in right[1].quantity and "n=40" in right[0].quantity
    assumed = "assumed input size, protocol, grasps scored, scoring, runs"
    assert right[0].rests_on == ("reconstructed architecture", assumed)
    assert right[0].verdict_text == f"consistent (reconstructed architecture; {assumed})"
    assert "rests on: reconstructed architecture" in right[0].why
    wrong = judge_accuracy(make_claim(id="wrong.claim", claimed=40.0, kernels=(3, 7)), group, "val_best")
    assert wrong.verdict == INCONSISTENT
    # the fixture's runs use one seed, the claim five: beside the claim, not judged
    found = audit_accuracy(claim, real)
    assert [(r.reproduced, r.verdict, r.mismatches) for r in found] == [
        (97.5, NOT_COMPARABLE, ("runs",)), (80.0, NOT_COMPARABLE, ("scoring", "runs"))]
    assert "runs: 1, the claim: 5" in found[0].why and found[0].verdict_text == "not comparable (runs)"
    assert found[0].interval is None and "1 run: no estimate of the spread between runs" in found[0].why


def test_claim_kernels_pick_the_group(real):
    rows = audit_accuracy(make_claim(kernels=(5, 7)), real)
    assert [r.reproduced for r in rows] == [90.0, 70.0]  # grattnet-5-7 on cornell only (not 3x3+7x7, not jacquard)
    assert all("grattnet-5-7 on cornell" in r.quantity for r in rows)
    assert [r.reproduced for r in audit_accuracy(make_claim(model="grcnn"), real)] == [87.5, 70.0]


def test_trained_on_synthetic_and_scored_on_real_is_synthetic(real, by_id):
    rows = audit_accuracy(by_id["multicornell.grattnet.acc"], real)
    real_rows = [r for r in rows if "trained on cornell (download" in r.quantity]
    synthetic_rows = [r for r in rows if "trained on cornell-synth (synthetic" in r.quantity]
    # one run (the claim leaves its runs open): no estimate of the spread between runs, so no verdict; the last
    # epoch's 20/24 is another scoring than the claim's (best-on-val), no verdict
    assert [r.verdict for r in real_rows] == [NOT_CHECKABLE, NOT_COMPARABLE]
    assert real_rows[0].why.startswith("1 run: no estimate of the spread between runs, so no verdict interval")
    assert real_rows[0].interval is None and "image sampling only (Wilson 95%): pooled 87.5%" in real_rows[0].why
    assert [r.reproduced for r in real_rows] == pytest.approx([87.5, 100 * 20 / 24])
    assert real_rows[1].mismatches == ("scoring",)
    assert "unstated kernels, split mode, folds, train share, runs" in "; ".join(real_rows[0].rests_on)  # left open
    assert len(synthetic_rows) == 2
    assert all(r.verdict == NOT_COMPARABLE and r.synthetic for r in synthetic_rows)
    assert [r.mismatches for r in synthetic_rows] == [("data_source",), ("data_source", "scoring")]
    assert "data source: synthetic" in synthetic_rows[0].why
    assert all("multi-cornell (download, 96 images)" in r.data for r in synthetic_rows)  # the images were real


def test_synthetic_accuracy_is_never_a_verdict(synthetic, claims):
    rows = [r for c in claims if "accuracy" in c.checks for r in audit_accuracy(c, synthetic)]
    assert len(rows) == 16 and all(r.verdict == NOT_COMPARABLE and "data_source" in r.mismatches and r.synthetic
                                   for r in rows)


def test_accuracy_without_a_matching_run(tmp_path, by_id):
    results = load_results(discover_inputs(rf.write_preset(tmp_path, jacquard=False, multi=False, timing=False,
                                                           simulation=False)))
    (row,) = audit_accuracy(by_id["t4.grattnet.jacquard.acc"], results)
    assert row.verdict == NOT_CHECKABLE and row.why.startswith(NOT_RUN) and "jacquard-format" in row.why
    (row,) = audit_accuracy(by_id["multicornell.grattnet.acc"], results)
    assert "transfer to a multi-object dataset" in row.why


# --------------------------------------------------------------------------- data-backed: timing


def with_timing(results, *paths):
    return replace(results, timing=load_timing(list(paths)))


def test_timing_on_the_claims_conditions_gets_a_verdict(real, by_id):
    pipeline = audit_timing(by_id["t3.grattnet.cornell.time"], real)
    assert [(r.reproduced, r.verdict) for r in pipeline] == [(140.0, CONSISTENT), (210.0, INCONSISTENT)]
    assert "5.4% from 148 ms" in pipeline[0].why and "41.9% from 148 ms" in pipeline[1].why
    kernel = audit_timing(by_id["t4.grcnn.time.reported"], real)
    assert [(r.reproduced, r.verdict) for r in kernel] == [(21.0, CONSISTENT)]  # jacquard images preferred; 5%
    measured = audit_timing(by_id["t4.grcnn.time.measured"], real)
    assert [(r.reproduced, r.verdict) for r in measured] == [(230.0, CONSISTENT), (400.0, INCONSISTENT)]  # 15%, 100%
    bound = audit_timing(by_id["t4.latency_bound"], real)
    assert [(r.reproduced, r.verdict) for r in bound] == [
        (140.0, CONSISTENT), (210.0, INCONSISTENT), (170.0, CONSISTENT), (260.0, INCONSISTENT)]
    assert all("cuda" in r.data and rf.GPU_NAME in r.data for r in pipeline + kernel)


def test_timing_outside_the_tolerance_is_inconsistent(tmp_path, real):
    results = with_timing(real, rf.write_timing(tmp_path, "grattnet-3-7", 12.0, 170.0, 200.0, images=rf.CORNELL))
    rows = audit_timing(timing_claim(), results)
    assert [(r.reproduced, r.verdict) for r in rows] == [(170.0, INCONSISTENT), (200.0, INCONSISTENT)]
    assert "14.9% from 148 ms; tolerance 10%" in rows[0].why


def test_what_is_compared_comes_from_measures_not_from_text(tmp_path, real):
    results = with_timing(real, rf.write_timing(tmp_path, "grattnet-3-7", 150.0, 400.0, 600.0, images=rf.CORNELL))
    kernel = audit_timing(timing_claim(quantity="whole pipeline time per image", measures="kernel"), results)
    assert [(r.reproduced, r.verdict) for r in kernel] == [(150.0, CONSISTENT)]  # the forward pass, 1.4%
    assert "forward pass only" in kernel[0].quantity
    pipeline = audit_timing(timing_claim(quantity="GPU kernel time", measures="pipeline"), results)
    assert [r.reproduced for r in pipeline] == [400.0, 600.0]


def test_cpu_timing_against_a_gpu_claim_is_not_comparable(tmp_path, real):
    results = with_timing(real, rf.write_timing(tmp_path, "grattnet-3-7", 12.0, 148.0, 210.0, images=rf.CORNELL,
                                                device="cpu"))
    rows = audit_timing(timing_claim(), results)
    assert [(r.reproduced, r.verdict) for r in rows] == [(148.0, NOT_COMPARABLE), (210.0, NOT_COMPARABLE)]
    why = rows[0].why
    assert why.startswith("not comparable: device class: cpu") and "the claim: gpu" in why
    assert rf.CPU_NAME in why and "TensorRT" in why  # the device and the claim's basis are named
    assert "untrained" not in why and "synthetic" not in why
    assert rows[0].claimed == 148.0 and not rows[0].synthetic and rows[0].mismatches == ("device_class",)


def test_untrained_and_synthetic_timings_are_not_comparable(tmp_path, real):
    untrained = with_timing(real, rf.write_timing(tmp_path / "u", "grattnet-3-7", 12.0, 148.0, 210.0,
                                                  images=rf.CORNELL, trained=False))
    rows = audit_timing(timing_claim(), untrained)
    assert {r.verdict for r in rows} == {NOT_COMPARABLE} and rows[0].mismatches == ("weights",)
    assert rows[0].why == "not comparable: weights: untrained, the claim: trained_here or released"
    bench_images = with_timing(real, rf.write_timing(tmp_path / "s", "grattnet-3-7", 12.0, 148.0, 210.0, images=None))
    rows = audit_timing(timing_claim(), bench_images)
    assert {r.verdict for r in rows} == {NOT_COMPARABLE} and rows[0].synthetic
    assert "data source: synthetic" in rows[0].why and rows[0].mismatches == ("dataset_images", "data_source")
    assert "dataset size: 20 images, the claim's dataset has at least 885" in rows[0].why  # 20 files the bench wrote
    synthetic_trained = with_timing(real, rf.write_timing(tmp_path / "t", "grattnet-3-7", 12.0, 148.0, 210.0,
                                                          images=rf.CORNELL, train=rf.CORNELL_SYN))
    rows = audit_timing(timing_claim(), synthetic_trained)
    assert {r.verdict for r in rows} == {NOT_COMPARABLE} and rows[0].mismatches == ("data_source",)


def test_timing_on_another_dataset_format_is_not_comparable(tmp_path, real):
    results = with_timing(real, rf.write_timing(tmp_path, "grattnet-3-7", 12.0, 148.0, 210.0, images=rf.JACQUARD,
                                                train=rf.JACQUARD))
    rows = audit_timing(timing_claim(), results)
    assert {r.verdict for r in rows} == {NOT_COMPARABLE}
    assert rows[0].why == ("not comparable: dataset: images of a jacquard-format dataset, the claim is about "
                           "cornell-format images") and rows[0].mismatches == ("dataset",)


def test_timing_mismatches_lists_every_reason(tmp_path):
    t = load_timing([rf.write_timing(tmp_path, "grcnn", 1.0, 2.0, 3.0, images=None, device="cpu", trained=False)])
    reasons = timing_mismatches(timing_claim(model="grcnn", kernels=()), t.to_dict("records")[0])
    assert [m.condition for m in reasons] == ["dataset_images", "data_source", "weights", "device_class"]
    assert reasons[2].words == "weights: untrained, the claim: trained_here or released"


def test_no_timing_of_the_claimed_model(tmp_path, real):
    results = with_timing(real, rf.write_timing(tmp_path, "grcnn", 10.0, 120.0, 190.0, images=rf.CORNELL))
    (row,) = audit_timing(timing_claim(), results)
    assert row.verdict == NOT_CHECKABLE and row.why == f"{NOT_RUN}: no timing of a GR-AttNet model"


# --------------------------------------------------------------------------- data-backed: simulation


def with_simulation(results, tmp_path, policies):
    return replace(results, simulation=load_simulation(rf.write_simulation(tmp_path, policies)))


def test_simulation_rates_stand_beside_the_papers_as_a_different_simulator(real, by_id):
    (one,) = audit_simulation(by_id["t5.sim.1obj.success"], real, by_id)
    assert one.verdict == NOT_COMPARABLE and one.mismatches == ("simulator",)  # every other condition matches
    # the interval counts trials (a bootstrap over trials, from the summary); the Wilson over attempts stands beside it
    sim = real.simulation.set_index("objects").loc[1]
    assert one.reproduced == pytest.approx(100 * 51 / 64) and one.unit == "trial"
    assert one.interval == (sim["attempt_ci_lo_pct"], sim["attempt_ci_hi_pct"]) and one.interval_method == ATTEMPT_CI_METHOD
    lo, hi = wilson_pct(51, 64)
    assert f"Wilson 95% over the 64 attempts [{lo:.1f}, {hi:.1f}]: assumes independent attempts" in one.why
    assert one.why.startswith("not comparable: a different simulator: the harness's PyBullet world")
    assert "comparable only on the paper's simulator" in one.why  # what would make them comparable
    assert one.verdict_text == "not comparable (simulator)" and "cornell[download, 885 images]" in one.data
    over_50 = audit_simulation(by_id["abstract.sim.success_over_50"], real, by_id)
    assert len(over_50) == 4 and {r.verdict for r in over_50} == {NOT_COMPARABLE}
    (trials,) = audit_simulation(by_id["t5.sim.trials"], real, by_id)
    assert trials.verdict == NOT_CHECKABLE and trials.reproduced == 50 and "protocol setting" in trials.why


def test_a_heuristic_policy_differs_in_architecture_weights_and_data(tmp_path, real, by_id):
    results = with_simulation(real, tmp_path, {"heuristic": rf.policy_record("heuristic", None)})
    for claim_id in ("t5.sim.1obj.success", "abstract.sim.success_over_50"):
        rows = audit_simulation(by_id[claim_id], results, by_id)
        assert rows and {r.verdict for r in rows} == {NOT_COMPARABLE}
        assert rows[0].mismatches == ("architecture", "data_source", "weights", "simulator")
        assert "architecture: heuristic, the claim: grattnet" in rows[0].why and "weights: none" in rows[0].why
        assert "trained on nothing" in rows[0].data


def test_a_policy_of_another_architecture_gets_no_verdict(tmp_path, real, by_id):
    results = with_simulation(real, tmp_path, {"grcnn": rf.policy_record("grcnn", rf.CORNELL, "grcnn")})
    (row,) = audit_simulation(by_id["t5.sim.1obj.success"], results, by_id)
    assert row.verdict == NOT_COMPARABLE and row.mismatches == ("architecture", "simulator")
    assert "architecture: grcnn, the claim: grattnet" in row.why


def test_a_policy_trained_on_synthetic_data_is_not_comparable(tmp_path, real, by_id):
    results = with_simulation(real, tmp_path,
                              {"grattnet-3-7": rf.policy_record("grattnet", rf.CORNELL_SYN, "grattnet-3-7")})
    rows = audit_simulation(by_id["abstract.sim.success_over_50"], results, by_id)
    assert len(rows) == 4 and all(r.verdict == NOT_COMPARABLE and r.mismatches == ("data_source", "simulator")
                                  and r.synthetic for r in rows)
    assert "cornell-synth[synthetic, 40 images]" in rows[0].data


# --------------------------------------------------------------------------- data-backed: paired, per image


def paired_rows(results, by_id, claim_id):
    return {r.quantity.split(": ", 1)[1].split(", best-on-val")[0].split(": each image")[0]: r
            for r in audit_paired_results(by_id[claim_id], results, by_id)}


def test_paired_on_per_image_results_image_level_and_per_seed(real, by_id):
    rows = paired_rows(real, by_id, "t3.grattnet_vs_grcnn.cornell.paired")
    assert sorted(rows) == [
        "grattnet-3-7 vs grcnn, seed 0 alone (fold 0), test part", "grattnet-3-7 vs grcnn, seed 0 alone (fold 0), val part",
        "grattnet-3-7 vs grcnn, seed 0 alone (fold 1), test part", "grattnet-3-7 vs grcnn, seed 0 alone (fold 1), val part",
        "grattnet-3-7 vs grcnn, seed 0 alone, its 2 val folds together (disjoint images)",
        "grattnet-3-7 vs grcnn, test part", "grattnet-3-7 vs grcnn, test part, whole runs as units",
        "grattnet-3-7 vs grcnn, val part", "grattnet-3-7 vs grcnn, val part, whole runs as units"]
    # the image-level row: val folds 0 and 1 are 40 different images, each scored by one run per model;
    # GR-AttNet alone right on 5 (fold 0: images 1-3; fold 1: 1, 2), GR-CNN alone on 1 (fold 1: image 0): the
    # differences +1 (x5), -1 (x1), 0 (x34); of the 2^6 sign assignments, 7 give a sum >= 4 (five or six +1), so
    # p = 2 x 7 / 64 = 0.21875, the mean difference 4 / 40 = 10 points
    val = rows["grattnet-3-7 vs grcnn, val part"]
    assert val.unit == "image" and val.hypothesis == "runs_pooled" and val.verdict == NOT_CLAIMED
    assert (val.n_units, val.nonzero, val.p_value, val.p_mc_error) == (40, 6, 0.21875, 0.0)
    assert val.reproduced == pytest.approx(10.0) and val.difference_pct == pytest.approx(10.0)
    assert val.interval[0] <= 10.0 <= val.interval[1] and val.interval_method.startswith("bootstrap over images, 10,000")
    assert val.finding == "these runs: no significant difference at 0.05" and "exact over the 64 sign assignments" in val.why
    assert "the test holds the runs fixed: it compares these runs on these images" in val.why
    # one seed per model: one whole run each, so the architectures are not tested (the row says why)
    runs = rows["grattnet-3-7 vs grcnn, val part, whole runs as units"]
    assert runs.unit == "run" and runs.p_value is None and runs.finding == "the architectures: not tested"
    assert "1 and 1 whole run(s): a side needs two runs" in runs.why
    assert "grattnet-3-7 over 2 run(s) (seeds 0; folds 0, 1)" in val.why and "between-image variance" in val.why
    # the test part: the same 10 images scored by both folds' runs; only image 7 differs (+1 in both folds): one
    # nonzero difference, p = 1, mean 10 points
    test = rows["grattnet-3-7 vs grcnn, test part"]
    assert (test.n_units, test.nonzero, test.p_value) == (10, 1, 1.0) and test.difference_pct == pytest.approx(10.0)
    # beside it, each run pair's McNemar table, described
    fold0 = rows["grattnet-3-7 vs grcnn, seed 0 alone (fold 0), val part"]  # b = 3, c = 0: p = 2 / 8
    assert fold0.hypothesis == "scored_once" and fold0.reproduced == pytest.approx(100 * 3 / 20)
    assert fold0.finding == "seed 0 alone: no significant difference at 0.05 (descriptive)" and "p = 0.25;" in fold0.why
    fold1 = rows["grattnet-3-7 vs grcnn, seed 0 alone (fold 1), val part"]  # b = 2, c = 1: p = 1
    assert "2 images only the first model gets right, 1 only the second" in fold1.why and fold1.p_value == 1.0
    together = rows["grattnet-3-7 vs grcnn, seed 0 alone, its 2 val folds together (disjoint images)"]
    assert together.p_value == pytest.approx(2 * (1 + 6) / 64) and together.nonzero == 6
    assert "the same 40 images" in together.quantity and "the same 10 images" in rows[
        "grattnet-3-7 vs grcnn, seed 0 alone (fold 0), test part"].quantity
    assert together.data == "cornell (download, 885 images)" and not together.synthetic


def test_paired_on_per_image_results_can_show_an_improvement(real, by_id):
    claim_id = "t4.grattnet_vs_grcnn.jacquard.paired"
    apart = paired_rows(real, by_id, claim_id)  # the fixture's Jacquard runs use split mode 'image', the claims 'ordered'
    assert {r.verdict for r in apart.values()} == {NOT_COMPARABLE}
    assert {r.mismatches for r in apart.values()} == {("split_mode", "folds", "train_share")}
    assert "grattnet-5-7: split mode: image" in next(iter(apart.values())).why
    assert "grattnet-5-7: folds: 5, the claim: 1" in next(iter(apart.values())).why
    frame = real.protocols.copy()
    jacquard = frame["train_dataset"] == rf.JACQUARD.name
    frame.loc[jacquard, ["split_mode", "split_folds", "split_train_share"]] = ["ordered", 1, 0.9]
    rows = paired_rows(rf.with_protocols(real, frame), by_id, claim_id)
    val = rows["grattnet-5-7 vs grcnn, val part"]  # 6 images +1, none -1: exact p = 2 / 2^6
    assert val.p_value == 2 / 64 and val.verdict == NOT_CLAIMED and val.finding == "these runs: a significant improvement at 0.05"
    assert "p = 0.0312; " in val.why and "not a significant difference: no verdict" in val.why
    assert val.difference_pct == pytest.approx(100 * 6 / 50)
    # what the row rests on: both claims' conditions beyond the paper (the reconstructed GR-AttNet among them)
    assert val.rests_on[0] == "reconstructed architecture" and val.verdict_text == "these runs: a significant improvement at 0.05"
    assert not any("together" in quantity for quantity in rows)  # one fold: no folds to put together
    assert rows["grattnet-5-7 vs grcnn, test part"].finding == "these runs: no significant difference at 0.05"  # p = 1


def test_paired_on_synthetic_results_is_not_comparable(synthetic, by_id):
    rows = audit_paired_results(by_id["t3.grattnet_vs_grcnn.cornell.paired"], synthetic, by_id)
    assert len(rows) == 9 and all(r.verdict == NOT_COMPARABLE and r.synthetic for r in rows)  # 2 run-level rows
    assert {r.mismatches for r in rows} == {("dataset_images", "data_source")}  # 40 synthetic images
    assert ("5 images only the first model gets right, 1 only the second: exact McNemar p = 0.219" in rows[-1].why
            and "data source: synthetic" in rows[-1].why)


def test_paired_without_per_image_results(real, by_id):
    empty = replace(real, per_image=real.per_image.iloc[:0])
    (row,) = audit_paired_results(by_id["t3.grattnet_vs_grcnn.cornell.paired"], empty, by_id)
    assert row.verdict == NOT_CHECKABLE and row.why.startswith(NOT_RUN) and row.data == "none"


# --------------------------------------------------------------------------- the full audit


def test_every_data_backed_claim_gets_rows_and_merge_keeps_order(real, claims, rows):
    backed = audit_data_backed(claims, real)
    needing = [c.id for c in claims if {"accuracy", "timing", "simulation", "paired"} & set(c.checks)]
    assert {r.claim_id for r in backed} == set(needing)
    merged = merge_audit_rows(claims, rows, backed)
    order = [c.id for c in claims]
    positions = [order.index(r.claim_id) for r in merged]
    assert positions == sorted(positions)
    assert {r.claim_id for r in merged} == set(order)
    assert not any(r.data == "none" and "data-free audit" in r.why for r in merged)
    released_only = {c.id for c in claims if set(c.checks) <= RELEASED_CHECKS}  # no released records given here
    assert {r.claim_id for r in merged if r.data == "none" and "released evidence" in r.why} == released_only
    paired = rows_of(merged, "t3.grattnet_vs_grcnn.cornell.paired")
    assert paired[0].data == "arithmetic" and len(paired) == 13  # the 4 data-free rows stay beside the 9 data rows
    with pytest.raises(GraspReproError, match="unknown claim id"):
        merge_audit_rows(claims, rows, [AuditRow("nope", "-", 1.0, None, None, NOT_CHECKABLE, "-", "none")])


def test_write_audit_files(tmp_path, rows):
    synthetic = check_value(make_claim(), 63.2, (60.0, 66.0), "cornell-synth (synthetic, 40 images)", synthetic=True)
    apart = AuditRow("test.claim", "time", 148.0, 310.0, None, NOT_COMPARABLE, "not comparable: device class: cpu", "timing",
                     mismatches=("device_class", "width"), rests_on=("reconstructed architecture",))
    csv_path, md_path = write_audit(rows + [synthetic, apart], tmp_path / "out")
    table = pd.read_csv(csv_path)
    assert len(table) == len(rows) + 2
    assert list(table.columns)[:3] == ["claim_id", "quantity", "claimed"] and "synthetic" in table.columns
    assert table["synthetic"].tolist() == [False] * len(rows) + [True, False]
    assert set(table["verdict"]) == {CONSISTENT, INCONSISTENT, NOT_CHECKABLE, NOT_COMPARABLE, NOT_CLAIMED}
    assert table["mismatches"].tolist()[-1] == "device_class; width"
    assert table["verdict_text"].tolist()[-1] == "not comparable (device class, width)"
    params = table[table["claim_id"] == "t3.grattnet.params"]
    assert set(params["rests_on"]) == {"reconstructed architecture"}
    assert set(params["verdict_text"]) == {"inconsistent (reconstructed architecture)"}
    assert set(table.loc[table["claim_id"] == "t3.grcnn.params", "verdict_text"]) == {"consistent"}
    markdown = md_path.read_text()
    assert "| not comparable (device class, width) |" in markdown and "**not claimed**" in markdown
    assert markdown.startswith("# Audit") and "How to read this" in markdown and "**not comparable**" in markdown
    assert "63.2 (synthetic)" in markdown and "310 (synthetic)" not in markdown
    assert markdown.count("\n| ") == len(rows) + 3  # header + rows (+ the two extra rows)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["audit.csv", "audit.md", "audit_summary.rst"]


# --------------------------------------------------------------------------- CLI


def test_cli_writes_the_audit(tmp_path, monkeypatch, capsys):
    import grasprepro.report.render as render

    monkeypatch.setattr(render, "param_counter_from_models", lambda: known_counter)
    code = main(["audit", "--out", str(tmp_path / "a"), "--claims", str(CLAIMS), "--n-max", "2000"])
    assert code == 0, capsys.readouterr().err
    assert "rows for" in capsys.readouterr().out
    table = pd.read_csv(tmp_path / "a" / "audit.csv")
    assert set(table["claim_id"]) == {c.id for c in load_claims(CLAIMS)}
    paired = table[table["claim_id"].str.endswith(".paired")]
    assert set(paired["verdict"]) == {NOT_CLAIMED}  # the paper claims no significance
    assert set(paired["verdict_text"]) == {
        "cannot be significant if each image is scored once; can be if 5 runs are pooled",
        "can be significant if each image is scored once; can be if 5 runs are pooled"}


def test_cli_reports_a_bad_claims_file(tmp_path, capsys):
    bad = tmp_path / "claims.yaml"
    bad.write_text("claims:\n  - id: only.an.id\n")
    assert main(["audit", "--out", str(tmp_path), "--claims", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "only.an.id" in err and "'table'" in err
    assert main(["audit", "--out", str(tmp_path), "--claims", str(CLAIMS), "--n-max", "0"]) == 2
    assert "--n-max must be positive" in capsys.readouterr().err


def test_cli_checks_sources_against_the_paper(tmp_path, capsys):
    paper = tmp_path / "paper.txt"
    paper.write_text("Nothing the claims quote.")
    assert main(["audit", "--out", str(tmp_path), "--claims", str(CLAIMS), "--paper", str(paper)]) == 2
    assert "source sentence not found" in capsys.readouterr().err
    assert not (tmp_path / "audit.csv").exists()


def test_rows_are_plain_dataclasses(rows):
    assert all(dataclasses.is_dataclass(r) for r in rows)
