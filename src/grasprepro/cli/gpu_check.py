"""`grasprepro gpu-check`: the first step on one CUDA GPU (scripts/gpu-check.sh): rehearsal, timing bench, one epoch
with 0 and 3 loader workers (the GPU's utilisation sampled)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("gpu-check", help="on one CUDA GPU: the preset's rehearsal, the timing bench and one "
                              "timed epoch with 0 and 3 loader workers (the GPU's utilisation sampled), in one report "
                              "(skipped, and said so, without CUDA)",
                              description=__doc__.splitlines()[0])
    p.add_argument("--preset", type=Path, default=Path("config/paper-core.yaml"), help="default config/paper-core.yaml")
    p.add_argument("--out-dir", type=Path, default=Path("gpu-check"), help="the report and its files (default gpu-check/)")
    p.add_argument("--cores", default="all", help="Snakemake's --cores (default all)")
    p.add_argument("--epoch-model", default=None, help="model key of the timed epoch (default: the preset's first GR-AttNet)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the check; exit 1 when a part failed (a part skipped for want of CUDA is no failure)."""
    from grasprepro.plan.gpu_check import FAILED, CheckSettings, cuda_line, probe_cuda, run_check

    cuda = probe_cuda()
    print(cuda_line(cuda).replace("**", ""), flush=True)
    outcomes, path = run_check(CheckSettings(args.preset, args.out_dir, str(args.cores), args.epoch_model), cuda)
    for i, o in enumerate(outcomes, 1):
        print(f"{i}. {o.part.title}: {o.status}" + (f" ({o.detail})" if o.detail else ""))
    print(f"report: {path}")
    return 1 if any(o.status == FAILED for o in outcomes) else 0
