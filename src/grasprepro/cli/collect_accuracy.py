"""`grasprepro collect-accuracy`: one CSV of every evaluation summary, provenance columns included."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("collect-accuracy", help="gather evaluation summaries into one accuracy table")
    p.add_argument("summaries", nargs="+", help="eval-*.json files (runs and baselines)")
    p.add_argument("--out", required=True)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.evaluate.accuracy import collect_accuracy

    print(collect_accuracy(args.summaries, args.out))
    return 0
