"""The rows of the accuracy tables: a group's accuracy fields (each scoring's mean, spread, runs and interval), its
provenance, its verdict interval, its seeds' spread and its label-free crop, and the columns that show them."""

from __future__ import annotations

import math
from typing import Sequence

import pandas as pd

from grasprepro.evaluate.summary import SCORINGS
from grasprepro.layout import RUN
from grasprepro.paper.claims import Claim
from grasprepro.report.audit.data_backed import NOT_RUN, run_verdict, spec_of
from grasprepro.report.results import SEED_SUMMARY_FIELDS, LoadedResults
from grasprepro.report.seeds import SPREAD_FLAG
from grasprepro.report.tables.format import (
    data_label,
    fmt_accuracy,
    fmt_count,
    fmt_interval,
    fmt_seed_spread,
    is_missing,
)
from grasprepro.report.tables.table import Column


def provenance_fields(group: dict) -> dict:
    return {"data": data_label(group["synthetic"]), "train_source": group["train_source"],
            "train_images": group["train_images"], "eval_source": group["eval_source"], "eval_images": group["eval_images"],
            "eval_crop_size": group["eval_crop_size"], "input_size": group["input_size"],
            "width_target": group["width_target"], "devices": group["devices"], "commits": group["commits"],
            "weights": group["weights"], "dtypes": group["dtypes"], "torch_versions": group["torch_versions"],
            "harness_versions": group["harness_versions"], "train_dtypes": group["train_dtypes"],
            "train_precisions": group["train_precisions"]}


ACCURACY_CSV_FIELDS = [f"{p}_{s}" for p in SCORINGS for s in ("mean_pct", "std_pct", "runs", "n", "ci95_lo_pct", "ci95_hi_pct")]


def accuracy_row(group: dict) -> dict:
    spec = spec_of(group)
    row = {
        **provenance_fields(group), "status": RUN, "train_dataset": group["train_dataset"],
        "eval_dataset": group["eval_dataset"], "format": group["eval_format"], "split": group["split"],
        "split_mode": group["split_mode"], "model": group["model"], "network": group["architecture"],
        "architecture": group["description"] if spec is None
        else spec.label, "kernels": spec.kernels_label if spec else "", "trainings": group["runs"],
        "parameters_full_width": group["parameters_full_width"], "parameters_trained": group["parameters_trained"],
        "protocol": group["protocol"],
    }
    row.update({key: group[key] for key in ACCURACY_CSV_FIELDS})
    row["selection_gap_pct"] = group["selection_gap_pct"]
    return row


#: The verdict block of an accuracy row (the run as the unit): runs (r), their mean and sd, the prediction interval for a
#: mean of r_p runs, and the rule in words (:class:`grasprepro.report.seeds.RunVerdict`).
VERDICT_FIELDS = ("runs", "mean_pct", "between_run_sd_pct", "verdict_lo", "verdict_hi", "verdict_rule")


def verdict_claim(claims: Sequence[Claim]) -> Claim | None:
    """The claim whose runs condition sets r_p: the first naming one number of runs, else the first, else none."""
    for claim in claims:
        runs = claim.condition("runs")
        if runs is not None and runs.values is not None and len(runs.values) == 1:
            return claim
    return claims[0] if claims else None


def verdict_fields(group: dict, scoring: str, claims: Sequence[Claim]) -> dict:
    """:data:`VERDICT_FIELDS` of one group scored one way, r_p from the claims about it (:func:`verdict_claim`),
    with the scoring and the claim they rest on."""
    claim = verdict_claim(claims)
    if is_missing(group.get(f"{scoring}_seeds")):
        return {"verdict_scoring": scoring, "verdict_claim": "", **dict.fromkeys(VERDICT_FIELDS[:-1], math.nan),
                "verdict_rule": NOT_RUN}
    verdict = run_verdict(claim, group, scoring)
    lo, hi = verdict.interval or (math.nan, math.nan)
    return {"verdict_scoring": scoring, "verdict_claim": claim.id if claim else "", "runs": verdict.runs,
            "mean_pct": verdict.mean_pct, "between_run_sd_pct": verdict.sd_pct, "verdict_lo": lo, "verdict_hi": hi,
            "verdict_rule": verdict.rule}


