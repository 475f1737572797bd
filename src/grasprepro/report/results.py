"""Loading the workflow's result files for the tables, figures and audit — strictly, provenance included.

Inputs, one loader each (every error names the file and the line, column or key):

- ``evaluate/accuracy.csv`` (:func:`accuracy_rows` writes it from the evaluation summaries): one
  row per run × checkpoint (best | last | none for the centre baseline) × part (val | test), with
  the run's identity, the evaluated view, and its provenance columns (``prov_*``);
- the per-image CSVs beside each evaluation summary (paired tests);
- the per-run ``metrics.csv`` files (training curves);
- ``timing/<dataset>/<model>.json``: ``grasprepro time-inference`` results with their provenance block;
- ``simulation/summary.csv``: grasp trials per policy and number of objects, with the policy's provenance;
- ``simulation/paired.csv``: paired tests of two CNN policies on the same scenes
  (:mod:`grasprepro.simulation.paired` writes it).

Nothing here reads the workflow config: "synthetic", "trained", "which device" and "which
dataset" come from the provenance fields of each file. Accuracies are aggregated per group
(dataset pair × split × model) as mean ± std of the per-run accuracy and a pooled Wilson 95%
interval (:func:`pooled_accuracy`); across seeds, each seed's accuracy (its folds pooled) with its
Wilson interval, and the seeds' mean, sd, range and spread flag (:func:`accuracy_by_seed`,
:mod:`grasprepro.report.seeds`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np
import pandas as pd

from grasprepro import GraspReproError, layout
from grasprepro.data.splits import EVALUATED_PARTS
from grasprepro.evaluate.accuracy import ACCURACY_COLUMNS, BASELINE_ARCHITECTURE
from grasprepro.evaluate.protocol import PROTOCOLS
from grasprepro.evaluate.summary import SCORINGS, load_summary
from grasprepro.layout import METRICS_COLUMNS, RUN
from grasprepro.provenance import (
    POLICY_PROV_COLUMNS,
    PROV_COLUMNS,
    RUN_PROV_COLUMNS,
    WEIGHTS_ORIGINS,
    Provenance,
)
from grasprepro.report.seeds import SeedAccuracy, SeedSummary, seed_summary
from grasprepro.uncertainty import wilson_interval_of_count

CHECKPOINTS = ("best", "last", "none")
#: The provenance columns that are flags (true or false), read as booleans; every other ``prov_*`` column is text.
PROV_FLAGS = ("prov_synthetic", "prov_rehearsal")
#: A row's evaluation protocol is the evaluation's headline one, or one reported beside it (``also_protocols``).
PROTOCOL_ROLES = ("headline", "sensitivity")
SIMULATION_TEXTS = ("policy", "policy_architecture", "policy_scale", "ci_method", "attempt_ci_method",
                    *(c for c in (*POLICY_PROV_COLUMNS, *RUN_PROV_COLUMNS) if c not in PROV_FLAGS))
SIMULATION_REQUIRED = ("n_objects", "trials", "attempts", "successes", "success_rate", "ci_low", "ci_high",
                       "attempt_ci_lo", "attempt_ci_hi",
                       "trial_successes", "trial_success_rate", "slippage", "occlusion", "recognition",
                       *PROV_FLAGS, *SIMULATION_TEXTS)
TIMING_REQUIRED = ("model", "dataset", "spec", "forward_ms_median", "pipeline_ms_median", "gflop", "images",
                   "provenance", "valid", "invalid_reasons")


# --------------------------------------------------------------------------- strict CSV reading


def _read_csv(path: Path, required: Sequence[str], what: str) -> pd.DataFrame:
    try:
        frame = pd.read_csv(path, keep_default_na=False, na_values=[""])
    except FileNotFoundError:
        raise GraspReproError(f"{path}: {what} not found") from None
    except pd.errors.EmptyDataError:
        raise GraspReproError(f"{path}: {what} is empty (no header)") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as error:
        raise GraspReproError(f"{path}: {what} is not a readable CSV ({error})") from None
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise GraspReproError(f"{path}: {what}: missing column(s) {missing}")
    return frame


def _line(index: int) -> int:
    """CSV line number of a frame row (the header is line 1)."""
    return int(index) + 2


def _shown(value: Any) -> str:
    """A cell's value as the file has it (numpy scalars as plain Python values, not ``np.float64(1.5)``)."""
    return repr(value.item() if isinstance(value, np.generic) else value)


