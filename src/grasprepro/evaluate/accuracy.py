"""The accuracy table, ``evaluate/accuracy.csv`` (the workflow's ``collect_accuracy`` rule): one row per evaluation
(or centre baseline) x protocol x checkpoint x part, with the run's identity, the datasets, the view, the metric
and every ``prov_*`` column of the checkpoint's provenance. :mod:`grasprepro.report.results` reads it back strictly.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Sequence

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path
from grasprepro.evaluate.protocol import PROTOCOL_IOU
from grasprepro.evaluate.summary import EvaluationSummary, load_summary
from grasprepro.metrics import wilson_interval
from grasprepro.provenance import PROV_COLUMNS, Provenance

#: The architecture the centre baseline's rows name.
BASELINE_ARCHITECTURE = "baseline"
ACCURACY_COLUMNS = (
    "train_dataset", "split", "split_mode", "split_folds", "split_train_share", "fold", "seed", "model", "eval_dataset",
    "transfer", "architecture", "description", "model_spec", "parameters", "parameters_full_width",
    "checkpoint", "epoch", "part", "n", "correct", "accuracy", "ci95_lo", "ci95_hi", "correct_raster", "accuracy_raster",
    "train_format", "eval_format", "train_source", "eval_source", "train_images", "eval_images",
    "eval_crop_size", "input_size", "width_target", "min_distance", "metric", "protocol", "protocol_role", *PROV_COLUMNS,
)


def _dataset_of(provenance: Provenance, role: str, path: str) -> Any:
    found = provenance.datasets_of(role)
    if len(found) != 1:
        raise GraspReproError(f"{path}: provenance names {len(found)} {role} dataset(s), expected one")
    return found[0]


def accuracy_rows(summary: EvaluationSummary, path: str = "<summary>") -> list[dict]:
    """The accuracy.csv rows of one evaluation (or baseline) summary: one per protocol × checkpoint × part.

    ``accuracy`` is the protocol's verdict: the exact polygon IoU under ``exact``, the public code's
    raster IoU under ``public`` (``accuracy_raster`` is the raster IoU under either)."""
    if summary.run is None:
        raise GraspReproError(f"{path}: evaluation summary has no run (a standalone checkpoint's, not the workflow's)")
    run = summary.run
    spec = summary.model_spec
    rows = []
    for protocol, role, results in summary.protocol_results():
        for checkpoint, parts in results.items():
            provenance = Provenance.from_dict(summary.provenance[checkpoint], f"{path}: provenance.{checkpoint}")
            train, evaluated = _dataset_of(provenance, "train", path), _dataset_of(provenance, "evaluate", path)
            for part, r in parts.items():
                verdict = r[PROTOCOL_IOU[protocol]]
                ci95 = wilson_interval(verdict["correct"], r["n"]) if r["n"] else (math.nan, math.nan)
                rows.append({
                    "train_dataset": run.dataset, "split": run.split, "split_mode": run.split_mode,
                    "split_folds": run.split_folds, "split_train_share": run.split_train_share,
                    "fold": run.fold, "seed": run.seed, "model": run.model, "eval_dataset": summary.eval_dataset,
                    "transfer": summary.eval_dataset != run.dataset,
                    "architecture": BASELINE_ARCHITECTURE if summary.is_baseline else spec["name"],
                    "description": summary.description,
                    "model_spec": "" if spec is None else json.dumps(spec, sort_keys=True),
                    "parameters": summary.parameters, "parameters_full_width": summary.parameters_full_width,
                    "checkpoint": checkpoint, "epoch": summary.best_epoch if checkpoint == "best" else summary.epochs,
                    "part": part, "n": r["n"], "correct": verdict["correct"], "accuracy": verdict["accuracy"],
                    "ci95_lo": ci95[0], "ci95_hi": ci95[1],
                    "correct_raster": r["raster"]["correct"], "accuracy_raster": r["raster"]["accuracy"],
                    "train_format": train.format, "eval_format": evaluated.format, "train_source": train.source,
                    "eval_source": evaluated.source, "train_images": train.images, "eval_images": evaluated.images,
                    "eval_crop_size": summary.view["crop_size"], "input_size": summary.view["input_size"],
                    "width_target": summary.width_target or "",
                    "min_distance": summary.post["min_distance"] if summary.post else "",
                    "metric": json.dumps(summary.metric, sort_keys=True), "protocol": protocol, "protocol_role": role,
                    **provenance.flat(),
                })
    return rows


def collect_accuracy(summaries: Sequence[str | Path], out: str | Path) -> str:
    """``grasprepro collect-accuracy``: the rows of every evaluation summary as one CSV; returns the line to report."""
    rows = []
    for path in summaries:
        rows += accuracy_rows(load_summary(path), str(path))
    frame = pd.DataFrame(rows, columns=list(ACCURACY_COLUMNS))
    with atomic_path(out) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.6g")
    return f"{len(frame)} rows from {len(summaries)} summaries"
