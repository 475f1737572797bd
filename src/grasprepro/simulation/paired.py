"""Paired comparison of two CNN policies on the same scenes (Table 5, paired).

Every trial's scene depends only on (seed, number of objects, trial index)
(:func:`grasprepro.simulation.trials.prepare_world`), never on the policy, so trial i of policy A
and trial i of policy B start from the same objects in the same poses. Per number of objects:

* trial outcomes (the trials CSV's ``success``: the scene was cleared rather than ending in five
  successive failures), paired by trial: the exact McNemar test
  (:func:`grasprepro.metrics.exact_mcnemar_p`) of the trials only A cleared against those only B cleared;
* attempt success stratified by scene: per paired trial a 2×2 table (policy × attempt succeeded or
  failed) from the attempts CSV, combined by the Cochran–Mantel–Haenszel test
  (:func:`grasprepro.metrics.cochran_mantel_haenszel`); strata without a variance (a policy made no
  attempt, or every attempt of both succeeded or failed) are skipped and counted.

The pairs: every two non-heuristic policies; A is the one whose architecture is ``grattnet`` when the
other's is ``grcnn``, else the first by name.
"""

from __future__ import annotations

import itertools

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.layout import RUN
from grasprepro.metrics import cochran_mantel_haenszel, exact_mcnemar_p
from grasprepro.provenance import Provenance
from grasprepro.simulation.policy import HEURISTIC

#: The trial's identity within one policy: its scene.
SCENE_KEY = ["n_objects", "seed", "trial"]
NOT_RUN_NEEDS_TWO = "not run: needs two CNN policies"
PAIRED_COLUMNS = [
    "status", "n_objects", "policy_a", "policy_b", "architecture_a", "architecture_b",
    "trials", "unpaired_trials", "both_cleared", "only_a", "only_b", "neither", "mcnemar_p",
    "attempts_a", "attempts_b", "successes_a", "successes_b",
    "cmh_odds_ratio", "cmh_statistic", "cmh_p", "strata_used", "strata_skipped",
    "prov_synthetic", "train_datasets_a", "train_datasets_b",
]
#: Columns of text and of counts (the rest are p-values, the odds ratio, the statistic and the synthetic flag).
PAIRED_TEXTS = ("status", "policy_a", "policy_b", "architecture_a", "architecture_b", "train_datasets_a", "train_datasets_b")
PAIRED_COUNTS = ("n_objects", "trials", "unpaired_trials", "both_cleared", "only_a", "only_b", "neither",
                 "attempts_a", "attempts_b", "successes_a", "successes_b", "strata_used", "strata_skipped")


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


def scene_tables(attempts_a: pd.DataFrame, attempts_b: pd.DataFrame, scenes: pd.DataFrame) -> list[tuple[int, int, int, int]]:
    """Per scene (a row of `scenes`' SCENE_KEY): (A's successes, A's failures, B's successes, B's failures)."""
    def counts(attempts: pd.DataFrame) -> pd.DataFrame:
        success = attempts["success"].astype(bool)
        return attempts.assign(yes=success, no=~success).groupby(SCENE_KEY)[["yes", "no"]].sum()

    a, b = counts(attempts_a), counts(attempts_b)
    tables = []
    for key in scenes[SCENE_KEY].itertuples(index=False, name=None):
        ya, na = (int(v) for v in a.loc[key]) if key in a.index else (0, 0)
        yb, nb = (int(v) for v in b.loc[key]) if key in b.index else (0, 0)
        tables.append((ya, na, yb, nb))
    return tables


def _rows_of(frame: pd.DataFrame, policy: str, n_objects: int) -> pd.DataFrame:
    """The rows of `policy` with `n_objects` objects."""
    return frame[(frame["policy"] == policy) & (frame["n_objects"] == n_objects)]


def _pair_row(trials: pd.DataFrame, attempts: pd.DataFrame, records: dict[str, dict], pair: tuple[str, str],
              n_objects: int) -> dict:
    """One paired row: policies `pair` at `n_objects`."""
    first, second = pair
    trials_a, trials_b = _rows_of(trials, first, n_objects), _rows_of(trials, second, n_objects)
    attempts_a, attempts_b = _rows_of(attempts, first, n_objects), _rows_of(attempts, second, n_objects)
    scenes = trials_a[SCENE_KEY].merge(trials_b[SCENE_KEY], on=SCENE_KEY)
    cmh = cochran_mantel_haenszel(scene_tables(attempts_a, attempts_b, scenes))
    provenance = [records[p]["provenance"] for p in pair]
    return {
        "status": RUN, "n_objects": int(n_objects), "policy_a": first, "policy_b": second,
        "architecture_a": records[first]["policy_architecture"], "architecture_b": records[second]["policy_architecture"],
        **trial_counts(trials_a, trials_b),
        "attempts_a": len(attempts_a), "attempts_b": len(attempts_b),
        "successes_a": int(attempts_a["success"].astype(bool).sum()),
        "successes_b": int(attempts_b["success"].astype(bool).sum()),
        "cmh_odds_ratio": cmh.odds_ratio, "cmh_statistic": cmh.statistic, "cmh_p": cmh.p,
        "strata_used": cmh.used, "strata_skipped": cmh.skipped,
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
