"""The run (seed) as the unit of an accuracy: per-seed accuracy and its spread, the verdict interval; the image as
the unit of the paired comparison over seeds, with each seed pair described beside it.

Every number below is derived by hand from small designs (which images each model gets wrong, per
seed); the result files are written in the workflow's layout by tests/resultfiles.py.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
import resultfiles as rf

from grasprepro.layout import TABLE_NAMES
from grasprepro.paper.claims import load_claims
from grasprepro.report.audit.data_backed import audit_paired_results
from grasprepro.report.audit.rows import NOT_CLAIMED
from grasprepro.report.results import SEED_COLUMNS, accuracy_by_seed, discover_inputs, load_results
from grasprepro.report.seeds import SPREAD_FLAG, RunVerdict, SeedAccuracy, future_runs_of, seed_summary
from grasprepro.report.tables.by_seed import seeds_table
from grasprepro.report.tables.rows import VERDICT_FIELDS
from grasprepro.report.tables.write import paper_tables

ROOT = Path(__file__).resolve().parents[2]
CLAIMS = ROOT / "paper_tables" / "claims.yaml"
PAIRED = "t3.grattnet_vs_grcnn.cornell.paired"
T_975 = {2: 4.302652730, 4: 2.776445105}  # Student's t, 97.5% quantiles (printed tables: 4.303, 2.776)


# --------------------------------------------------------------------------- the verdict interval


def test_verdict_interval_by_hand():
    # three runs 95, 100, 90: m = 95, s = 5; against a 5-run mean: 95 ± 4.3027 x 5 x sqrt(1/3 + 1/5) = 95 ± 15.711
    verdict = RunVerdict(3, 95.0, 5.0, 5, "r_p = 5: the runs condition of x")
    half = T_975[2] * 5.0 * math.sqrt(1 / 3 + 1 / 5)
    assert half == pytest.approx(15.711, abs=1e-3)
    assert verdict.unclipped == pytest.approx((95.0 - half, 95.0 + half), abs=1e-6)
    # a mean of runs cannot exceed 100%: the interval is clipped there, and the rule says so
    assert verdict.interval == pytest.approx((95.0 - half, 100.0), abs=1e-6)
    assert verdict.rule == ("prediction interval for a 5-run mean over 3 runs: m ± t(0.975, 2)·s·√(1/3 + 1/5) = "
                            "95.00 ± 15.71, clipped to [0, 100] (m, s: mean and sd of the 3 run accuracies; "
                            "r_p = 5: the runs condition of x)")
    inside = RunVerdict(3, 80.0, 5.0, 5, "r_p = 5")
    assert inside.interval == inside.unclipped and "clipped" not in inside.rule
    # against one more run the interval is wider: sqrt(1/3 + 1) against sqrt(1/3 + 1/5)
    one = RunVerdict(3, 95.0, 5.0, 1, "r_p = 1")
    assert one.unclipped[1] - 95.0 == pytest.approx(T_975[2] * 5.0 * math.sqrt(4 / 3), abs=1e-6)


def test_one_run_gets_no_verdict_interval():
    verdict = RunVerdict(1, 90.625, math.nan, 5, "r_p = 5")
    assert verdict.interval is None and verdict.rule.startswith("1 run: no estimate of the spread between runs")


def test_future_runs_come_from_the_claim_or_are_one():
    assert future_runs_of((5,), "t3.x") == (5, "r_p = 5: the runs condition of t3.x")
    assert future_runs_of(None, "t4.x")[0] == 1 and "t4.x does not say" in future_runs_of(None, "t4.x")[1]
    assert future_runs_of(None, None) == (1, "r_p = 1: no claim of the paper about this number, so one more run")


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
    assert list(frame["seed"]) == [0, 1, 2] and set(frame["scoring"]) == {"val_best"} and set(frame["folds"]) == {1}
    assert list(frame["accuracy_pct"]) == pytest.approx([100, 95, 90])
    assert list(frame["ci95_lo_pct"]) == pytest.approx([rf.wilson_pct(k, 200)[0] for k in (200, 190, 180)])
    assert list(frame["seed_sd_pct"]) == pytest.approx([5.0] * 3) and frame["seed_spread_exceeds"].all()
    narrow = accuracy_by_seed(accuracy_frame({0: 19, 1: 20, 2: 18}, 20))
    assert not narrow["seed_spread_exceeds"].any() and list(narrow["seed_range_pct"]) == pytest.approx([10] * 3)


def test_a_mean_count_is_never_rounded():
    """Two folds of one seed scoring the same 4 test images, 3 and 2 correct: the seed's count is 2.5 of 4 (62.5%),
    and its Wilson interval is that of 2.5 of 4, not of 2 or 3 (centre (0.625 + z²/8) / (1 + z²/4))."""
    rows = pd.DataFrame([{"train_dataset": "c", "eval_dataset": "c", "split": "s", "model": "m", "protocol": "exact",
                          "checkpoint": "best", "part": "test", "fold": fold, "seed": 0, "n": 4, "correct": k,
                          "accuracy": k / 4} for fold, k in ((0, 3), (1, 2))])
    (row,) = accuracy_by_seed(rows).to_dict("records")
    assert (row["correct"], row["folds"], row["accuracy_pct"]) == (2.5, 2, 62.5)
    z = 1.959963984540054
    centre = (0.625 + z * z / 8) / (1 + z * z / 4)
    half = z / (1 + z * z / 4) * math.sqrt(0.625 * 0.375 / 4 + z * z / 64)
    assert (row["ci95_lo_pct"], row["ci95_hi_pct"]) == pytest.approx((100 * (centre - half), 100 * (centre + half)))
    assert row["ci95_lo_pct"] not in (pytest.approx(rf.wilson_pct(2, 4)[0]), pytest.approx(rf.wilson_pct(3, 4)[0]))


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


def paired_rows(results, by_id) -> dict:
    return {r.quantity.split(": ", 1)[1].split(", best-on-val")[0].split(": each image")[0]: r
            for r in audit_paired_results(by_id[PAIRED], results, by_id)}


def test_the_image_level_row_pools_the_seeds_per_image(few, by_id):
    rows = paired_rows(few, by_id)
    val = rows["grattnet-3-7 vs grcnn, val part"]
    # per image over the 3 seeds: GR-AttNet's shares 1/3 (image 0), 2/3 (5), 1 elsewhere; GR-CNN's 0 (images 1, 2),
    # 1/3 (3), 2/3 (4, 5), 1 elsewhere. Differences x 3: -2, +3, +3, +2, +1 on images 0-4, 0 on the other 15.
    # Observed sum 7 of at most 11; a sign assignment reaches 7 or more when the magnitudes it flips add to at most 2:
    # none, {1}, either {2}: 4 of the 2^5 = 32, so p = 2 x 4 / 32 = 0.25 (exact)
    assert (val.n_units, val.nonzero, val.p_value, val.p_mc_error) == (20, 5, 0.25, 0.0)
    assert val.difference_pct == pytest.approx(100 * 7 / 3 / 20)  # 11.67 points
    assert val.verdict == NOT_CLAIMED and val.finding == "these runs: no significant difference at 0.05" and val.unit == "image"
    assert "each image is one unit however many runs scored it" in val.why and "no seed is paired" in val.why
    # each seed pair described beside it, labelled per seed: (b, c) = (3, 1), (2, 0), (4, 1); no test pools them
    # (summed, b = 9, c = 2 would give 2 x 67 / 2^11 = 0.065, counting the images 0, 1, 2, 3 and 5 once per seed)
    seeds = {k: r for k, r in rows.items() if "alone" in k and "val part" in k}
    assert [(r.nonzero, r.p_value) for r in seeds.values()] == [(4, 2 * 5 / 16), (2, 0.5), (5, 2 * 6 / 32)]
    assert [r.finding for r in seeds.values()] == [f"seed {s} alone: no significant difference at 0.05 (descriptive)"
                                                   for s in range(3)]
    assert not any("pooled" in k for k in rows)
    # beside it the architectures, each whole run (seed) one unit: 3 against 3 runs, 20 reassignments, so p >= 0.1
    runs = rows["grattnet-3-7 vs grcnn, val part, whole runs as units"]
    assert (runs.unit, runs.n_units, runs.nonzero) == ("run", 6, None)
    assert runs.difference_pct == pytest.approx(val.difference_pct)  # every run scores the same 20 images
    assert runs.p_value >= 0.1 and "exact over the 20 reassignments of the 6 runs" in runs.why
    assert "with 3 and 3 runs no reassignment can reach p < 0.05" in runs.why
    assert runs.finding == "the architectures: no significant difference at 0.05"
    test = rows["grattnet-3-7 vs grcnn, test part"]  # both wrong on the same image in every seed: nothing differs
    assert (test.nonzero, test.p_value, test.difference_pct) == (0, 1.0, 0.0)


def test_the_image_level_row_can_show_an_improvement(many, by_id):
    val = paired_rows(many, by_id)["grattnet-3-7 vs grcnn, val part"]
    # GR-CNN misses images 0-19 in every seed (share 0); GR-AttNet misses 0-9 in seeds 1 and 2 (share 1/3) and
    # 10-19 in seed 2 (share 2/3): 20 nonzero differences, all positive. Exactly, p = 2 / 2^20; 2^20 assignments are
    # more than the 100,000 random flips, and none of those reaches the observed sum: p = 2 x (0 + 1) / 100,001
    assert (val.nonzero, val.finding) == (20, "these runs: a significant improvement at 0.05")
    assert val.p_value == pytest.approx(2 / 100_001, rel=0.01) and val.p_mc_error > 0
    assert "100,000 random sign flips of the 20 nonzero differences, seed 0" in val.why
    assert val.difference_pct == pytest.approx(100 * (10 / 3 + 20 / 3) / 200)  # 5 points
    assert val.detectable_pct is not None and 0 < val.detectable_pct < 20
    assert "500 data sets of the same images and runs" in val.why and "999 random sign flips, seed 0" in val.why
    # the same runs as whole units: GR-AttNet's seeds 100, 95, 90%, GR-CNN's 90, 90, 90%; of the 20 reassignments,
    # 8 give a difference of 5 points either way (100 and 95 on one side with any one 90), so p = 8 / 20
    runs = paired_rows(many, by_id)["grattnet-3-7 vs grcnn, val part, whole runs as units"]
    assert runs.p_value == pytest.approx(0.4) and runs.difference_pct == pytest.approx(5.0)
    assert runs.finding == "the architectures: no significant difference at 0.05"


def test_one_seed_still_has_its_image_level_row(tmp_path, by_id):
    one = {model: per_seed[:1] for model, per_seed in FEW.items()}
    results = load_results(discover_inputs(write_seeded(tmp_path, one, 20)))
    val = paired_rows(results, by_id)["grattnet-3-7 vs grcnn, val part"]  # seed 0: b = 3 (images 1-3), c = 1 (0)
    assert (val.nonzero, val.p_value) == (4, 2 * 5 / 16)  # the exact McNemar p of (3, 1)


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


def test_seeds_table_carries_the_verdict_interval(few, by_id):
    frame = seeds_table(few, list(by_id.values())).frame
    for column in VERDICT_FIELDS:
        assert column in frame.columns, column
    row = frame[(frame["model"] == "grattnet-3-7") & (frame["scoring"] == "val_best")].iloc[0]
    # runs 95, 100, 90 (19, 20, 18 of 20); the claim t2.grattnet.k3-7.cornell.acc (the first about it) is a
    # mean of five runs: 95 ± 4.3027 x 5 x sqrt(1/3 + 1/5), clipped at 100
    half = T_975[2] * 5.0 * math.sqrt(1 / 3 + 1 / 5)
    assert (row["runs"], row["mean_pct"], row["between_run_sd_pct"]) == (3, pytest.approx(95), pytest.approx(5))
    assert (row["verdict_lo"], row["verdict_hi"]) == pytest.approx((95 - half, 100.0))
    assert "clipped to [0, 100]" in row["verdict_rule"]
    assert row["verdict_rule"].startswith("prediction interval for a 5-run mean over 3 runs")
    assert row["verdict_claim"].startswith("t2.grattnet") and "runs condition of" in row["verdict_rule"]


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


def test_paired_table_shows_the_image_level_rows(many, by_id):
    table = tables_of(many, by_id)["paired_tests"]
    decides = table.frame[table.frame["test"] == "paired sign-flip test on per-image share differences"]
    assert list(decides["unit"]) == ["image", "image"] and list(decides["n_units"]) == [10, 200]  # test, val
    val = decides.iloc[1]
    assert val["detectable_pct"] > 0 and val["between_image_var"] > 0 and val["between_run_var"] >= 0
    assert "(image, seed)" not in table.notes[0] and "no test pools them" in table.notes[0]


def test_synthetic_seeds_are_labelled_synthetic(tmp_path):
    results = load_results(discover_inputs(write_seeded(tmp_path, FEW, 20, rf.CORNELL_SYN)))
    table = seeds_table(results)
    assert set(table.frame["data"]) == {"synthetic"} and "SYNTHETIC DATA" in table.latex()
