"""Seeds as a factor: per-seed accuracy and its spread, the paired test pooled over seeds, the detectable difference.

Every number below is derived by hand from small designs (which images each model gets wrong, per
seed); the result files are written in the workflow's layout by tests/resultfiles.py.
"""

from __future__ import annotations

import math
from math import comb
from pathlib import Path

import pandas as pd
import pytest
import resultfiles as rf

from grasprepro.report.audit.data_backed import audit_paired_results
from grasprepro.report.audit.rows import NOT_CLAIMED
from grasprepro.report.claims import load_claims
from grasprepro.report.results import SEED_COLUMNS, accuracy_by_seed, discover_inputs, load_results
from grasprepro.report.seeds import (
    SPREAD_FLAG,
    SeedAccuracy,
    minimum_detectable_difference,
    rejection_counts,
    seed_summary,
    stratified_exact_test,
)
from grasprepro.report.tables import TABLE_NAMES, paper_tables, seeds_table

ROOT = Path(__file__).resolve().parents[1]
CLAIMS = ROOT / "paper_tables" / "claims.yaml"
PAIRED = "t3.grattnet_vs_grcnn.cornell.paired"


# --------------------------------------------------------------------------- the stratified exact test


def test_stratified_test_adds_the_discordant_counts_of_every_seed():
    test = stratified_exact_test([(3, 1), (2, 0), (4, 1)])
    assert (test.b, test.c, test.discordant) == (9, 2, 11)
    # two-sided exact binomial at 1/2: 2 * (C(11,9) + C(11,10) + C(11,11)) / 2^11 = 2 * 67 / 2048
    assert 2 * sum(comb(11, k) for k in range(9, 12)) / 2**11 == pytest.approx(0.0654296875)
    assert test.p == pytest.approx(0.06543, abs=5e-6)
    assert test.p == pytest.approx(0.0654296875, rel=1e-12)


def test_stratified_test_is_not_the_mean_of_the_per_seed_tests():
    # one seed alone (3, 1) gives p = 2 * 5 / 16 = 0.625; two such seeds (6, 2): 2 * (28 + 8 + 1) / 256
    assert stratified_exact_test([(3, 1)]).p == pytest.approx(0.625)
    assert stratified_exact_test([(3, 1), (3, 1)]).p == pytest.approx(2 * 37 / 256)
    assert stratified_exact_test([(0, 0), (0, 0)]).p == 1.0
    with pytest.raises(ValueError, match="negative"):
        stratified_exact_test([(1, -1)])


# --------------------------------------------------------------------------- the minimum detectable difference


def power_of_region_0_1_9_10(share: float) -> float:
    """Power at D = 10: the test rejects at b in {0, 1, 9, 10} (p(9) = 2 * 11 / 1024 = 0.0215; p(8) = 2 * 56 / 1024)."""
    q = 1 - share
    return share**10 + 10 * share**9 * q + q**10 + 10 * q**9 * share


def test_rejection_region_by_hand():
    assert rejection_counts(10) == [0, 1, 9, 10]
    assert rejection_counts(6) == [0, 6]  # 2 / 64 = 0.031
    assert rejection_counts(5) == []  # 2 / 32 = 0.0625: nothing reaches p < 0.05