def _numbers(frame: pd.DataFrame, path: Path, column: str, *, integer: bool = False, lo: float | None = None,
             hi: float | None = None) -> pd.Series:
    """The column as numbers; a blank, non-number or out-of-range value is an error naming the line."""
    values = pd.to_numeric(frame[column], errors="coerce")
    bad = values.isna() | ~np.isfinite(values.astype(float))
    if integer:
        bad |= values.astype(float) % 1 != 0
    if lo is not None:
        bad |= values < lo
    if hi is not None:
        bad |= values > hi
    if bad.any():
        i = bad.idxmax()
        wanted = "an integer" if integer else "a number"
        raise GraspReproError(f"{path}: line {_line(i)}: column '{column}': expected {wanted}"
                              f"{'' if lo is None else f' >= {lo}'}{'' if hi is None else f' <= {hi}'}, got {_shown(frame[column][i])}")
    return values.astype(int) if integer else values.astype(float)


def _booleans(frame: pd.DataFrame, path: Path, column: str) -> pd.Series:
    mapping = {"true": True, "false": False, "1": True, "0": False}
    parsed = frame[column].map(lambda v: mapping.get(str(v).strip().lower()))
    if parsed.isna().any():
        i = parsed.isna().idxmax()
        raise GraspReproError(f"{path}: line {_line(i)}: column '{column}': expected True or False, got {_shown(frame[column][i])}")
    return parsed.astype(bool)


def _choices(frame: pd.DataFrame, path: Path, column: str, allowed: Iterable[str]) -> pd.Series:
    allowed = tuple(allowed)
    values = frame[column].astype(str)
    bad = ~values.isin(allowed)
    if bad.any():
        i = bad.idxmax()
        raise GraspReproError(f"{path}: line {_line(i)}: column '{column}': expected one of {list(allowed)}, got {_shown(frame[column][i])}")
    return values


def _texts(frame: pd.DataFrame, columns: Iterable[str]) -> pd.DataFrame:
    out = frame.copy()
    for column in columns:
        out[column] = frame[column].astype(object).fillna("").astype(str)  # an all-blank column reads as float64
    return out


# --------------------------------------------------------------------------- loaders


def load_accuracy(path: str | Path) -> pd.DataFrame:
    """Read ``accuracy.csv`` strictly: every column, the value ranges, no repeated run × checkpoint × part."""
    path = Path(path)
    frame = _read_csv(path, ACCURACY_COLUMNS, "accuracy table")
    if frame.empty:
        raise GraspReproError(f"{path}: accuracy table has a header but no rows")
    text = ("train_dataset", "split", "split_mode", "model", "eval_dataset", "architecture", "description", "model_spec",
            "train_format", "eval_format", "train_source", "eval_source", "width_target", "metric", "protocol",
            "protocol_role", *[c for c in PROV_COLUMNS if c not in PROV_FLAGS])
    out = _texts(frame, text)
    for column in PROV_FLAGS:
        out[column] = _booleans(frame, path, column)
    out["transfer"] = _booleans(frame, path, "transfer")
    out["checkpoint"] = _choices(frame, path, "checkpoint", CHECKPOINTS)
    out["part"] = _choices(frame, path, "part", EVALUATED_PARTS)
    out["protocol"] = _choices(frame, path, "protocol", PROTOCOLS)
    out["protocol_role"] = _choices(frame, path, "protocol_role", PROTOCOL_ROLES)
    for column in ("fold", "seed", "epoch", "parameters", "parameters_full_width", "train_images", "eval_images",
                   "eval_crop_size", "input_size"):
        out[column] = _numbers(frame, path, column, integer=True, lo=0)
    out["split_folds"] = _numbers(frame, path, "split_folds", integer=True, lo=1)
    out["split_train_share"] = _numbers(frame, path, "split_train_share", lo=0.0, hi=1.0)
    out["n"] = _numbers(frame, path, "n", integer=True, lo=1)
    out["correct"] = _numbers(frame, path, "correct", integer=True, lo=0)
    out["accuracy"] = _numbers(frame, path, "accuracy", lo=0.0, hi=1.0)
    over = out["correct"] > out["n"]
    if over.any():
        i = over.idxmax()
        raise GraspReproError(f"{path}: line {_line(i)}: column 'correct': {out['correct'][i]} exceeds n={out['n'][i]}")
    keys = ["train_dataset", "eval_dataset", "split", "model", "fold", "seed", "checkpoint", "part", "protocol"]
    repeated = out.duplicated(keys)
    if repeated.any():
        i = repeated.idxmax()
        raise GraspReproError(f"{path}: line {_line(i)}: a second row for the same run, checkpoint, part and protocol ({keys})")
    headlines = out[out["protocol_role"] == "headline"].groupby(["train_dataset", "eval_dataset", "split", "model"])["protocol"]
    mixed = headlines.nunique() > 1
    if mixed.any():
        group = mixed.idxmax()
        raise GraspReproError(f"{path}: the runs of {list(group)} have different headline protocols "
                              f"{sorted(set(headlines.get_group(group)))}")
    return out


