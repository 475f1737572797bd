"""`grasprepro trial-times`: wall seconds per attempt and per grasp trial for each number of objects, and the projected
wall time of a preset's trials (a benchmark: its figures are printed, never asserted)."""

from __future__ import annotations

import argparse
import os


def register(subparsers: argparse._SubParsersAction) -> None:
    from grasprepro.plan.trial_times import TRIALS_CLAIM

    p = subparsers.add_parser("trial-times", help="time grasp trials per number of objects and project a preset's "
                              "simulation time", description=__doc__.splitlines()[0])
    p.add_argument("--objects", type=int, nargs="+", default=[1, 5, 10, 15])
    p.add_argument("--trials", type=int, default=3, help="trials per number of objects")
    p.add_argument("--policy", default="heuristic")
    p.add_argument("--seed", type=int, default=2025)
    p.add_argument("--cores", type=int, default=os.cpu_count() or 1, help="parallel jobs for the projection")
    p.add_argument("--projection-trials", type=int, default=None,
                   help=f"trials per N to project the wall time of (default: claim {TRIALS_CLAIM} of "
                        "paper_tables/claims.yaml)")
    p.add_argument("--json", help="also write the figures to this JSON file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.plan.trial_times import trial_times

    print("\n".join(trial_times(args.objects, args.trials, args.policy, args.seed, args.cores, args.projection_trials,
                                 args.json)))
    return 0