def test_minimum_detectable_difference_reaches_power_08_exactly_at_the_boundary():
    n, d = 100, 10
    delta = minimum_detectable_difference(n, d)  # percentage points
    share = (delta / 100 * n / d + 1) / 2  # delta = (2 share - 1) D / N
    assert power_of_region_0_1_9_10(share) == pytest.approx(0.8, abs=1e-6)
    assert power_of_region_0_1_9_10(share - 1e-3) < 0.8
    assert 8.0 < delta < 8.6  # share ~ 0.917: 83% of the 10 discordant pairs favour the first model
    # the same discordant total among half as many pairs: the same share, twice the difference in accuracy
    assert minimum_detectable_difference(n // 2, d) == pytest.approx(2 * delta, rel=1e-6)


def test_minimum_detectable_difference_at_six_and_five_discordant_pairs():
    delta = minimum_detectable_difference(60, 6)  # region {0, 6}: power = s^6 + (1 - s)^6 = 0.8
    share = (delta / 100 * 60 / 6 + 1) / 2
    assert share**6 + (1 - share) ** 6 == pytest.approx(0.8, abs=1e-6)
    assert math.isnan(minimum_detectable_difference(60, 5))
    with pytest.raises(ValueError, match="discordant"):
        minimum_detectable_difference(10, 11)


def test_minimum_detectable_difference_near_its_normal_approximation():
    # large D: share - 1/2 ~ (z_0.975 + z_0.8) / (2 sqrt(D)), so delta ~ 2.80 sqrt(D) / N = 5.6 pp at D = 400, N = 1000
    assert minimum_detectable_difference(1000, 400) == pytest.approx(5.6, rel=0.06)


# --------------------------------------------------------------------------- the spread across seeds


def test_seed_summary_mean_sd_ddof1_range_and_wilson():
    per_seed = [SeedAccuracy(0, 19, 20), SeedAccuracy(1, 20, 20), SeedAccuracy(2, 18, 20)]  # 95, 100, 90
    s = seed_summary(per_seed)
    assert (s.seeds, s.mean_pct, s.min_pct, s.max_pct, s.range_pct) == (3, pytest.approx(95), 90, 100, 10)
    assert s.sd_pct == pytest.approx(5.0)  # ddof = 1: sqrt((0 + 25 + 25) / 2)
    assert per_seed[0].wilson_pct == pytest.approx(rf.wilson_pct(19, 20), abs=1e-9)
    widest = max(hi - lo for lo, hi in (rf.wilson_pct(k, 20) for k in (19, 20, 18)))
    assert s.widest_wilson_pct == pytest.approx(widest) and widest > 20  # 18 of 20: [69.9, 97.2]
    assert not s.spread_exceeds  # range 10 < 27 points of one seed's interval


def test_seed_summary_flags_a_spread_wider_than_one_seeds_interval():
    per_seed = [SeedAccuracy(0, 200, 200), SeedAccuracy(1, 190, 200), SeedAccuracy(2, 180, 200)]  # 100, 95, 90
    s = seed_summary(per_seed)
    lo, hi = rf.wilson_pct(180, 200)  # the widest: 180 of 200, [85.1, 93.4]
    assert s.widest_wilson_pct == pytest.approx(hi - lo) and hi - lo < 10
    assert s.range_pct == 10 and s.spread_exceeds
    one = seed_summary([SeedAccuracy(0, 100, 200)])
    assert math.isnan(one.sd_pct) and not one.spread_exceeds  # one seed: no spread to judge


def accuracy_frame(counts: dict[int, int], n: int) -> pd.DataFrame:
    """Hand-made accuracy rows of one group (synthetic numbers): one fold, best-on-val on val, `counts` per seed."""
    return pd.DataFrame([{"train_dataset": "cornell-synth", "eval_dataset": "cornell-synth", "split": "s", "model": "m",
                          "protocol": "exact", "checkpoint": "best", "part": "val", "fold": 0, "seed": seed, "n": n,
                          "correct": k, "accuracy": k / n} for seed, k in counts.items()])


def test_accuracy_by_seed_one_row_per_seed_with_the_summary_beside():
    frame = accuracy_by_seed(accuracy_frame({0: 200, 1: 190, 2: 180}, 200))
    assert tuple(frame.columns) == SEED_COLUMNS
    assert list(frame["seed"]) == [0, 1, 2] and set(frame["scoring"]) == {"val_best"}
    assert list(frame["accuracy_pct"]) == pytest.approx([100, 95, 90])
    assert list(frame["ci95_lo_pct"]) == pytest.approx([rf.wilson_pct(k, 200)[0] for k in (200, 190, 180)])
    assert list(frame["seed_sd_pct"]) == pytest.approx([5.0] * 3) and frame["seed_spread_exceeds"].all()
    narrow = accuracy_by_seed(accuracy_frame({0: 19, 1: 20, 2: 18}, 20))
    assert not narrow["seed_spread_exceeds"].any() and list(narrow["seed_range_pct"]) == pytest.approx([10] * 3)


# --------------------------------------------------------------------------- result files with three seeds

CORNELL_SIZES = {"val": 20, "test": 10}
#: val: images each model gets wrong per seed; GR-AttNet vs GR-CNN (b, c) = (3, 1), (2, 0), (4, 1)
FEW = {"grattnet-3-7": ([0], [], [0, 5]), "grcnn": ([1, 2, 3], [1, 2], [1, 2, 3, 4, 5])}
#: val of 200: GR-AttNet 200, 190, 180 correct (spread flagged), GR-CNN 180 each (not flagged); (b, c) = (20, 0), (10, 0), (0, 0)
MANY = {"grattnet-3-7": ([], list(range(10)), list(range(20))), "grcnn": (list(range(20)),) * 3}


def write_seeded(root: Path, design: dict, val_n: int, dataset: rf.Dataset = rf.CORNELL) -> Path:
    """Three seeds of each model of `design` on one fold; test part: both wrong on image 9 in every seed."""
    results, summaries = root / "results" / "fixture", []
    sizes = {"val": val_n, "test": 10}
    for model, per_seed in design.items():
        for seed, wrong in enumerate(per_seed):
            summaries.append(rf.write_evaluation(results, model, dataset, dataset,
                                                 {("best", "val"): (wrong,), ("best", "test"): ([9],)}, sizes, seed=seed))
    rf.write_accuracy(results, summaries)
    return results


@pytest.fixture(scope="module")
def by_id():
    return {c.id: c for c in load_claims(CLAIMS)}


@pytest.fixture(scope="module")
def few(tmp_path_factory):
    return load_results(discover_inputs(write_seeded(tmp_path_factory.mktemp("few"), FEW, 20)))


@pytest.fixture(scope="module")
def many(tmp_path_factory):
    return load_results(discover_inputs(write_seeded(tmp_path_factory.mktemp("many"), MANY, 200)))


def pooled_rows(results, by_id) -> dict:
    return {r.quantity.split(": ", 1)[1].split(", ")[1]: r for r in audit_paired_results(by_id[PAIRED], results, by_id)
            if "seeds pooled" in r.quantity}


def test_audit_pools_the_seeds_by_the_stratified_exact_test(few, by_id):
    rows = pooled_rows(few, by_id)
    assert sorted(rows) == ["test part", "val part"]
    val = rows["val part"]
    assert val.reproduced == 7 and "the same 60 (image, seed) pairs" in val.quantity  # b = 9, c = 2 over 3 x 20
    assert "p = 0.0654 " in val.why and val.verdict == NOT_CLAIMED and val.finding == "no significant difference at 0.05"
    assert "per seed (b, c): seed 0: (3, 1), seed 1: (2, 0), seed 2: (4, 1)" in val.why
    assert "not on new images" in val.why and "11 discordant" in val.why
    assert val.detectable_pct == pytest.approx(minimum_detectable_difference(60, 11))
    assert f"{val.detectable_pct:.1f} percentage points" in val.why
    test = rows["test part"]  # both wrong on the same image: nothing discordant, nothing detectable
    assert test.reproduced == 0 and test.detectable_pct is None and "minimum detectable difference: none" in test.why


def test_audit_pooled_over_seeds_can_show_an_improvement(many, by_id):
    val = pooled_rows(many, by_id)["val part"]  # b = 30, c = 0: p = 2 / 2^30
    assert val.reproduced == 30 and val.verdict == NOT_CLAIMED and val.finding == "a significant improvement at 0.05" and "p = 1.86e-09 " in val.why
    assert val.detectable_pct == pytest.approx(minimum_detectable_difference(600, 30))


def test_one_seed_has_no_pooled_row(tmp_path, by_id):
    one = {model: per_seed[:1] for model, per_seed in FEW.items()}
    results = load_results(discover_inputs(write_seeded(tmp_path, one, 20)))
    assert pooled_rows(results, by_id) == {}


# --------------------------------------------------------------------------- the tables


def tables_of(results, by_id) -> dict:
    audit = audit_paired_results(by_id[PAIRED], results, by_id)
    return {t.name: t for t in paper_tables(results, list(by_id.values()), audit)}


def test_seeds_table_rows_and_the_flag_both_ways(many, by_id):
    assert "seeds" in TABLE_NAMES
    frame = seeds_table(many).frame
    assert len(frame) == 2 * 2 * 3  # models x (best on val, best on test) x seeds
    val = frame[frame["scoring"] == "val_best"].set_index(["model", "seed"])
    assert val.loc[("grattnet-3-7", 1), "accuracy_pct"] == pytest.approx(95)
    assert val.loc[("grattnet-3-7", 2), "ci95_hi_pct"] == pytest.approx(rf.wilson_pct(180, 200)[1])
    assert set(val.loc["grattnet-3-7", "seed_note"]) == {SPREAD_FLAG}  # range 10 > 8.3, the widest interval
    assert set(val.loc["grcnn", "seed_note"]) == {""} and set(val.loc["grcnn", "seed_sd_pct"]) == {0}
    assert set(frame["data"]) == {"real"}
    shown = seeds_table(many).display()
    assert any(SPREAD_FLAG in cell for cell in shown["across seeds, %"])
    assert "Flagged here: grattnet-3-7 on cornell (val_best)." in seeds_table(many).notes[0]


def test_table3_carries_the_across_seed_summary(few, many, by_id):
    table = tables_of(few, by_id)["table3"]
    row = table.frame.set_index("model").loc["grattnet-3-7"]
    assert (row["val_best_seeds"], row["val_best_seed_mean_pct"], row["val_best_seed_sd_pct"]) == (3, 95, 5)
    assert (row["val_best_seed_min_pct"], row["val_best_seed_max_pct"], row["seed_note"]) == (90, 100, "")
    shown = table.display().set_index("model")
    assert shown["across seeds, %"].iloc[0].startswith("val: 3 seeds: mean 95.0, sd 5.0, range 90.0-100.0; test:")
    assert any("No group is flagged here." in n for n in table.notes)
    flagged = tables_of(many, by_id)["table3"]
    assert flagged.frame.set_index("model").loc["grattnet-3-7", "seed_note"] == f"val_best: {SPREAD_FLAG}"
    assert any("ddof = 1" in n and "widest of the per-seed Wilson" in n for n in flagged.notes)


def test_paired_table_shows_the_detectable_difference(few, by_id):
    table = tables_of(few, by_id)["paired_tests"]
    pooled = table.frame[table.frame["quantity"].str.contains("seeds pooled")]
    assert list(pooled["detectable_pct"].dropna()) == [pytest.approx(minimum_detectable_difference(60, 11))]
    assert "Mantel-Haenszel" in table.notes[0] and "(image, seed) pair" in table.notes[0]


def test_synthetic_seeds_are_labelled_synthetic(tmp_path):
    results = load_results(discover_inputs(write_seeded(tmp_path, FEW, 20, rf.CORNELL_SYN)))
    table = seeds_table(results)
    assert set(table.frame["data"]) == {"synthetic"} and "SYNTHETIC DATA" in table.latex()
