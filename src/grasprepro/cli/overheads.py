"""`grasprepro overheads`: per-job overheads from a run's job times, the file `grasprepro cost` reads."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    from grasprepro.plan.overheads import COLUMNS

    p = subparsers.add_parser("overheads", help="derive per-job overheads (process start, per image, per trial) "
                              "from a run's job times", description=__doc__.splitlines()[0])
    p.add_argument("jobs_csv", help="the run's jobs CSV with each job's clock (grasprepro job-times --clocks ... --jobs-out)")
    p.add_argument("--preset", required=True, help="the preset that run used, e.g. its rehearsal file "
                   "(grasprepro rehearsal config/paper-core.yaml --out FILE)")
    p.add_argument("--training-timing", default=None, help="a grasprepro time-training JSON: its batch time gives the "
                   "data loading per training sample")
    p.add_argument("--column", choices=COLUMNS, default="cpu_s", help="job seconds to use (default cpu_s: CPU seconds)")
    p.add_argument("--note", default="", help="where and how the run was made (machine, load), kept in the file")
    p.add_argument("--out", required=True, help="JSON to write, e.g. docs/rehearsal/overheads.json")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.plan.overheads import overheads_from_run

    print("\n".join(overheads_from_run(args.jobs_csv, args.preset, args.training_timing, args.column, args.note, args.out)))
    return 0
