"""`grasprepro simulate-summary`: one row per policy and number of objects from the trial chunks, with Wilson intervals."""

from __future__ import annotations

import argparse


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


def run(args: argparse.Namespace) -> int:
    """Handler of `grasprepro simulate-summary`."""
    from grasprepro.simulation.summary import write_summary

    print(write_summary(args.inputs, args.attempts, args.setups, args.out, args.figure_dir))
    return 0
