"""Reading trial CSVs (one or many chunks) and summarising them per policy and number of objects.

The success rate is successful attempts over all attempts; the share of trials that did not fail
is given too. Which denominator the paper's Table 5 intervals rest on is for the audit to say
(its ``t5.sim.*`` rows test each printed interval against the stated trials and back-solve the
number of attempts); nothing here assumes an answer.

The trial is the unit: a trial's attempts are sequential, a failed attempt leaves the scene as it was,
and five successive failures end the trial, so its attempts are not independent trials of a rate. The
per-attempt rate's interval is a bootstrap over trials (:data:`ATTEMPT_CI_METHOD`: whole trials resampled
with all their attempts); the Wilson interval over attempts (:func:`grasprepro.metrics.wilson_interval`)
stays beside it, labelled :data:`WILSON_ATTEMPTS_METHOD`. The share of trials cleared has its Wilson
interval over trials (independent trials). Each row carries the
policy's provenance, read from the chunks' setup JSONs: its architecture (or ``heuristic``), the
checkpoint's sha256, the datasets it was trained on and whether any is synthetic.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.metrics import wilson_interval
from grasprepro.provenance import POLICY_PROV_COLUMNS, RUN_PROV_COLUMNS, Provenance
from grasprepro.simulation.failures import FailureType
from grasprepro.simulation.trials import ATTEMPT_COLUMNS, TRIAL_COLUMNS
from grasprepro.uncertainty import (
    BOOTSTRAP_DRAWS,
    REPORT_SEED,
    WILSON_ATTEMPTS_WORDS,
    bootstrap_ratio_interval,
    wilson_interval_of_count,
)

TRIAL_KEY = ["policy", "n_objects", "seed", "trial"]
#: Columns that hold names or codes (object names such as "000" must not become numbers).
TEXT_COLUMNS = ("policy", "end", "target", "held", "failure_type", "failure_rule", "approach_contacts", "grasp_contacts", "lost")
SUMMARY_COLUMNS = [
    "policy", "n_objects", "trials", "trial_successes", "trial_success_rate", "trial_ci_low", "trial_ci_high",
    "attempts", "successes", "slippage", "occlusion", "recognition", "objects_lost",
    "success_rate", "ci_low", "ci_high", "ci_method", "attempt_ci_lo", "attempt_ci_hi", "attempt_ci_method",
    "policy_architecture", "policy_scale", *POLICY_PROV_COLUMNS, *RUN_PROV_COLUMNS,
]


#: How each interval of the per-attempt success rate is computed (the summary's ``attempt_ci_method`` and
#: ``ci_method`` columns).
ATTEMPT_CI_METHOD = (f"bootstrap over trials (whole trials with their attempts), {BOOTSTRAP_DRAWS:,} draws, seed "
                     f"{REPORT_SEED}, percentile 95%")
WILSON_ATTEMPTS_METHOD = f"Wilson 95% over attempts: {WILSON_ATTEMPTS_WORDS}"
#: The per-attempt rate's interval where every trial has the same rate: a bootstrap over trials has nothing to resample
#: (it would give a zero-width interval), so the trials are read as that many binomial draws of the rate.
SAME_RATE_CI_METHOD = ("Wilson 95% at the trial count (every trial had the same per-attempt rate, so the bootstrap over "
                       "trials has no spread: the rate read as the share of that many trials)")


def attempt_interval(successes: Sequence[float], attempts: Sequence[float]) -> tuple[float, float, str]:
    """The per-attempt success rate's 95% interval with the trial as the unit, and its method: the bootstrap over
    trials (:data:`ATTEMPT_CI_METHOD`), or where every trial has the same rate :data:`SAME_RATE_CI_METHOD`."""
    low, high = bootstrap_ratio_interval(successes, attempts)
    if math.isnan(low) or low != high:
        return low, high, ATTEMPT_CI_METHOD
    trials = len(successes)
    low, high = wilson_interval_of_count(low * trials, trials)
    return low, high, SAME_RATE_CI_METHOD


def attempts_path_for(trials_csv: str | os.PathLike) -> Path:
    """Where the per-attempt CSV of a per-trial CSV goes by default: ``FILE.csv`` → ``FILE.attempts.csv``."""
    path = Path(trials_csv)
    return path.with_name(f"{path.stem}.attempts.csv")


def _read_csv(path: Path, columns: list[str]) -> pd.DataFrame:
    if not path.is_file():
        raise GraspReproError(f"{path}: no such file")
    try:
        frame = pd.read_csv(path, dtype={c: str for c in TEXT_COLUMNS if c in columns}, keep_default_na=False, na_values=[""])
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise GraspReproError(f"{path}: not a readable CSV: {error}") from error
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise GraspReproError(f"{path}: missing column(s) {', '.join(missing)}")
    return frame


def read_results(trial_csvs, attempt_csvs=None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Concatenate per-trial CSVs and their per-attempt CSVs; checks that they agree and hold no trial twice."""
    trial_paths = [Path(p) for p in trial_csvs]
    attempt_paths = [Path(p) for p in attempt_csvs] if attempt_csvs else [attempts_path_for(p) for p in trial_paths]
    if len(attempt_paths) != len(trial_paths):
        raise GraspReproError(f"{len(trial_paths)} trial CSVs but {len(attempt_paths)} attempt CSVs")
    trial_frames, attempt_frames = [], []
    for trial_path, attempt_path in zip(trial_paths, attempt_paths):
        trials = _read_csv(trial_path, TRIAL_COLUMNS).assign(source=str(trial_path))
        attempts = _read_csv(attempt_path, ATTEMPT_COLUMNS)
        counts = attempts.groupby(TRIAL_KEY).size()
        for row in trials.itertuples():
            key = (row.policy, row.n_objects, row.seed, row.trial)
            if counts.get(key, 0) != row.attempts:
                raise GraspReproError(
                    f"{attempt_path}: trial {key} has {counts.get(key, 0)} attempt rows but {trial_path} says {row.attempts}"
                )
        trial_frames.append(trials)
        attempt_frames.append(attempts)
    trials = pd.concat(trial_frames, ignore_index=True)
    duplicated = trials[trials.duplicated(TRIAL_KEY, keep=False)]
    if not duplicated.empty:
        first = duplicated.iloc[0]
        sources = sorted(set(duplicated[(duplicated[TRIAL_KEY] == first[TRIAL_KEY]).all(axis=1)]["source"]))
        raise GraspReproError(
            f"trial (policy={first.policy}, n_objects={first.n_objects}, seed={first.seed}, trial={first.trial}) "
            f"appears more than once, in {', '.join(sources)}: chunks must cover disjoint trial ranges (--first-trial)"
        )
    return pd.concat(attempt_frames, ignore_index=True), trials.drop(columns="source")


