"""`grasprepro tables`: Tables 2–5, the figures and the full audit from a preset's result files.

Reads result files only (each carries its provenance); the workflow config is not an input.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from grasprepro.cli._options import add_released_options, released_rows


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `tables` subcommand."""
    p = subparsers.add_parser(
        "tables", help="render Tables 2-5, the figures and the audit (claimed beside reproduced values)"
    )
    p.add_argument("--claims", type=Path, default=Path("paper_tables/claims.yaml"), help="claims file")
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
    from grasprepro import GraspReproError
    from grasprepro.paper.claims import load_claims
    from grasprepro.report.audit.data_backed import as_rehearsal, audit_data_backed
    from grasprepro.report.audit.data_free import audit_data_free, param_counter_from_models
    from grasprepro.report.audit.report import merge_audit_rows, verdict_counts, write_audit
    from grasprepro.report.figures import write_figures
    from grasprepro.report.results import load_results
    from grasprepro.report.tables import write_tables

    if args.n_max < 1:
        raise GraspReproError(f"--n-max must be positive, got {args.n_max}")
    claims = load_claims(args.claims)
    results = load_results(_inputs(args))
    free = audit_data_free(claims, param_counter_from_models(), param_rounding=args.param_rounding, n_max=args.n_max)
    backed = audit_data_backed(claims, results)
    rehearsal = results.rehearsal  # from the results' provenance: a rehearsal's rows say so and get no verdict
    if args.rehearsal and not rehearsal:
        raise GraspReproError("--rehearsal: the preset is a rehearsal, but no result's provenance names a rehearsal's "
                              "stand-in dataset (datasets.<name>.rehearsal: true, written by grasprepro rehearsal)")
    rows = merge_audit_rows(claims, free, as_rehearsal(backed) if rehearsal else backed, released_rows(args, claims))
    tables = write_tables(results, claims, rows, args.out, rehearsal=rehearsal)
    figures = write_figures(results, claims, args.out, rehearsal=rehearsal)
    csv_path, md_path = write_audit(rows, args.out, claims)
    counts = ", ".join(f"{n} {v}" for v, n in verdict_counts(rows).items())
    print(f"tables: {len(tables)} files, figures: {len(figures)} files, audit: {len(rows)} rows ({counts}) "
          f"-> {csv_path}, {md_path}")
    return 0
