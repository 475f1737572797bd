"""`grasprepro simulate-paired`: paired tests of every two CNN policies on the same simulated scenes."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `simulate-paired` subcommand."""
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
    paired.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handler of `grasprepro simulate-paired`."""
    from grasprepro.simulation.paired import write_paired

    print(write_paired(args.inputs, args.attempts, args.setups, args.out))
    return 0