def policy_records(setup_paths) -> dict[str, dict]:
    """Per policy name, what its chunks' setup JSONs say about it; chunks that disagree are an error."""
    import json

    records: dict[str, dict] = {}
    keys = ("policy_source", "policy_architecture", "policy_spec", "policy_scale")
    for path in map(Path, setup_paths):
        try:
            setup = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as error:
            raise GraspReproError(f"{path}: cannot read the simulation setup ({error})") from None
        missing = [k for k in ("policy", *keys, "provenance") if k not in setup]
        if missing:
            raise GraspReproError(f"{path}: setup lacks {missing} (written by an older grasprepro?)")
        Provenance.from_dict(setup["provenance"], f"{path}: provenance")  # a malformed block is an error naming the file
        record = {**{k: setup[k] for k in keys}, **_policy_identity(setup["provenance"])}
        known = records.setdefault(setup["policy"], {**record, "provenance": setup["provenance"], "runs": []})
        if {k: known[k] for k in record} != record:
            raise GraspReproError(f"{path}: policy {setup['policy']!r} differs from another chunk's (checkpoint or scale)")
        known["runs"].append(setup["provenance"])
    return records


def _policy_identity(provenance: dict) -> dict:
    """What must agree between chunks of one policy: its weights and their training data (not where each ran)."""
    return {"weights": provenance["weights"], "datasets": provenance["datasets"]}


