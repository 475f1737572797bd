"""`grasprepro rehearsal`: a preset's rehearsal (the same DAG on synthetic stand-ins, at minimal budgets)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `rehearsal` subcommand."""
    p = subparsers.add_parser(
        "rehearsal", help="write a preset's rehearsal: its DAG on synthetic stand-ins at minimal budgets, real width",
        description=__doc__.splitlines()[0])
    p.add_argument("preset", type=Path, help="preset file, e.g. config/paper-core.yaml")
    p.add_argument("--out", type=Path, required=True, help="the rehearsal preset to write, e.g. rehearsal/paper-core.yaml")
    p.add_argument("--device", choices=("cpu", "cuda"), default="cpu",
                   help="cuda: timing on CUDA and the trainings' GPU request kept (default cpu: no GPU asked for)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the rehearsal and say what changed."""
    from grasprepro.plan.rehearsal import write_rehearsal

    rehearsal = write_rehearsal(args.preset, args.out, args.device)
    print(f"rehearsal: {args.out} (preset {rehearsal.config['preset']}), {len(rehearsal.changes)} changes:")
    for line in rehearsal.changes:
        print(f"  - {line}")
    return 0
