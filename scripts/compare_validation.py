"""Compare two finished runs of one preset on validation only: accuracy per model and per run, and a paired test.

usage: python scripts/compare_validation.py RESULTS_A RESULTS_B [--label-a A] [--label-b B] [--out CSV]

RESULTS_A and RESULTS_B are two results folders (``results/<preset>``) of the same preset's experiments, e.g. the CPU
preset trained in bf16 and in float32. Only the validation part is read (the held-out test part is never looked at):
each run's best-on-validation and last-epoch checkpoints on its validation fold, under the headline protocol, from
``evaluate/accuracy.csv``, with each folder's training precision (``prov_train_dtype``, ``prov_train_precision``).

Per model: the runs' mean accuracy and the pooled accuracy with its Wilson 95% interval in each folder (image sampling
only), the difference A - B in percentage points, and the paired test with the image as its unit: each validation
image's share of correct scorings over A's runs minus its share over B's runs, tested by the paired sign-flip test
(grasprepro.uncertainty.sign_flip_test; an image recurs in every seed, so it is one unit however many runs scored it).
Beside it, descriptive only: b = scorings only A gets right, c = only B, summed over the run pairs (same fold and
seed). Per run: both accuracies and epochs. The centre baseline, which no
training precision touches, is listed as a check (its rows must agree). Runs present in one folder only, or
validation image sets that differ between the folders, are an error naming them.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.evaluate.summary import BASELINE
from grasprepro.report.results import discover_inputs, load_results, pooled_accuracy
from grasprepro.report.paired_images import image_outcomes, share_differences
from grasprepro.uncertainty import sign_flip_test

RUN_KEYS = ["train_dataset", "split", "model", "fold", "seed"]
CHECKPOINTS = {"best": "best-on-val", "last": "last epoch", "none": "centre baseline"}
COLUMNS = ("model", "checkpoint", "runs", "a_mean_pct", "b_mean_pct", "a_pooled_pct", "a_ci95_lo_pct", "a_ci95_hi_pct",
           "b_pooled_pct", "b_ci95_lo_pct", "b_ci95_hi_pct", "diff_pp", "b_only_a", "c_only_b", "paired_p", "paired_test",
           "images", "nonzero_images",
           "a_train_dtypes", "b_train_dtypes")


def validation_rows(results: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The headline protocol's in-dataset validation rows of a results folder, and its per-image validation verdicts."""
    loaded = load_results(discover_inputs(results))
    accuracy = loaded.accuracy[(loaded.accuracy["part"] == "val") & ~loaded.accuracy["transfer"]]
    if accuracy.empty:
        raise GraspReproError(f"{results}: no validation rows in evaluate/accuracy.csv")
    per_image = loaded.per_image
    per_image = per_image[(per_image["part"] == "val") & (per_image["eval_dataset"] == per_image["train_dataset"])]
    return accuracy.reset_index(drop=True), per_image.reset_index(drop=True)


def _runs(frame: pd.DataFrame) -> set[tuple]:
    return set(map(tuple, frame[RUN_KEYS].drop_duplicates().itertuples(index=False)))


def _distinct(values: pd.Series) -> str:
    return "; ".join(sorted({str(v) for v in values if isinstance(v, str) and v}))


def paired_counts(a: pd.DataFrame, b: pd.DataFrame, where: str) -> tuple[int, int, int]:
    """(b, c, images) of one run pair's verdicts on the same validation images; other image sets are an error."""
    joined = a[["image_id", "correct"]].merge(b[["image_id", "correct"]], on="image_id", how="outer", suffixes=("_a", "_b"),
                                              indicator=True)
    if (joined["_merge"] != "both").any():
        raise GraspReproError(f"{where}: the two runs scored different validation images "
                              f"({int((joined['_merge'] != 'both').sum())} not in both)")
    right_a, right_b = joined["correct_a"].astype(bool), joined["correct_b"].astype(bool)
    return int((right_a & ~right_b).sum()), int((~right_a & right_b).sum()), len(joined)


