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
    p.add_argument("--rules-out", help="CSV: one row per workflow rule (needs --preset)")
    p.add_argument("--preset", default=None, help="the preset the run used (its job table tells each file's rule)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.plan.jobtimes import write_job_times

    print(write_job_times(args.folders, args.clocks, args.jobs_out, args.stages_out, args.rules_out, args.preset))
    return 0
