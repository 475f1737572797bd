"""`grasprepro agreement`: do two per-image verdict files agree, image by image?"""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("agreement", help="compare grasprepro's per-image verdicts with another code's",
                              description=__doc__.splitlines()[0])
    p.add_argument("--ours", required=True, help="per-image CSV of `grasprepro evaluate`")
    p.add_argument("--theirs", required=True, help="CSV with image_id and a True/False verdict column")
    p.add_argument("--their-column", required=True, help="the verdict column of --theirs")
    p.add_argument("--out", help="CSV of both verdicts per image and protocol")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.evaluate.agreement import agreement_report

    print(agreement_report(args.ours, args.theirs, args.their_column, args.out))
    return 0
