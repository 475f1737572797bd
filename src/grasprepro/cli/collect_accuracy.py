"""`grasprepro collect-accuracy`: one CSV of every evaluation summary, provenance columns included."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("collect-accuracy", help="gather evaluation summaries into one accuracy table")
    p.add_argument("summaries", nargs="+", help="eval-*.json files (runs and baselines)")
    p.add_argument("--out", required=True)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import pandas as pd

    from grasprepro.atomic import atomic_path
    from grasprepro.evaluate.summary import load_summary
    from grasprepro.report.results import ACCURACY_COLUMNS, accuracy_rows

    rows = []
    for path in args.summaries:
        rows += accuracy_rows(load_summary(path), path)
    frame = pd.DataFrame(rows, columns=list(ACCURACY_COLUMNS))
    with atomic_path(args.out) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.6g")
    print(f"{len(frame)} rows from {len(args.summaries)} summaries")
    return 0
