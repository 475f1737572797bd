"""`grasprepro audit`: the data-free checks of the paper's claims (and, given their records, the checks of its
released evidence), written as audit.csv and audit.md."""

from __future__ import annotations

import argparse
from pathlib import Path

from grasprepro import GraspReproError
from grasprepro.cli._options import add_released_options, released_rows
from grasprepro.paper.claims import claims_missing_from_text, load_claims
from grasprepro.report.audit.data_free import audit_data_free, param_counter_from_models
from grasprepro.report.audit.report import merge_audit_rows, verdict_counts, write_audit
from grasprepro.report.audit.rows import PARAM_ROUNDING_RULES


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `audit` subcommand."""
    parser = subparsers.add_parser("audit", help="run the data-free checks of the paper's claims")
    parser.add_argument("--out", required=True, type=Path, help="folder for audit.csv and audit.md")
    parser.add_argument("--claims", type=Path, default=Path("paper_tables/claims.yaml"), help="claims file")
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
    claims = load_claims(args.claims)
    if args.paper is not None:
        try:
            text = args.paper.read_text(encoding="utf-8")
        except OSError as error:
            raise GraspReproError(f"{args.paper}: cannot read the paper text ({error.strerror})") from None
        missing = claims_missing_from_text(claims, text)
        if missing:
            raise GraspReproError(f"{args.claims}: source sentence not found in {args.paper} for claim(s) {missing}")
    if args.n_max < 1:
        raise GraspReproError(f"--n-max must be positive, got {args.n_max}")
    rows = audit_data_free(claims, param_counter_from_models(), param_rounding=args.param_rounding, n_max=args.n_max)
    rows = merge_audit_rows(claims, rows, [], released_rows(args, claims))
    csv_path, md_path = write_audit(rows, args.out, claims)
    summary = ", ".join(f"{n} {v}" for v, n in verdict_counts(rows).items() if n)
    print(f"audit: {len(rows)} rows for {len(claims)} claims ({summary}) -> {csv_path}, {md_path}")
    return 0
