"""Paired comparison of two CNN policies on the same scenes (Table 5, paired).

Every trial's scene depends only on (seed, number of objects, trial index)
(:func:`grasprepro.simulation.trials.prepare_world`), never on the policy, so trial i of policy A
and trial i of policy B start from the same objects in the same poses. Per number of objects:

* trial outcomes (the trials CSV's ``success``: the scene was cleared rather than ending in five
  successive failures), the trial as the unit, paired by scene: the exact McNemar test
  (:func:`grasprepro.metrics.exact_mcnemar_p`) of the trials only A cleared against those only B cleared;
* each scene's success share (its trial's successful attempts over its attempts), the scene as the unit:
  the paired sign-flip test of the per-scene differences A - B (:func:`grasprepro.uncertainty.sign_flip_test`),
  their mean with a bootstrap interval over scenes. A scene where either policy made no attempt is skipped
  and counted.

A trial's attempts are not independent (they are sequential on one scene, a failed attempt leaves it as
it was, five successive failures end the trial), so no test here counts attempts as units.

The pairs: every two non-heuristic policies; A is the one whose architecture is ``grattnet`` when the
other's is ``grcnn``, else the first by name.
"""

from __future__ import annotations

import itertools
import os

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.layout import RUN
from grasprepro.metrics import exact_mcnemar_p
from grasprepro.provenance import Provenance
from grasprepro.simulation.policy import HEURISTIC
from grasprepro.uncertainty import BOOTSTRAP_DRAWS, REPORT_SEED, bootstrap_mean_interval, sign_flip_test

#: The trial's identity within one policy: its scene.
SCENE_KEY = ["n_objects", "seed", "trial"]
NOT_RUN_NEEDS_TWO = "not run: needs two CNN policies"
PAIRED_COLUMNS = [
    "status", "n_objects", "policy_a", "policy_b", "architecture_a", "architecture_b",
    "trials", "unpaired_trials", "both_cleared", "only_a", "only_b", "neither", "mcnemar_p",
    "attempts_a", "attempts_b", "successes_a", "successes_b",
    "scenes", "scenes_skipped", "scenes_nonzero", "scene_difference_pct", "scene_ci95_lo", "scene_ci95_hi",
    "scene_interval_method", "scene_p", "scene_p_mc_error", "scene_test",
    "prov_synthetic", "train_datasets_a", "train_datasets_b",
]
#: Columns of text, of counts, of p-values and of other numbers (the rest: the synthetic flag).
PAIRED_TEXTS = ("status", "policy_a", "policy_b", "architecture_a", "architecture_b", "scene_interval_method",
                "scene_test", "train_datasets_a", "train_datasets_b")
PAIRED_COUNTS = ("n_objects", "trials", "unpaired_trials", "both_cleared", "only_a", "only_b", "neither",
                 "attempts_a", "attempts_b", "successes_a", "successes_b", "scenes", "scenes_skipped", "scenes_nonzero")
PAIRED_P_VALUES = ("mcnemar_p", "scene_p")
PAIRED_NUMBERS = ("scene_difference_pct", "scene_ci95_lo", "scene_ci95_hi", "scene_p_mc_error")
SCENE_INTERVAL_METHOD = f"bootstrap over scenes, {BOOTSTRAP_DRAWS:,} draws, seed {REPORT_SEED}, percentile 95%"


def policy_pairs(records: dict[str, dict]) -> list[tuple[str, str]]:
    """Every two CNN policies (those whose architecture is not the heuristic), as (A, B)."""
    cnn = sorted(p for p, r in records.items() if r["policy_architecture"] != HEURISTIC)
    pairs = []
    for first, second in itertools.combinations(cnn, 2):
        swap = (records[first]["policy_architecture"], records[second]["policy_architecture"]) == ("grcnn", "grattnet")
        pairs.append((second, first) if swap else (first, second))
    return pairs


def trial_counts(trials_a: pd.DataFrame, trials_b: pd.DataFrame) -> dict:
    """Trials paired by scene and their 2×2 of cleared / not cleared, with the exact McNemar p."""
    merged = trials_a[SCENE_KEY + ["success"]].merge(trials_b[SCENE_KEY + ["success"]], on=SCENE_KEY, suffixes=("_a", "_b"))
    a, b = merged["success_a"].astype(bool), merged["success_b"].astype(bool)
    only_a, only_b = int((a & ~b).sum()), int((~a & b).sum())
    return {"trials": len(merged), "unpaired_trials": len(trials_a) + len(trials_b) - 2 * len(merged),
            "both_cleared": int((a & b).sum()), "only_a": only_a, "only_b": only_b, "neither": int((~a & ~b).sum()),
            "mcnemar_p": exact_mcnemar_p(only_a, only_b) if len(merged) else float("nan")}