def verdict_column() -> Column:
    return Column("verdict interval (runs as units), %", lambda r: fmt_interval(r.get("verdict_lo"), r.get("verdict_hi"))
                  or ("one run: none" if r.get("runs") == 1 else ""), reproduced=True)


def seed_fields(group: dict, protocols: Sequence[str]) -> dict:
    """The across-seed columns of `protocols` (``<protocol>_seeds``, ``<protocol>_<SEED_SUMMARY_FIELDS>``) and
    ``seed_note``: the flag of every protocol whose spread exceeds the binomial interval."""
    fields = {f"{p}_{name}": group[f"{p}_{name}"] for p in protocols for name in ("seeds", *SEED_SUMMARY_FIELDS)}
    flagged = [p for p in protocols if bool(group[f"{p}_seed_spread_exceeds"])]
    fields["seed_note"] = "; ".join(f"{p}: {SPREAD_FLAG}" for p in flagged)
    return fields


def seed_column(protocols: Sequence[str]) -> Column:
    """The displayed across-seed summary of `protocols`, one part per protocol."""
    short = {"val_best": "val", "val_last": "val, last", "test_best": "test", "test_last": "test, last"}

    def render(r: dict) -> str:
        parts = [(short[p], fmt_seed_spread(r, f"{p}_")) for p in protocols]
        return "; ".join(f"{name}: {text}" for name, text in parts if text)
    return Column("across seeds, %", render, reproduced=True)


def accuracy_columns(protocols: Sequence[str]) -> list[Column]:
    headers = {"val_best": "best-on-val, val (paper protocol)", "val_last": "last epoch, val",
               "test_best": "best-on-val, test", "test_last": "last epoch, test"}
    return [Column(headers[p] + ", %", lambda r, p=p: fmt_accuracy(r, p), reproduced=True) for p in protocols]


def dataset_cell(r: dict) -> str:
    if not r.get("eval_dataset"):
        return f"({r['format']} format)"
    return f"{r['eval_dataset']} ({fmt_count(r.get('eval_images'))} images)"


def in_format(results: LoadedResults, fmt: str, transfer: bool = False) -> pd.DataFrame:
    p = results.protocols
    if p.empty:
        return p
    return p[(p["transfer"] == transfer) & (p["eval_format"] == fmt)]


SENSITIVITY_KEYS = ["train_dataset", "eval_dataset", "split", "model"]
#: The evaluation protocol whose crop knows nothing of the labels, and how tables name each protocol.
LABEL_FREE = "foreground"
LABEL_FREE_STATS = ("mean_pct", "std_pct", "runs", "n", "ci95_lo_pct", "ci95_hi_pct")


def label_free_fields(results: LoadedResults, group: dict) -> dict:
    """``label_free_test_best_*``: the group's best-on-val checkpoint on test under the label-free crop (the headline
    row when that is its protocol, else its ``foreground`` sensitivity row); NaN when the preset did not report it."""
    found = group if group.get("protocol") == LABEL_FREE else None
    extra = results.sensitivity_protocols
    if found is None and not extra.empty:
        same = (extra[SENSITIVITY_KEYS] == pd.Series({k: group[k] for k in SENSITIVITY_KEYS})).all(axis=1)
        matched = extra[same & (extra["protocol"] == LABEL_FREE)]
        found = matched.iloc[0].to_dict() if len(matched) else None
    return {f"label_free_test_best_{s}": found[f"test_best_{s}"] if found is not None else math.nan for s in LABEL_FREE_STATS}


def label_free_column() -> Column:
    """Best-on-val on test under the label-free crop; "not run" on a run row whose preset did not report it."""
    def render(r: dict) -> str:
        if r.get("status") == NOT_RUN:
            return ""
        return fmt_accuracy(r, "label_free_test_best") or NOT_RUN
    return Column("best-on-val, test, label-free crop, %", render, reproduced=True)


LABEL_FREE_NOTE = ("'label-free crop': the protocol 'foreground' (evaluation.also_protocols), exact float geometry "
                   "with the crop centred on the depth foreground's centroid, or the image centre when none; every "
                   "other accuracy column crops around the ground truth, which tells the network where the grasps are.")
