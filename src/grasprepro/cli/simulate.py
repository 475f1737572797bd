"""`grasprepro simulate`: seeded PyBullet UR5 grasp trials, one chunk of a policy's trials (the paper's Table 5)."""

from __future__ import annotations

import argparse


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


def run_simulate(args: argparse.Namespace) -> int:
    """Handler of `grasprepro simulate`."""
    from grasprepro.simulation.chunk import simulate_chunk

    print(simulate_chunk(args.objects, args.trials, args.policy, args.seed, args.out, args.policy_scale,
                         args.policy_name, args.first_trial, args.attempts_out, args.setup_out, args.figure))
    return 0
