"""`grasprepro overheads`: per-job overheads from a run's job times, the file `grasprepro cost` reads."""

from __future__ import annotations

import argparse
import shlex


def register(subparsers: argparse._SubParsersAction) -> None:
    from grasprepro.timing.overheads import COLUMNS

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


def command_line(args: argparse.Namespace) -> str:
    """The command that writes this file again (what the file records as written_by)."""
    words = ["grasprepro", "overheads", args.jobs_csv, "--preset", args.preset]
    if args.training_timing:
        words += ["--training-timing", args.training_timing]
    words += ["--column", args.column] + (["--note", args.note] if args.note else []) + ["--out", args.out]
    return shlex.join(words)


def run(args: argparse.Namespace) -> int:
    import dataclasses
    import json

    import pandas as pd

    from grasprepro.timing.overheads import derive_overheads, loading_from_training_timing, write_overheads
    from grasprepro.yamlfile import read_yaml

    config = read_yaml(args.preset, "preset")
    loading = None
    if args.training_timing:
        with open(args.training_timing, encoding="utf-8") as handle:
            loading = loading_from_training_timing(json.load(handle), args.training_timing)
    overheads = derive_overheads(pd.read_csv(args.jobs_csv), config, args.column, loading)
    provenance = {"written_by": command_line(args), "jobs_csv": args.jobs_csv, "preset": args.preset, "preset_name": config.get("preset"),
                  "training_timing": args.training_timing, "column": args.column, "note": args.note}
    overheads = dataclasses.replace(overheads, provenance=provenance)
    write_overheads(overheads, args.out)
    print("process start: " + ", ".join(f"{k} {f.seconds:.2f} s ({f.jobs} jobs)" for k, f in overheads.process_start.items()))
    for title, figures in (("evaluation", overheads.evaluation_image), ("centre baseline", overheads.baseline_image)):
        print(f"{title} per image: " + ", ".join(f"{k} {f.seconds:.2f} s ({f.jobs} jobs)" for k, f in figures.items()))
    for policy, by_n in overheads.trial.items():
        print(f"simulation per trial, {policy}: " + ", ".join(f"{n} objects {f.seconds:.2f} s" for n, f in by_n.items()))
    if loading is not None:
        print(f"data loading per training sample {loading.seconds * 1000:.2f} ms ({loading.source})")
    print(f"wrote {args.out}")
    return 0
