"""`grasprepro simulate`: seeded PyBullet UR5 grasp trials, one chunk of a policy's trials (the paper's Table 5)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path, write_text_atomic


def register(subparsers) -> None:
    """Add the `simulate` subcommand."""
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



def _positive(name: str, value: int) -> None:
    if value < 1:
        raise GraspReproError(f"{name} must be at least 1, got {value}")


def run_simulate(args: argparse.Namespace) -> int:
    """Handler of `grasprepro simulate`."""
    from grasprepro.data.scene import Camera
    from grasprepro.machine import jobclock
    from grasprepro.simulation.environment import setup_record
    from grasprepro.simulation.execute import ExecutionConfig
    from grasprepro.simulation.policy import describe_policy, make_policy, policy_provenance
    from grasprepro.simulation.summary import attempts_path_for
    from grasprepro.simulation.trials import run_trials

    _positive("--objects", args.objects)
    _positive("--trials", args.trials)
    if args.first_trial < 0:
        raise GraspReproError(f"--first-trial must be 0 or more, got {args.first_trial}")
    policy = make_policy(args.policy, args.policy_scale)
    camera, config = Camera(), ExecutionConfig()
    name = args.policy_name or args.policy
    jobclock.mark(jobclock.SET_UP)
    attempts, trials = run_trials(args.objects, args.trials, policy, args.seed, policy_name=name,
                                  first_trial=args.first_trial, camera=camera, config=config)
    jobclock.mark("trials", args.trials, "trial")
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
        from grasprepro.simulation.figure import trial_scene_figure  # here: matplotlib costs a chunk 0.7 s to import

        trial_scene_figure(args.objects, args.seed, args.first_trial, policy, args.figure)
    with atomic_path(out) as tmp:
        trials.to_csv(tmp, index=False)
    print(f"{len(trials)} trials, {len(attempts)} attempts, {int(attempts['success'].sum())} successful -> {out}")
    return 0