def run_identity(path: str | Path) -> dict:
    """(dataset, split, model, fold, seed) from a run's metrics file path (:data:`grasprepro.layout.METRICS`)."""
    return layout.METRICS.parse(path, "a run's metrics file")


def load_training_metrics(paths: Sequence[str | Path]) -> pd.DataFrame:
    """All runs' per-epoch metrics, with the run identity from each path."""
    frames = []
    for path in map(Path, paths):
        identity = run_identity(path)
        frame = _read_csv(path, METRICS_COLUMNS, "training metrics")
        if frame.empty:
            raise GraspReproError(f"{path}: training metrics has a header but no epochs")
        out = pd.DataFrame({
            "epoch": _numbers(frame, path, "epoch", integer=True, lo=1),
            "val_accuracy": _numbers(frame, path, "val_accuracy", lo=0.0, hi=1.0),
            "train_loss": _numbers(frame, path, "train_loss"),
            "val_loss": _numbers(frame, path, "val_loss"),
        })
        if out["epoch"].duplicated().any():
            raise GraspReproError(f"{path}: column 'epoch': repeated epochs")
        frames.append(out.assign(**identity, source=str(path)))
    if not frames:
        return pd.DataFrame(columns=["dataset", "split", "model", "fold", "seed", *METRICS_COLUMNS[:4], "source"])
    return pd.concat(frames, ignore_index=True)


def load_per_image(paths: Sequence[str | Path]) -> pd.DataFrame:
    """Every per-image evaluation CSV, with the run identity from the summary JSON beside it."""
    frames = []
    for path in map(Path, paths):
        summary = load_summary(layout.summary_of(path))
        frame = _read_csv(path, ("image_id", "protocol", "correct", "correct_raster", "checkpoint", "part"), "per-image results")
        frame = frame[frame["protocol"] == summary.protocol]  # the headline protocol's verdicts
        if frame.empty:
            raise GraspReproError(f"{path}: no per-image rows under the summary's protocol {summary.protocol!r}")
        run = summary.run
        if run is None:
            raise GraspReproError(f"{layout.summary_of(path)}: evaluation summary has no run (a standalone checkpoint's)")
        frames.append(frame.assign(train_dataset=run.dataset, split=run.split, fold=run.fold, seed=run.seed,
                                   model=run.model, eval_dataset=summary.eval_dataset,
                                   correct=_booleans(frame, path, "correct"), source=str(path)))
    columns = ["image_id", "correct", "checkpoint", "part", "train_dataset", "split", "fold", "seed", "model", "eval_dataset"]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=columns)


