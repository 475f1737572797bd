"""`grasprepro tables`: Tables 2–5, the figures and the full audit from a preset's result files.

Reads result files only (each carries its provenance); the workflow config is not an input.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from grasprepro.cli._options import add_released_options
from grasprepro.layout import CLAIMS_FILE


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `tables` subcommand."""
    p = subparsers.add_parser(
        "tables", help="render Tables 2-5, the figures and the audit (claimed beside reproduced values)"
    )
    p.add_argument("--claims", type=Path, default=Path(CLAIMS_FILE), help="claims file")
    p.add_argument("--results", type=Path, help="results folder: inputs not given explicitly are found under it")
    p.add_argument("--accuracy", type=Path, help="evaluate/accuracy.csv")
    p.add_argument("--per-image", type=Path, nargs="*", help="per-image evaluation CSVs (eval-*.csv; paired tests)")
    p.add_argument("--metrics", type=Path, nargs="*", help="every run's metrics.csv (training curves)")
    p.add_argument("--timing", type=Path, nargs="*", help="timing/<dataset>/<model>.json files")
    p.add_argument("--simulation", type=Path, help="simulation/summary.csv")
    p.add_argument("--simulation-paired", type=Path, help="simulation/paired.csv (paired tests of two CNN policies)")
    p.add_argument("--out", type=Path, required=True,
                   help="output folder: paper_tables/, figures/, audit.csv and audit.md go under it")
    p.add_argument("--param-rounding", choices=("nearest", "truncate"), default="nearest",
                   help="how a printed count such as 2.8M is read (default: nearest)")
    p.add_argument("--n-max", type=int, default=5000, help="largest n the Wilson back-solve tries")
    p.add_argument("--rehearsal", action="store_true",
                   help="the preset is a rehearsal (grasprepro rehearsal): an error unless the results' provenance says "
                        "so too (the provenance decides the labels either way)")
    add_released_options(p)
    p.set_defaults(func=run)


def _inputs(args: argparse.Namespace):
    """The result files: those given, the others found under --results."""
    from grasprepro import GraspReproError
    from grasprepro.report.results import TableInputs, discover_inputs

    if args.results is None and args.accuracy is None:
        raise GraspReproError("give --results or --accuracy (with --per-image, --metrics, --timing, --simulation as needed)")
    found = discover_inputs(args.results) if args.results is not None else TableInputs(accuracy=args.accuracy)
    return TableInputs(
        accuracy=args.accuracy or found.accuracy,
        metrics=tuple(args.metrics) if args.metrics is not None else found.metrics,
        timing=tuple(args.timing) if args.timing is not None else found.timing,
        simulation=args.simulation or found.simulation,
        per_image=tuple(args.per_image) if args.per_image is not None else found.per_image,
        simulation_paired=args.simulation_paired or found.simulation_paired,
    )


def run(args: argparse.Namespace) -> int:
    """Load every input, run the audit, write the tables (their notes from the audit), figures and audit."""
    from grasprepro.report.render import render

    print(render(args.claims, _inputs(args), args.out, args.param_rounding, args.n_max, args.rehearsal,
                 args.released_logs, args.object_list))
    return 0