def _run_columns(runs: list[dict]) -> dict:
    """Where the chunks ran: each column's distinct values, joined (one value when every chunk ran alike)."""
    flats = [Provenance.from_dict(run, "simulation setup: provenance").flat() for run in runs]
    return {column: "; ".join(sorted({str(flat[column] or "") for flat in flats})) for column in RUN_PROV_COLUMNS}


def _policy_columns(record: dict | None) -> dict:
    if record is None:
        raise GraspReproError("a policy in the trial CSVs has no setup JSON among --setups")
    flat = Provenance.from_dict(record["provenance"], "simulation setup: provenance").flat(splits=False)
    return {"policy_architecture": record["policy_architecture"], "policy_scale": record["policy_scale"] or "",
            **{column: flat[column] for column in POLICY_PROV_COLUMNS}, **_run_columns(record.get("runs") or [])}


def summarise(trials: pd.DataFrame, attempts: pd.DataFrame, records: dict[str, dict]) -> pd.DataFrame:
    """One row per (policy, n_objects): counts, failure types, success rates and their Wilson 95% intervals,
    and the policy's provenance from `records` (:func:`policy_records`)."""
    rows = []
    for (policy, n_objects), group in trials.groupby(["policy", "n_objects"], sort=True):
        tries = attempts[(attempts["policy"] == policy) & (attempts["n_objects"] == n_objects)]
        n_attempts, n_success = len(tries), int(tries["success"].astype(bool).sum())
        n_trials, trial_success = len(group), int(group["success"].astype(bool).sum())
        trial_low, trial_high = wilson_interval(trial_success, n_trials)
        low, high = wilson_interval(n_success, n_attempts) if n_attempts else (float("nan"), float("nan"))
        if int(group["attempts"].sum()) != n_attempts or int(group["successes"].sum()) != n_success:
            raise GraspReproError(f"policy {policy!r}, {n_objects} object(s): the trials count {int(group['attempts'].sum())} "
                                  f"attempts and {int(group['successes'].sum())} successes, the attempt rows "
                                  f"{n_attempts} and {n_success}")
        boot_low, boot_high, boot_method = attempt_interval(group["successes"].to_numpy(), group["attempts"].to_numpy())
        kinds = tries["failure_type"].fillna("").value_counts()
        rows.append({
            "policy": policy, "n_objects": int(n_objects), "trials": n_trials, "trial_successes": trial_success,
            "trial_success_rate": trial_success / n_trials, "trial_ci_low": trial_low, "trial_ci_high": trial_high,
            "attempts": n_attempts, "successes": n_success,
            **{kind.value: int(kinds.get(kind.value, 0)) for kind in FailureType},
            "objects_lost": int(group["objects_lost"].sum()),
            "success_rate": n_success / n_attempts if n_attempts else float("nan"), "ci_low": low, "ci_high": high,
            "ci_method": WILSON_ATTEMPTS_METHOD, "attempt_ci_lo": boot_low, "attempt_ci_hi": boot_high,
            "attempt_ci_method": boot_method,
            **_policy_columns(records.get(policy)),
        })
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)



def write_summary(trial_csvs, attempt_csvs, setups, out: str | os.PathLike, figure_dir: str | os.PathLike | None = None) -> str:
    """``grasprepro simulate-summary``: the summary of the chunks' trials (:func:`summarise`) written to `out`, and with
    `figure_dir` one scene figure per policy and number of objects
    (:func:`grasprepro.simulation.figure.first_trial_figures`); returns the summary as text."""
    from grasprepro.atomic import atomic_path

    attempts, trials = read_results(trial_csvs, attempt_csvs)
    records = policy_records(setups)
    summary = summarise(trials, attempts, records)
    if figure_dir:
        from grasprepro.simulation.figure import first_trial_figures  # matplotlib: only when figures are asked for

        first_trial_figures(trials, attempts, records, figure_dir)
    with atomic_path(out) as tmp:
        summary.to_csv(tmp, index=False)
    return summary.to_string(index=False)
