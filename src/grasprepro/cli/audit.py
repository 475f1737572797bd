"""`grasprepro audit`: the data-free checks of the paper's claims (and, given their records, the checks of its
released evidence), written as audit.csv and audit.md."""

from __future__ import annotations

import argparse
from pathlib import Path

from grasprepro.cli._options import add_released_options
from grasprepro.layout import CLAIMS_FILE
from grasprepro.report.audit.rows import PARAM_ROUNDING_RULES


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `audit` subcommand."""
    parser = subparsers.add_parser("audit", help="run the data-free checks of the paper's claims")
    parser.add_argument("--out", required=True, type=Path, help="folder for audit.csv and audit.md")
    parser.add_argument("--claims", type=Path, default=Path(CLAIMS_FILE), help="claims file")
    parser.add_argument(
        "--paper", type=Path, default=None, help="paper text: if given, every claim's source sentence must occur in it"
    )
    parser.add_argument(
        "--param-rounding", choices=PARAM_ROUNDING_RULES, default="nearest",
        help="how a printed count such as 2.8M is read (default: nearest)",
    )
    parser.add_argument("--n-max", type=int, default=5000, help="largest n the Wilson back-solve tries")
    add_released_options(parser)
    parser.set_defaults(func=run_audit)


def run_audit(args: argparse.Namespace) -> int:
    """Load the claims, run the data-free audit, write it; print a one-line summary."""
    from grasprepro.report.render import render_audit

    print(render_audit(args.claims, args.out, args.paper, args.param_rounding, args.n_max, args.released_logs,
                       args.object_list))
    return 0
