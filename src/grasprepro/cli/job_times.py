"""`grasprepro job-times`: a workflow run's benchmark files as one CSV per job and one per rule."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("job-times", help="collect a run's benchmark files: seconds per job and per rule",
                              description=__doc__.splitlines()[0])
    p.add_argument("folder", help="the run's benchmark folder, e.g. benchmarks/cpu")
    p.add_argument("--jobs-out", required=True, help="CSV: one row per job")
    p.add_argument("--rules-out", required=True, help="CSV: one row per rule")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.atomic import atomic_path
    from grasprepro.jobtimes import job_times, rule_times

    jobs = job_times(args.folder)
    rules = rule_times(jobs)
    for frame, path in ((jobs, args.jobs_out), (rules, args.rules_out)):
        with atomic_path(path) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.2f")
    print(rules.to_string(index=False, float_format=lambda v: f"{v:.1f}"))
    return 0
