"""`grasprepro cost`: a preset's trainings, an estimate of their GPU-hours, and the measured overheads beside it."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    from grasprepro.models.flops import ASSUMED_TFLOPS
    from grasprepro.plan.cost import DEFAULT_OVERHEADS

    p = subparsers.add_parser("cost", help="count a preset's trainings, estimate their GPU-hours from FLOPs, "
                              "and add the overheads measured on a CPU", description=__doc__.splitlines()[0])
    p.add_argument("configs", nargs="+", help="preset files, e.g. config/paper.yaml")
    p.add_argument("--tflops", type=float, default=ASSUMED_TFLOPS,
                   help=f"assumed sustained training throughput in TFLOP/s (default {ASSUMED_TFLOPS}: 40%% of an A100's fp32)")
    p.add_argument("--overheads", default=DEFAULT_OVERHEADS,
                   help=f"per-job overheads (grasprepro overheads; default {DEFAULT_OVERHEADS}); 'none' leaves them out")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.plan.cost import cost_report

    print("\n".join(cost_report(args.configs, args.tflops, None if args.overheads == "none" else args.overheads)))
    return 0
