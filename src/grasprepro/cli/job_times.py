"""`grasprepro job-times`: a workflow run's benchmark files as one CSV per job, one per stage and one per rule."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("job-times", help="collect a run's benchmark files: seconds per job and per stage",
                              description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+", help="the run's benchmark folders, e.g. benchmarks/cpu benchmarks/data")
    p.add_argument("--clocks", nargs="+", default=None, metavar="FOLDER", help="the run's log folders, e.g. logs/cpu: "
                   "each job's own clock (<stage>/<job>.clock.json) joins its row in --jobs-out")
    p.add_argument("--jobs-out", required=True, help="CSV: one row per job")
    p.add_argument("--stages-out", required=True, help="CSV: one row per stage")
    p.add_argument("--rules-out", help="CSV: one row per workflow rule")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.atomic import atomic_path
    from grasprepro.timing.jobtimes import clock_times, job_times, rule_times, stage_times, with_clocks

    jobs = job_times(args.folders)
    if args.clocks:
        jobs = with_clocks(jobs, clock_times(args.clocks))
    stages = stage_times(jobs)
    outputs = [(jobs, args.jobs_out), (stages, args.stages_out)]
    rules = None if args.rules_out is None else rule_times(jobs)
    if rules is not None:
        outputs.append((rules, args.rules_out))
    for frame, path in outputs:
        with atomic_path(path) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.2f")
    print((stages if rules is None else rules).to_string(index=False, float_format=lambda v: f"{v:.1f}"))
    return 0