def scene_shares(trials_a: pd.DataFrame, trials_b: pd.DataFrame) -> dict:
    """Per scene both policies ran: A's share of successful attempts minus B's (percentage points), its sign-flip
    test and bootstrap interval over scenes; scenes where either made no attempt are skipped and counted."""
    columns = SCENE_KEY + ["attempts", "successes"]
    merged = trials_a[columns].merge(trials_b[columns], on=SCENE_KEY, suffixes=("_a", "_b"))
    usable = (merged["attempts_a"] > 0) & (merged["attempts_b"] > 0)
    kept = merged[usable]
    differences = 100.0 * (kept["successes_a"] / kept["attempts_a"] - kept["successes_b"] / kept["attempts_b"])
    if kept.empty:
        return {"scenes": 0, "scenes_skipped": int((~usable).sum()), "scenes_nonzero": 0,
                "scene_difference_pct": float("nan"), "scene_ci95_lo": float("nan"), "scene_ci95_hi": float("nan"),
                "scene_interval_method": SCENE_INTERVAL_METHOD, "scene_p": float("nan"),
                "scene_p_mc_error": float("nan"), "scene_test": "no scene with attempts of both policies"}
    test = sign_flip_test(differences.to_numpy())
    lo, hi = bootstrap_mean_interval(differences.to_numpy())
    return {"scenes": len(kept), "scenes_skipped": int((~usable).sum()), "scenes_nonzero": test.nonzero,
            "scene_difference_pct": float(differences.mean()), "scene_ci95_lo": lo, "scene_ci95_hi": hi,
            "scene_interval_method": SCENE_INTERVAL_METHOD, "scene_p": test.p, "scene_p_mc_error": test.mc_error,
            "scene_test": test.describe()}


def _rows_of(frame: pd.DataFrame, policy: str, n_objects: int) -> pd.DataFrame:
    """The rows of `policy` with `n_objects` objects."""
    return frame[(frame["policy"] == policy) & (frame["n_objects"] == n_objects)]


def _pair_row(trials: pd.DataFrame, attempts: pd.DataFrame, records: dict[str, dict], pair: tuple[str, str],
              n_objects: int) -> dict:
    """One paired row: policies `pair` at `n_objects`."""
    first, second = pair
    trials_a, trials_b = _rows_of(trials, first, n_objects), _rows_of(trials, second, n_objects)
    attempts_a, attempts_b = _rows_of(attempts, first, n_objects), _rows_of(attempts, second, n_objects)
    provenance = [records[p]["provenance"] for p in pair]
    return {
        "status": RUN, "n_objects": int(n_objects), "policy_a": first, "policy_b": second,
        "architecture_a": records[first]["policy_architecture"], "architecture_b": records[second]["policy_architecture"],
        **trial_counts(trials_a, trials_b),
        "attempts_a": len(attempts_a), "attempts_b": len(attempts_b),
        "successes_a": int(attempts_a["success"].astype(bool).sum()),
        "successes_b": int(attempts_b["success"].astype(bool).sum()),
        **scene_shares(trials_a, trials_b),
        "prov_synthetic": any(Provenance.from_dict(p, f"policy {name}: provenance").flat()["prov_synthetic"]
                              for name, p in zip(pair, provenance)),
        "train_datasets_a": _trained_on(provenance[0]), "train_datasets_b": _trained_on(provenance[1]),
    }


def _shared_objects(trials: pd.DataFrame, pair: tuple[str, str]) -> list[int]:
    """The numbers of objects both policies of `pair` ran."""
    ran = [set(trials.loc[trials["policy"] == p, "n_objects"]) for p in pair]
    return sorted(int(n) for n in ran[0] & ran[1])


def _trained_on(provenance: dict) -> str:
    return "; ".join(f"{d['name']}[{d['source']}]" for d in provenance["datasets"] if d["role"] == "train")


def paired_results(trials: pd.DataFrame, attempts: pd.DataFrame, records: dict[str, dict]) -> pd.DataFrame:
    """One row per CNN policy pair and number of objects; a single 'not run' row when fewer than two CNN policies ran."""
    missing = sorted(set(trials["policy"]) - set(records))
    if missing:
        raise GraspReproError(f"policy(ies) {missing} in the trial CSVs have no setup JSON among the setups")
    pairs = policy_pairs({p: r for p, r in records.items() if p in set(trials["policy"])})
    rows = [_pair_row(trials, attempts, records, pair, n) for pair in pairs for n in _shared_objects(trials, pair)]
    if not pairs:
        rows = [{"status": NOT_RUN_NEEDS_TWO}]
    return pd.DataFrame(rows, columns=PAIRED_COLUMNS)


def paired_files(trial_csvs, attempt_csvs=None, setups=None) -> pd.DataFrame:
    """:func:`paired_results` over chunk CSVs and their setup JSONs (read as :mod:`summary` reads them)."""
    from grasprepro.simulation.summary import policy_records, read_results

    attempts, trials = read_results(trial_csvs, attempt_csvs)
    return paired_results(trials, attempts, policy_records(setups or []))


def write_paired(trial_csvs, attempt_csvs, setups, out: str | os.PathLike) -> str:
    """``grasprepro simulate-paired``: the paired tests of the chunks (:func:`paired_files`) written to `out`; returns
    them as text."""
    from grasprepro.atomic import atomic_path

    paired = paired_files(trial_csvs, attempt_csvs, setups)
    with atomic_path(out) as tmp:
        paired.to_csv(tmp, index=False)
    return paired.to_string(index=False)
