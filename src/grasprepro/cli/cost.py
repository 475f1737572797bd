"""`grasprepro cost`: a preset's trainings, an estimate of their GPU-hours, and the measured overheads beside it."""

from __future__ import annotations

import argparse

#: The overheads file `grasprepro overheads` wrote from the paper-core rehearsal's job times.
DEFAULT_OVERHEADS = "docs/rehearsal/overheads.json"


def register(subparsers: argparse._SubParsersAction) -> None:
    from grasprepro.timing.cost import ASSUMED_TFLOPS

    p = subparsers.add_parser("cost", help="count a preset's trainings, estimate their GPU-hours from FLOPs, "
                              "and add the overheads measured on a CPU", description=__doc__.splitlines()[0])
    p.add_argument("configs", nargs="+", help="preset files, e.g. config/paper.yaml")
    p.add_argument("--tflops", type=float, default=ASSUMED_TFLOPS,
                   help=f"assumed sustained training throughput in TFLOP/s (default {ASSUMED_TFLOPS}: 40%% of an A100's fp32)")
    p.add_argument("--overheads", default=DEFAULT_OVERHEADS,
                   help=f"per-job overheads (grasprepro overheads; default {DEFAULT_OVERHEADS}); 'none' leaves them out")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.timing.cost import preset_cost
    from grasprepro.timing.overheads import read_overheads
    from grasprepro.workflow import validate_preset
    from grasprepro.yamlfile import read_yaml

    overheads = None if args.overheads == "none" else read_overheads(args.overheads)
    configs = [read_yaml(path, "preset") for path in args.configs]
    for path, config in zip(args.configs, configs):
        validate_preset(config, path)
    costs = [preset_cost(config, args.tflops) for config in configs]
    print(f"{'preset':12s} {'trainings':>9s} {'PFLOP':>9s} {'GPU-hours (est.)':>17s}  per model")
    for cost in costs:
        models = ", ".join(f"{k} {v}" for k, v in sorted(cost.per_model.items()))
        print(f"{cost.preset:12s} {cost.trainings:9d} {cost.training_pflop:9.1f} {cost.gpu_hours:17.1f}  {models}")
    print(f"estimate: training steps only (3 x forward FLOPs per sample) at {args.tflops:g} TFLOP/s sustained; "
          "data loading, validation, evaluation, timing and simulation come on top")
    if overheads is not None:
        print()
        print("\n".join(overhead_lines(configs, costs, overheads, args.overheads, args.tflops)))
    return 0


def overhead_lines(configs, costs, overheads, where: str, tflops: float) -> list[str]:
    """The table of terms per preset (the FLOP estimate first), their sums, and what they leave out."""
    from grasprepro.timing.cost import CPU, GPU, NOT_COUNTED, cost_terms

    provenance = overheads.provenance
    lines = [f"beside the FLOP estimate: overheads per job, image, sample and trial from {where} "
             f"({provenance.get('column', '?')} of the {provenance.get('preset_name', '?')} jobs in "
             f"{provenance.get('jobs_csv', '?')}; {provenance.get('note') or 'no note on the machine'})",
             f"{'preset':12s} {'term':36s} {'count':>10s} {'unit':8s} {'s each':>8s} {'hours':>8s}  {'on':15s} source"]
    for config, cost in zip(configs, costs):
        terms = cost_terms(config, cost, overheads, where, tflops)
        for t in terms:
            each = f"{t.seconds_each:8.4f}" if t.seconds_each < 1 else f"{t.seconds_each:8.1f}"
            lines.append(f"{cost.preset:12s} {t.term:36s} {t.count:10d} {t.unit:8s} {each} {t.hours:8.1f}  {t.runs_on:15s} {t.source}")
        gpu = sum(t.hours for t in terms if t.runs_on == GPU)
        waits = sum(t.hours for t in terms if t.runs_on not in (GPU, CPU))
        cpu = sum(t.hours for t in terms if t.runs_on == CPU)
        lines.append(f"{cost.preset:12s} {'total':36s} {'':10s} {'':8s} {'':8s} {gpu + waits + cpu:8.1f}  "
                     f"GPU jobs {gpu + waits:.1f} (steps {gpu:.1f} + the GPU waiting on data loading {waits:.1f}) "
                     f"+ CPU jobs {cpu:.1f} core-hours")
    lines.append("not counted: " + "; ".join(NOT_COUNTED))
    lines.append("process start, per image and per trial: each job's own clock, its set-up (to its first unit of work) "
                 "apart from its images or trials; each figure's basis and spread: " + where)
    return lines
