"""`grasprepro simulate` and `grasprepro simulate-summary`: PyBullet UR5 grasp trials (the paper's Table 5)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path, write_text_atomic


def register(subparsers) -> None:
    """Add the `simulate` and `simulate-summary` subcommands."""
    run = subparsers.add_parser(
        "simulate", help="run seeded PyBullet grasp trials and write per-trial and per-attempt CSVs",
        description="Run seeded UR5 grasp trials in PyBullet (DIRECT mode). Writes one row per trial to --out, "
        "one row per attempt to --attempts-out (default FILE.attempts.csv) and the camera, robot and motion "
        "settings to --setup-out (default FILE.setup.json).",
    )
    run.add_argument("--objects", type=int, required=True, help="objects dropped per trial")
    run.add_argument("--trials", type=int, required=True, help="number of trials")
    run.add_argument("--policy", required=True, help="'heuristic' or the path of a trained checkpoint")
    run.add_argument("--seed", type=int, required=True,
                     help="seed of the run; chunks of one run share it (each trial is seeded by seed and its index)")
    run.add_argument("--policy-scale", choices=("metric", "pixels"), default="metric",
                     help="CNN policy: crop the frame to the training crop's size in metres (metric) or pixels")
    run.add_argument("--policy-name", help="name written in the CSVs (default: --policy), e.g. the model's config key")
    run.add_argument("--first-trial", type=int, default=0, help="index of the first trial (default 0)")
    run.add_argument("--out", required=True, help="per-trial CSV")
    run.add_argument("--attempts-out", help="per-attempt CSV (default: FILE.attempts.csv beside --out)")
    run.add_argument("--setup-out", help="JSON of camera intrinsics/extrinsics, robot and motion settings (default: FILE.setup.json)")
    run.add_argument("--figure", help="also write a PNG of the first trial's scene with its predicted grasp")
    run.set_defaults(func=run_simulate)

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
    summary.set_defaults(func=run_summary)

    paired = subparsers.add_parser(
        "simulate-paired", help="paired tests of every two CNN policies on the same scenes",
        description="Per pair of CNN policies and number of objects: trials paired by scene (exact McNemar test of "
        "cleared scenes) and attempts stratified by scene (Cochran-Mantel-Haenszel test); one 'not run' row when "
        "fewer than two CNN policies ran.",
    )
    paired.add_argument("--inputs", nargs="+", required=True, help="per-trial CSVs written by `grasprepro simulate`")
    paired.add_argument("--attempts", nargs="+", help="their per-attempt CSVs, in the same order (default: FILE.attempts.csv)")
    paired.add_argument("--setups", nargs="+", required=True, help="the setup JSONs of the chunks")
    paired.add_argument("--out", required=True, help="paired CSV")
    paired.set_defaults(func=run_paired)


def _positive(name: str, value: int) -> None:
    if value < 1:
        raise GraspReproError(f"{name} must be at least 1, got {value}")


def run_simulate(args: argparse.Namespace) -> int:
    """Handler of `grasprepro simulate`."""
    from grasprepro.simulation.environment import setup_record
    from grasprepro.simulation.execute import ExecutionConfig
    from grasprepro.simulation.figure import trial_scene_figure
    from grasprepro.simulation.policy import describe_policy, make_policy, policy_provenance
    from grasprepro.simulation.scene import Camera
    from grasprepro.simulation.summary import attempts_path_for
    from grasprepro.simulation.trials import run_trials

    _positive("--objects", args.objects)
    _positive("--trials", args.trials)
    if args.first_trial < 0:
        raise GraspReproError(f"--first-trial must be 0 or more, got {args.first_trial}")
    policy = make_policy(args.policy, args.policy_scale)
    camera, config = Camera(), ExecutionConfig()
    name = args.policy_name or args.policy
    attempts, trials = run_trials(args.objects, args.trials, policy, args.seed, policy_name=name,
                                  first_trial=args.first_trial, camera=camera, config=config)
    out = Path(args.out)
    attempts_out = Path(args.attempts_out) if args.attempts_out else attempts_path_for(out)
    setup_out = Path(args.setup_out) if args.setup_out else out.with_name(f"{out.stem}.setup.json")
    with atomic_path(attempts_out) as tmp:
        attempts.to_csv(tmp, index=False)
    setup = {"policy": name, "policy_source": args.policy, **describe_policy(args.policy, args.policy_scale),
             "provenance": policy_provenance(args.policy).as_dict(),
             "objects": args.objects, "seed": args.seed, "first_trial": args.first_trial, "trials": args.trials,
             **setup_record(camera, config)}
    write_text_atomic(setup_out, json.dumps(setup, indent=2) + "\n")
    if args.figure:
        trial_scene_figure(args.objects, args.seed, args.first_trial, policy, args.figure)
    with atomic_path(out) as tmp:
        trials.to_csv(tmp, index=False)
    print(f"{len(trials)} trials, {len(attempts)} attempts, {int(attempts['success'].sum())} successful -> {out}")
    return 0


def _figure_name(policy: str, n_objects: int) -> str:
    return f"{policy}_n{int(n_objects)}.png"


def run_summary(args: argparse.Namespace) -> int:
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


def run_paired(args: argparse.Namespace) -> int:
    """Handler of `grasprepro simulate-paired`."""
    from grasprepro.simulation.paired import paired_files

    paired = paired_files(args.inputs, args.attempts, args.setups)
    with atomic_path(args.out) as tmp:
        paired.to_csv(tmp, index=False)
    print(paired.to_string(index=False))
    return 0
