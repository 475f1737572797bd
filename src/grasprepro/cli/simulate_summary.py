"""`grasprepro simulate-summary`: one row per policy and number of objects from the trial chunks, with Wilson intervals."""

from __future__ import annotations

import argparse
from pathlib import Path

from grasprepro.atomic import atomic_path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `simulate-summary` subcommand."""
    summary = subparsers.add_parser(
        "simulate-summary", help="combine trial CSVs into a summary per number of objects",
        description="Combine per-trial CSVs (and the per-attempt CSVs beside them) into one row per policy and "
        "number of objects, with Wilson 95%% intervals; optionally one PNG per number of objects.",
    )
    summary.add_argument("--inputs", nargs="+", required=True, help="per-trial CSVs written by `grasprepro simulate`")
    summary.add_argument("--attempts", nargs="+", help="their per-attempt CSVs, in the same order (default: FILE.attempts.csv)")
    summary.add_argument("--out", required=True, help="summary CSV")
    summary.add_argument("--setups", nargs="+", required=True,
                         help="the setup JSONs of the chunks (policy, its checkpoint, scale and provenance)")
    summary.add_argument("--figure-dir", help="write <policy>_n<N>.png per policy and N: the first listed trial's scene")
    summary.set_defaults(func=run)


def _figure_name(policy: str, n_objects: int) -> str:
    return f"{policy}_n{int(n_objects)}.png"


def run(args: argparse.Namespace) -> int:
    """Handler of `grasprepro simulate-summary`."""
    from grasprepro.simulation.figure import trial_scene_figure
    from grasprepro.simulation.policy import make_policy
    from grasprepro.simulation.summary import policy_records, read_results, summarise

    attempts, trials = read_results(args.inputs, args.attempts)
    records = policy_records(args.setups)
    summary = summarise(trials, attempts, records)
    if args.figure_dir:
        for policy_name, group in trials.groupby("policy", sort=True):
            setup = records[policy_name]
            policy = make_policy(setup["policy_source"], setup.get("policy_scale") or "metric")
            for n_objects, rows in group.groupby("n_objects", sort=True):
                first = rows.iloc[0]
                outcome = attempts[
                    (attempts["policy"] == policy_name) & (attempts["n_objects"] == n_objects)
                    & (attempts["seed"] == first.seed) & (attempts["trial"] == first.trial) & (attempts["attempt"] == 1)
                ].iloc[0]
                result = "success" if outcome["success"] else f"failed: {outcome['failure_type']} ({outcome['failure_rule']})"
                title = f"{policy_name}, {n_objects} objects (seed {first.seed}, trial {first.trial}): first attempt {result}"
                trial_scene_figure(int(n_objects), int(first.seed), int(first.trial), policy,
                                   Path(args.figure_dir) / _figure_name(policy_name, n_objects), title)
    with atomic_path(args.out) as tmp:
        summary.to_csv(tmp, index=False)
    print(summary.to_string(index=False))
    return 0