def _finite_number(value: Any, path: Path, key: str, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or (positive and value <= 0):
        raise GraspReproError(f"{path}: key '{key}': expected a {'positive ' if positive else ''}finite number, got {value!r}")
    return float(value)


def _timing_valid(data: dict, path: Path) -> bool:
    """The timing's own ``valid`` flag (false: figures that contradict each other; required, as every key)."""
    valid = data["valid"]
    if not isinstance(valid, bool):
        raise GraspReproError(f"{path}: key 'valid': expected true or false, got {valid!r}")
    return valid


def load_timing(paths: Sequence[str | Path]) -> pd.DataFrame:
    """One row per timing JSON, with the fields the tables and the audit decide from."""
    rows = []
    for path in map(Path, paths):
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise GraspReproError(f"{path}: timing file not found") from None
        except json.JSONDecodeError as error:
            raise GraspReproError(f"{path}: not valid JSON ({error})") from None
        missing = [k for k in TIMING_REQUIRED if k not in data] if isinstance(data, dict) else list(TIMING_REQUIRED)
        if missing:
            raise GraspReproError(f"{path}: timing: missing key(s) {missing}")
        provenance = Provenance.from_dict(data["provenance"], f"{path}: provenance")
        images = provenance.datasets_of("images")
        row = {
            "source": str(path), "model": str(data["model"]), "dataset": data["dataset"] or "",
            "architecture": data["spec"]["name"], "model_spec": json.dumps(data["spec"], sort_keys=True),
            "description": data.get("description", ""), "device": provenance.device, "device_class": provenance.device_class,
            "device_name": provenance.device_name, "dtype": provenance.dtype, "torch": provenance.torch_version,
            "train_dtype": provenance.train_dtype, "train_precision": provenance.train_precision,
            "trained": provenance.trained, "weights": provenance.weights, "synthetic": provenance.synthetic,
            "rehearsal": provenance.rehearsal,
            "weights_origin": provenance.weights_origin,
            "images_format": images[0].format if images else "", "images_source": images[0].source if images else "",
            "images_count": images[0].images if images else 0,
            "image_shape": "x".join(str(v) for v in data["images"].get("shape", [])),
            "crop_size": data.get("crop_size"), "input_size": data.get("input_size"),
            "valid": _timing_valid(data, path), "invalid_reasons": "; ".join(data["invalid_reasons"]),
        }
        for key in ("forward_ms_median", "pipeline_ms_median", "gflop"):
            row[key] = _finite_number(data[key], path, key)
        for key in ("reference_pipeline_ms_median", "fast_pipeline_ms_median"):  # rows a bench may skip
            row[key] = _finite_number(data[key], path, key) if key in data else math.nan
        rows.append(row)
    frame = pd.DataFrame(rows)
    if not frame.empty:
        repeated = frame.duplicated(["dataset", "model"])
        if repeated.any():
            i = repeated.idxmax()
            raise GraspReproError(f"{frame['source'][i]}: a second timing file for {frame['model'][i]!r} on {frame['dataset'][i]!r}")
    return frame


def load_simulation(path: str | Path) -> pd.DataFrame:
    """Read the simulation summary strictly; rates and intervals in percent (per attempt, as written): the
    bootstrap over trials (``attempt_ci_*``) and the Wilson interval over attempts (``ci95_*``)."""
    path = Path(path)
    frame = _read_csv(path, SIMULATION_REQUIRED, "simulation summary")
    if frame.empty:
        raise GraspReproError(f"{path}: simulation summary has a header but no rows")
    out = _texts(frame, SIMULATION_TEXTS)
    out["objects"] = _numbers(frame, path, "n_objects", integer=True, lo=1)
    for column in ("trials", "attempts", "successes", "trial_successes", "slippage", "occlusion", "recognition"):
        out[column] = _numbers(frame, path, column, integer=True, lo=0)
    for column in PROV_FLAGS:
        out[column] = _booleans(frame, path, column)
    for column in ("success_rate", "ci_low", "ci_high", "attempt_ci_lo", "attempt_ci_hi", "trial_success_rate"):
        out[column] = _numbers(frame, path, column, lo=0.0, hi=1.0)
    out["weights_origin"] = _choices(frame, path, "prov_weights_origin", WEIGHTS_ORIGINS)
    out["success_rate_pct"] = 100.0 * out["success_rate"]
    out["ci95_lo_pct"], out["ci95_hi_pct"] = 100.0 * out["ci_low"], 100.0 * out["ci_high"]  # Wilson over attempts
    out["attempt_ci_lo_pct"], out["attempt_ci_hi_pct"] = 100.0 * out["attempt_ci_lo"], 100.0 * out["attempt_ci_hi"]
    if out.duplicated(["objects", "policy"]).any():
        i = out.duplicated(["objects", "policy"]).idxmax()
        raise GraspReproError(f"{path}: line {_line(i)}: a second row for objects={out['objects'][i]}, policy={out['policy'][i]!r}")
    return out.sort_values(["policy", "objects"]).reset_index(drop=True)


def load_simulation_paired(path: str | Path) -> pd.DataFrame:
    """Read the paired simulation tests strictly (``PAIRED_COLUMNS``): rows of status 'run', or one 'not run' row."""
    from grasprepro.simulation.paired import PAIRED_COLUMNS, PAIRED_COUNTS, PAIRED_NUMBERS, PAIRED_P_VALUES, PAIRED_TEXTS

    path = Path(path)
    frame = _read_csv(path, PAIRED_COLUMNS, "paired simulation tests")
    if frame.empty:
        raise GraspReproError(f"{path}: paired simulation tests have a header but no rows")
    out = _texts(frame, PAIRED_TEXTS)
    if (out["status"] != RUN).any():
        if len(out) != 1:
            i = (out["status"] != RUN).idxmax()
            raise GraspReproError(f"{path}: line {_line(i)}: a row of status {out['status'][i]!r} among other rows "
                                  f"(a 'not run' file has that one row)")
        return out
    for column in PAIRED_COUNTS:
        out[column] = _numbers(frame, path, column, integer=True, lo=0)
    for column in PAIRED_P_VALUES:
        values = pd.to_numeric(frame[column], errors="coerce")
        bad = (values.isna() & frame[column].notna()) | ~(values.isna() | values.between(0.0, 1.0))
        if bad.any():
            i = bad.idxmax()
            raise GraspReproError(f"{path}: line {_line(i)}: column '{column}': expected a p-value in [0, 1] or blank, "
                                  f"got {_shown(frame[column][i])}")
        out[column] = values.astype(float)
    for column in PAIRED_NUMBERS:
        out[column] = pd.to_numeric(frame[column], errors="coerce").astype(float)
    out["prov_synthetic"] = _booleans(frame, path, "prov_synthetic")
    return out


# --------------------------------------------------------------------------- aggregation


@dataclass(frozen=True)
class PooledAccuracy:
    """Accuracy over a group of runs: per-run mean and std, and the pooled count with its Wilson interval."""

    runs: int
    mean_pct: float
    std_pct: float
    pooled_pct: float
    ci95_lo_pct: float
    ci95_hi_pct: float
    correct: float
    n: int


def pooled_accuracy(rows: pd.DataFrame) -> PooledAccuracy:
    """Pool the runs of one (checkpoint, part): image sets are the val fold of each run, or the one test set.

    Runs that scored the same image set (seeds; for test, also folds) are averaged, then the sets
    are added: correct = Σ mean correct (a fraction where runs disagree: never rounded), n = Σ n, and the
    Wilson interval of correct of n, which counts image sampling only (the spread between runs is the
    verdict interval's: :class:`grasprepro.report.seeds.RunVerdict`). Runs that disagree on a set's size are an error.
    """
    image_set = np.where(rows["part"] == "val", "val-fold" + rows["fold"].astype(str), "test")
    sets = rows.assign(image_set=image_set).groupby("image_set")
    sizes = sets["n"].agg(["min", "max"])
    if (sizes["min"] != sizes["max"]).any():
        bad = sizes.index[(sizes["min"] != sizes["max"])][0]
        raise GraspReproError(f"accuracy table: runs scoring the same image set ({bad}) report different n: {sorted(set(sets.get_group(bad)['n']))}")
    correct = float(sets["correct"].mean().sum())
    n = int(sizes["min"].sum())
    lo, hi = wilson_interval_of_count(correct, n)
    acc = 100.0 * rows["accuracy"]
    return PooledAccuracy(runs=len(rows), mean_pct=float(acc.mean()),
                          std_pct=float(acc.std(ddof=1)) if len(rows) > 1 else math.nan,
                          pooled_pct=100.0 * correct / n, ci95_lo_pct=100.0 * lo, ci95_hi_pct=100.0 * hi, correct=correct, n=n)


GROUP_KEYS = ["train_dataset", "eval_dataset", "split", "model", "protocol"]
SCORING_LABELS = {
    "val_best": "best-on-val checkpoint scored on the val fold that selected it (the paper's protocol)",
    "val_last": "last-epoch checkpoint on the val fold",
    "test_best": "best-on-val checkpoint on the held-out test split",
    "test_last": "last-epoch checkpoint on the held-out test split",
}
ARCHITECTURE_ORDER = {"grattnet": 0, "grcnn": 1, "ggcnn": 2, "ggcnn2": 3, BASELINE_ARCHITECTURE: 4}


def _protocol_rows(group: pd.DataFrame, checkpoint: str, part: str) -> pd.DataFrame:
    """The rows behind one protocol; the baseline has no checkpoint, so it stands in every column of its part."""
    if (group["checkpoint"] == "none").all():
        return group[group["part"] == part]
    return group[(group["checkpoint"] == checkpoint) & (group["part"] == part)]


def _distinct(values: pd.Series) -> str:
    """A group's distinct values of one provenance column, sorted and joined ("a; b")."""
    return "; ".join(sorted({str(v) for v in values}))


#: Fields every row of an accuracy group (its folds, seeds, checkpoints and parts) records alike: the conditions the
#: audit compares and the tables show. Rows that differ mix results of different settings: an error naming them.
GROUP_AGREED = ("transfer", "split_mode", "split_folds", "split_train_share", "train_format", "eval_format",
                "architecture", "model_spec", "train_source", "eval_source", "train_images", "eval_images",
                "eval_crop_size", "input_size", "width_target", "parameters", "parameters_full_width", "metric")


def _agreed(group: pd.DataFrame, keys: tuple, column: str) -> Any:
    """The one value of `column` in an accuracy group; rows that disagree are an error naming the group and values."""
    values = group[column].drop_duplicates()
    if len(values) != 1:
        raise GraspReproError(f"accuracy table: the rows of {dict(zip(GROUP_KEYS, keys))} record different {column} "
                              f"values {sorted(map(str, values))} (results of different settings mixed: run them again)")
    value = values.iloc[0]
    return value.item() if isinstance(value, np.generic) else value


def _single(values: pd.Series) -> str | None:
    """A group's one value of a column (None when blank or when the group's rows disagree)."""
    found = {str(v) for v in values if isinstance(v, str) and v}
    return found.pop() if len(found) == 1 else None


#: Across-seed columns of each protocol in :func:`accuracy_by_protocol` (``<protocol>_<field>``) and of each row of
#: :func:`accuracy_by_seed` (``<field>``): the summary of :func:`grasprepro.report.seeds.seed_summary`.
SEED_SUMMARY_FIELDS = ("seed_mean_pct", "seed_sd_pct", "seed_min_pct", "seed_max_pct", "seed_range_pct",
                       "seed_widest_wilson_pct", "seed_spread_exceeds")
#: One row per group (GROUP_KEYS) x scoring (a key of SCORINGS) x seed.
SEED_COLUMNS = (*GROUP_KEYS, "scoring", "seed", "folds", "correct", "n", "accuracy_pct", "ci95_lo_pct", "ci95_hi_pct",
                "seeds", *SEED_SUMMARY_FIELDS)


def seed_accuracies(rows: pd.DataFrame) -> list[SeedAccuracy]:
    """Each seed's accuracy over the rows of one (checkpoint, part): its folds pooled (:func:`pooled_accuracy`)."""
    found = []
    for seed, runs in rows.groupby("seed", sort=True):
        pooled = pooled_accuracy(runs)
        found.append(SeedAccuracy(int(seed), pooled.correct, pooled.n))
    return found


def _summary_fields(summary: SeedSummary | None, prefix: str = "") -> dict:
    """The SEED_SUMMARY_FIELDS of a summary (NaN, and no flag, where there is none)."""
    if summary is None:
        return {f"{prefix}{name}": (False if name == "seed_spread_exceeds" else math.nan) for name in SEED_SUMMARY_FIELDS}
    values = (summary.mean_pct, summary.sd_pct, summary.min_pct, summary.max_pct, summary.range_pct,
              summary.widest_wilson_pct, summary.spread_exceeds)
    return {f"{prefix}{name}": value for name, value in zip(SEED_SUMMARY_FIELDS, values)}


def accuracy_by_seed(accuracy: pd.DataFrame) -> pd.DataFrame:
    """One row per group x scoring x seed: the seed's accuracy and Wilson 95% interval (percent), with the
    group's across-seed summary beside (the same in every seed's row)."""
    rows = []
    for keys, group in accuracy.groupby(GROUP_KEYS, sort=True):
        for scoring, (checkpoint, part) in SCORINGS.items():
            selected = _protocol_rows(group, checkpoint, part)
            if selected.empty:
                continue
            per_seed = seed_accuracies(selected)
            summary = _summary_fields(seed_summary(per_seed))
            for s in per_seed:
                lo, hi = s.wilson_pct
                rows.append({**dict(zip(GROUP_KEYS, keys)), "scoring": scoring, "seed": s.seed,
                             "folds": int((selected["seed"] == s.seed).sum()), "correct": s.correct, "n": s.n,
                             "accuracy_pct": s.pct, "ci95_lo_pct": lo, "ci95_hi_pct": hi, "seeds": len(per_seed),
                             **summary})
    return pd.DataFrame(rows, columns=list(SEED_COLUMNS))


def accuracy_by_protocol(accuracy: pd.DataFrame) -> pd.DataFrame:
    """One row per dataset pair × split × model with the four protocols side by side (percent), and its provenance."""
    rows = []
    for keys, group in accuracy.groupby(GROUP_KEYS, sort=True):
        agreed = {column: _agreed(group, keys, column) for column in GROUP_AGREED}
        parameters_trained = int(agreed.pop("parameters"))  # the tables name it so, beside the full-width count
        record = dict(zip(GROUP_KEYS, keys))
        record.update(
            **{**agreed, "transfer": bool(agreed["transfer"])},
            # the baseline's opening is each fold's own: the first fold's description stands for the group
            description=group["description"].iloc[0], synthetic=bool(group["prov_synthetic"].any()),
            runs=int(group[["fold", "seed"]].drop_duplicates().shape[0]),
            protocol=_single(group["protocol"]) if "protocol" in group else None,
            weights_origins=_distinct(group["prov_weights_origin"]),
            parameters_trained=parameters_trained,
            devices=_distinct(group["prov_device_name"]), commits=_distinct(group["prov_commit"]),
            weights=_distinct(group["prov_weights"]), dtypes=_distinct(group["prov_dtype"]),
            torch_versions=_distinct(group["prov_torch"]), harness_versions=_distinct(group["prov_harness"]),
            train_dtypes=_distinct(group["prov_train_dtype"]), train_precisions=_distinct(group["prov_train_precision"]),
        )
        for scoring, (checkpoint, part) in SCORINGS.items():
            selected = _protocol_rows(group, checkpoint, part)
            pooled = pooled_accuracy(selected) if len(selected) else None
            for name in ("runs", "mean_pct", "std_pct", "pooled_pct", "ci95_lo_pct", "ci95_hi_pct", "n"):
                record[f"{scoring}_{name}"] = getattr(pooled, name) if pooled else math.nan
            record[f"{scoring}_seeds"] = int(selected["seed"].nunique()) if len(selected) else math.nan
            summary = seed_summary(seed_accuracies(selected)) if len(selected) else None
            record.update(_summary_fields(summary, f"{scoring}_"))
        record["selection_gap_pct"] = record["val_best_mean_pct"] - record["test_best_mean_pct"]
        record["last_vs_best_val_pct"] = record["val_best_mean_pct"] - record["val_last_mean_pct"]
        rows.append(record)
    frame = pd.DataFrame(rows)
    if frame.empty:
        return frame
    frame["_order"] = frame["architecture"].map(ARCHITECTURE_ORDER)
    return frame.sort_values(["transfer", "eval_format", "train_dataset", "split", "_order", "model"]).drop(
        columns="_order").reset_index(drop=True)


# --------------------------------------------------------------------------- everything together


@dataclass(frozen=True)
class TableInputs:
    """The files the tables, figures and audit read."""

    accuracy: Path
    metrics: tuple[Path, ...] = ()
    timing: tuple[Path, ...] = ()
    simulation: Path | None = None
    per_image: tuple[Path, ...] = ()
    simulation_paired: Path | None = None


@dataclass(frozen=True)
class LoadedResults:
    """Every input, loaded and checked."""

    accuracy: pd.DataFrame
    curves: pd.DataFrame
    timing: pd.DataFrame
    simulation: pd.DataFrame | None
    per_image: pd.DataFrame
    sensitivity: pd.DataFrame | None = None  # the rows of protocols reported beside the headline one
    simulation_paired: pd.DataFrame | None = None  # simulation/paired.csv (None: not given)
    protocols: pd.DataFrame = field(init=False)
    sensitivity_protocols: pd.DataFrame = field(init=False)
    seeds: pd.DataFrame = field(init=False)  # the headline protocol's accuracy per seed (accuracy_by_seed)

    def __post_init__(self) -> None:
        object.__setattr__(self, "protocols", accuracy_by_protocol(self.accuracy))
        object.__setattr__(self, "seeds", accuracy_by_seed(self.accuracy))
        extra = self.sensitivity if self.sensitivity is not None else self.accuracy.iloc[0:0]
        object.__setattr__(self, "sensitivity_protocols", accuracy_by_protocol(extra))

    @property
    def rehearsal(self) -> bool:
        """Whether these are a rehearsal's results (``grasprepro rehearsal``), from their provenance: any accuracy row,
        timing or simulated policy that rests on a rehearsal's stand-in makes the whole folder one (a results folder
        is one preset's). Accuracy rows of both kinds in one table are an error."""
        flags = set(self.accuracy["prov_rehearsal"])
        if len(flags) > 1:
            raise GraspReproError("accuracy table: rows of a rehearsal's stand-ins and of other datasets mixed "
                                  "(results of two presets in one folder?)")
        timed = not self.timing.empty and bool(self.timing["rehearsal"].any())
        simulated = self.simulation is not None and bool(self.simulation["prov_rehearsal"].any())
        return flags == {True} or timed or simulated

    @property
    def metric(self) -> dict:
        """The rectangle metric every evaluation used (an error if they differ)."""
        settings = set(self.accuracy["metric"])
        if len(settings) != 1:
            raise GraspReproError(f"accuracy table: evaluations used different metrics {sorted(settings)}")
        return json.loads(next(iter(settings)))


def discover_inputs(results: str | Path) -> TableInputs:
    """The inputs under a results folder: accuracy.csv (required), every run's metrics.csv, timing JSONs,
    the simulation summary and the per-image CSVs (each optional)."""
    results = Path(results)
    simulation = results / layout.SIMULATION_SUMMARY.format()
    paired = results / layout.SIMULATION_PAIRED.format()
    per_image = sorted(results.glob(layout.RUN_PER_IMAGE.glob())) + sorted(results.glob(layout.BASELINE_PER_IMAGE.glob()))
    return TableInputs(
        accuracy=results / layout.ACCURACY.format(),
        metrics=tuple(sorted(results.glob(layout.METRICS.glob()))),
        timing=tuple(sorted(results.glob(layout.TIMING.glob()))),
        simulation=simulation if simulation.exists() else None,
        per_image=tuple(per_image),
        simulation_paired=paired if paired.exists() else None,
    )


def load_results(inputs: TableInputs) -> LoadedResults:
    """Load every input named in `inputs`; the accuracy rows split into the headline protocol's and the others'."""
    accuracy = load_accuracy(inputs.accuracy)
    headline = accuracy["protocol_role"] == "headline"
    return LoadedResults(
        accuracy=accuracy[headline].reset_index(drop=True),
        sensitivity=accuracy[~headline].reset_index(drop=True),
        curves=load_training_metrics(inputs.metrics),
        timing=load_timing(inputs.timing),
        simulation=load_simulation(inputs.simulation) if inputs.simulation is not None else None,
        per_image=load_per_image(inputs.per_image),
        simulation_paired=(load_simulation_paired(inputs.simulation_paired)
                           if inputs.simulation_paired is not None else None),
    )