def compare(results_a: Path, results_b: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per model and checkpoint (:data:`COLUMNS`), and per run: the two folders' validation accuracy side by side."""
    acc_a, img_a = validation_rows(results_a)
    acc_b, img_b = validation_rows(results_b)
    only = (_runs(acc_a) - _runs(acc_b), _runs(acc_b) - _runs(acc_a))
    if any(only):
        raise GraspReproError(f"the folders ran different runs: only in {results_a}: {sorted(only[0])}; only in "
                              f"{results_b}: {sorted(only[1])}")
    per_run = acc_a.merge(acc_b, on=[*RUN_KEYS, "checkpoint"], suffixes=("_a", "_b"))
    per_run = per_run.assign(diff_pp=100.0 * (per_run["accuracy_a"] - per_run["accuracy_b"]))
    rows = []
    for (model, checkpoint), group in per_run.groupby(["model", "checkpoint"], sort=True):
        pooled = {side: pooled_accuracy(acc[(acc["model"] == model) & (acc["checkpoint"] == checkpoint)])
                  for side, acc in (("a", acc_a), ("b", acc_b))}
        strata, paired = [], [[], []]
        for run, _ in group.groupby(RUN_KEYS, sort=True):
            selected = [img[(img[RUN_KEYS] == pd.Series(dict(zip(RUN_KEYS, run)))).all(axis=1)
                            & (img["checkpoint"] == checkpoint)] for img in (img_a, img_b)]
            if selected[0].empty or selected[1].empty:
                continue  # no per-image file for this run in one folder: no paired count
            strata.append(paired_counts(*selected, f"{dict(zip(RUN_KEYS, run))} {checkpoint}"))
            for side, scored in zip(paired, selected):
                side.append(scored)
        test, images = None, 0
        if strata:
            outcomes = image_outcomes(*(pd.concat(side, ignore_index=True) for side in paired))
            test, images = sign_flip_test(share_differences(outcomes)[0]), len(outcomes.images)
        rows.append({
            "model": model, "checkpoint": checkpoint, "runs": len(group),
            "a_mean_pct": pooled["a"].mean_pct, "b_mean_pct": pooled["b"].mean_pct,
            **{f"{side}_{name}": getattr(pooled[side], name) for side in "ab"
               for name in ("pooled_pct", "ci95_lo_pct", "ci95_hi_pct")},
            "diff_pp": pooled["a"].pooled_pct - pooled["b"].pooled_pct,
            "b_only_a": sum(b for b, _, _ in strata) if strata else math.nan,
            "c_only_b": sum(c for _, c, _ in strata) if strata else math.nan,
            "paired_p": test.p if test else math.nan, "paired_test": test.describe() if test else "",
            "images": images, "nonzero_images": test.nonzero if test else 0,
            "a_train_dtypes": _distinct(group["prov_train_dtype_a"]), "b_train_dtypes": _distinct(group["prov_train_dtype_b"]),
        })
    summary = pd.DataFrame(rows, columns=list(COLUMNS))
    summary = summary.assign(_order=summary["model"].eq(BASELINE)).sort_values(["_order", "model", "checkpoint"])
    return summary.drop(columns="_order").reset_index(drop=True), per_run


def report(summary: pd.DataFrame, per_run: pd.DataFrame, label_a: str, label_b: str, precisions: tuple[str, str]) -> str:
    """The comparison as text."""
    lines = [f"A = {label_a}: trained in {precisions[0] or 'no network'}",
             f"B = {label_b}: trained in {precisions[1] or 'no network'}",
             "Validation only: each run's checkpoint on its own validation fold (headline protocol); accuracy in %, "
             "pooled over the runs' images with its Wilson 95% interval (image sampling only); paired, the image as the "
             "unit: each image's share of correct scorings over A's runs minus over B's, sign-flip test; b = scorings "
             "only A gets right, c = only B, summed over the run pairs (descriptive).", ""]
    for r in summary.to_dict("records"):
        paired = (f"b {int(r['b_only_a'])}, c {int(r['c_only_b'])}; {r['nonzero_images']} of {r['images']} images "
                  f"differ, sign-flip p = {r['paired_p']:.3g}"
                  if not math.isnan(r["paired_p"]) else "no per-image files")
        lines.append(f"{r['model']:16s} {CHECKPOINTS[r['checkpoint']]:15s} {r['runs']} run(s): "
                     f"A {r['a_pooled_pct']:.1f} [{r['a_ci95_lo_pct']:.1f}, {r['a_ci95_hi_pct']:.1f}], "
                     f"B {r['b_pooled_pct']:.1f} [{r['b_ci95_lo_pct']:.1f}, {r['b_ci95_hi_pct']:.1f}], "
                     f"A - B {r['diff_pp']:+.1f} pp; {paired}")
    lines += ["", "per run (A / B, %, epoch):"]
    for r in per_run.sort_values([*RUN_KEYS, "checkpoint"]).to_dict("records"):
        lines.append(f"  {r['model']} fold {r['fold']} seed {r['seed']} {CHECKPOINTS[r['checkpoint']]}: "
                     f"{100 * r['accuracy_a']:.1f} (epoch {r['epoch_a']}) / {100 * r['accuracy_b']:.1f} "
                     f"(epoch {r['epoch_b']}), {r['diff_pp']:+.1f} pp")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results_a", type=Path)
    parser.add_argument("results_b", type=Path)
    parser.add_argument("--label-a", default=None, help="how A is named (default: its folder)")
    parser.add_argument("--label-b", default=None, help="how B is named (default: its folder)")
    parser.add_argument("--out", type=Path, default=None, help="also write the per-model comparison as CSV")
    args = parser.parse_args(argv)
    try:
        summary, per_run = compare(args.results_a, args.results_b)
    except GraspReproError as error:
        print(f"compare_validation: error: {error}", file=sys.stderr)
        return 2
    trained = per_run[per_run["model"] != BASELINE]
    precisions = (_distinct(trained["prov_train_precision_a"]), _distinct(trained["prov_train_precision_b"]))
    print(report(summary, per_run, args.label_a or str(args.results_a), args.label_b or str(args.results_b), precisions))
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        summary.to_csv(args.out, index=False, float_format="%.6g")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
