"""scripts/compare_validation.py: two finished runs compared on validation only, run by run, with the paired test."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pandas as pd
import pytest
import resultfiles as rf

from grasprepro.evaluate.summary import BASELINE

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("compare_validation", ROOT / "scripts" / "compare_validation.py")
compare_validation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compare_validation)

SIZES = {"val": 20}
BASELINE_WRONG = {("none", "val"): (list(range(15)), list(range(15)))}


def results_folder(root: Path, best_wrong: tuple[list, list], dtype: str, models: tuple[str, ...] = ("grcnn",)) -> Path:
    """A results folder whose grcnn runs (folds 0 and 1) miss `best_wrong[fold]` with their best checkpoint, trained in
    `dtype`, and the centre baseline beside."""
    results = root / "results" / "cpu"
    summaries = []
    for model in models:
        wrong = {("best", "val"): best_wrong, ("last", "val"): ([0, 1, 2, 3, 4, 5], [0, 1, 2, 3])}
        summaries += [rf.write_evaluation(results, model, rf.CORNELL, rf.CORNELL, wrong, SIZES, fold=fold, train_dtype=dtype)
                      for fold in (0, 1)]
    summaries += [rf.write_evaluation(results, BASELINE, rf.CORNELL, rf.CORNELL, BASELINE_WRONG, SIZES, fold=fold)
                  for fold in (0, 1)]
    rf.write_accuracy(results, summaries)
    return results


def test_two_runs_are_compared_on_validation_with_the_paired_count(tmp_path, capsys):
    a = results_folder(tmp_path / "a", ([1, 2, 3], [1, 2]), "bfloat16")  # best: 17 + 18 of 40 right
    b = results_folder(tmp_path / "b", ([1, 2, 3, 4, 5], [1, 2, 3]), "float32")  # best: 15 + 17 of 40 right
    summary, per_run = compare_validation.compare(a, b)
    best = summary[(summary["model"] == "grcnn") & (summary["checkpoint"] == "best")].iloc[0]
    assert (best["a_pooled_pct"], best["b_pooled_pct"], best["diff_pp"]) == pytest.approx((87.5, 80.0, 7.5))
    # fold 0: images 4, 5 only A gets right; fold 1: image 3 (each fold its own images); none only B: three images
    # differ, all one way: the exact sign-flip p is 2 / 2^3 (the assignments all + and all -, of 8)
    assert (best["b_only_a"], best["c_only_b"], best["images"], best["nonzero_images"]) == (3, 0, 40, 3)
    assert best["paired_p"] == pytest.approx(0.25) and "exact" in best["paired_test"]
    assert (best["a_train_dtypes"], best["b_train_dtypes"]) == ("bfloat16", "float32")
    last = summary[(summary["model"] == "grcnn") & (summary["checkpoint"] == "last")].iloc[0]
    assert last["diff_pp"] == 0.0 and last["paired_p"] == 1.0
    baseline = summary[summary["model"] == BASELINE].iloc[0]
    assert baseline["diff_pp"] == 0.0 and baseline["a_train_dtypes"] == ""  # no training precision touches it
    assert len(per_run) == 6 and set(per_run["part_a"]) == {"val"}
    out = tmp_path / "comparison.csv"
    assert compare_validation.main([str(a), str(b), "--label-a", "bf16", "--label-b", "float32", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "A = bf16: trained in auto: bfloat16" in text and "A - B +7.5 pp" in text and "b 3, c 0; 3 of 40 images differ, sign-flip p = 0.25" in text
    assert list(pd.read_csv(out).columns) == list(compare_validation.COLUMNS)


def test_folders_of_different_runs_are_an_error_naming_them(tmp_path, capsys):
    a = results_folder(tmp_path / "a", ([1], [1]), "bfloat16", models=("grcnn", "grattnet-3-7"))
    b = results_folder(tmp_path / "b", ([1], [1]), "float32")
    assert compare_validation.main([str(a), str(b)]) == 2
    err = capsys.readouterr().err
    assert "different runs" in err and "grattnet-3-7" in err
