"""`grasprepro time-inference`: time a model's forward pass, full pipeline and the reference-style pipeline.

The workflow times a trained checkpoint on its dataset's own images (``--checkpoint`` and
``--record``, a dataset record). By hand, ``--model-spec`` times an untrained
network (on ``--record`` images, or on image files the bench writes itself). Writes one JSON
file (atomically) with the timings, the targets checked and a provenance block; prints a summary.
"""

from __future__ import annotations

import argparse

from grasprepro import GraspReproError
from grasprepro.cli._options import add_model_options, json_block, model_spec_from_args


def positive_int(option: str, text: str, minimum: int = 1) -> int:
    """An integer option at least `minimum`; anything else is an error naming the option."""
    try:
        value = int(text)
    except ValueError:
        raise GraspReproError(f"{option} must be an integer, got {text!r}") from None
    if value < minimum:
        raise GraspReproError(f"{option} must be >= {minimum}, got {value}")
    return value


def settings_from_args(args: argparse.Namespace):
    """BenchSettings from the parsed command line."""
    from grasprepro.timing.bench import BenchSettings, TimingTargets

    spec = model_spec_from_args(args)
    if args.checkpoint is not None and spec is not None:
        raise GraspReproError("--checkpoint fixes the architecture: drop --model-spec")
    if args.checkpoint is None and spec is None:
        raise GraspReproError("give --checkpoint PATH, or --model-spec JSON for an untrained network")
    targets = None if args.targets_json is None else TimingTargets.from_config(
        json_block(args.targets_json, "--targets-json"), args.claims)
    return BenchSettings(
        spec=spec,
        checkpoint=args.checkpoint,
        dataset=args.record,
        device=args.device,
        dtype=args.dtype,
        size=None if args.size is None else positive_int("--size", args.size, 8),
        crop_size=None if args.crop_size is None else positive_int("--crop-size", args.crop_size, 8),
        repeats=positive_int("--repeats", args.repeats),
        warmup=positive_int("--warmup", args.warmup, 0),
        format=args.format,
        seed=int(args.seed),
        threads=None if args.threads is None else positive_int("--threads", args.threads),
        profile=not args.no_profile,
        fast=not args.no_fast,
        fast_emulated=args.fast_emulated,
        reference=not args.no_reference,
        ceiling_size=positive_int("--ceiling-size", args.ceiling_size, 16),
        label=args.label,
        targets=targets,
        decision=args.precision,
    )


def summary_lines(result: dict) -> list[str]:
    """A short human-readable summary of a bench result."""
    images = result["images"]
    where = images.get("dataset") or images["source"]
    lines = [] if result["valid"] else [
        "INVALID timing, not used by the tables or the audit: " + "; ".join(result["invalid_reasons"])
        + f" (load average {result['load_average_before']:.1f} before, {result['load_average_after']:.1f} after)"]
    where_run = result["provenance"]
    lines += [f"{result['description']} ({where_run['weights'][:19]}) on {where_run['device_name']} ({where_run['device']}, "
             f"{result['threads']} threads, torch {where_run['torch_version']}), crop {result['crop_size']} -> input "
             f"{result['input_size']}x{result['input_size']}, {result['repeats']} repeats, images: {where} "
             f"({images['source']}, {images['shape'][1]}x{images['shape'][0]})",
             f"  GFLOP/forward {result['gflop']:.2f}; forward {_spread(result, 'forward')} "
             f"({result['forward_gflops']:.0f} GFLOP/s, {100 * result['forward_fraction_of_ceiling']:.0f}% of its "
             f"{result['forward_ceiling_gflops']:.0f} GFLOP/s ceiling); pipeline {_spread(result, 'pipeline')} "
             f"(overhead {result['overhead_percent_of_forward']:.1f}% of forward); median [p10-p90]"]
    if "reference_pipeline_ms_median" in result:
        lines.append(f"  re-implemented public evaluation loop {_spread(result, 'reference_pipeline')} "
                     f"(ours {result['speedup_vs_reference']:.2f}x faster)")
    if "fast_pipeline_ms_median" in result:
        lines.append(f"  fast path (bf16, channels_last, fused): forward {_spread(result, 'fast_forward')} "
                     f"({result['fast_forward_gflops']:.0f} GFLOP/s, {100 * result['fast_forward_fraction_of_ceiling']:.0f}% "
                     f"of its {result['fast_forward_ceiling_gflops']:.0f} GFLOP/s ceiling), pipeline "
                     f"{_spread(result, 'fast_pipeline')}, "
                     f"top-grasp agreement with fp32 {100 * result['fast_top_grasp_agreement']:.0f}% "
                     f"({result['fast_top_grasp_images_with_grasps']} of {result['repeats']} images with a grasp)")
    if "fast_skipped" in result:
        lines.append(f"  fast path skipped: {result['fast_skipped']}")
    lines.append("  stages (ms): " + ", ".join(f"{k} {v:.2f}" for k, v in result["stages_ms_median"].items()))
    if result.get("other_processes_cpu_percent") is not None:
        steal = result.get("steal_cpu_percent") or 0.0
        contended = result["other_processes_cpu_percent"] > 10 or steal > 10
        lines.append(f"  other processes used {result['other_processes_cpu_percent']:.0f}% of the CPU during the run, "
                     f"hypervisor steal {steal:.0f}%" + (" (timings taken under contention)" if contended else ""))
    lines.append("  targets: " + (", ".join(f"{k} {v['target']:g}: {v['met']}" for k, v in result["targets"].items())
                                  or "none given (--targets-json)"))
    return lines


def _spread(result: dict, row: str) -> str:
    """A row's median with its p10-p90 spread, in ms."""
    return (f"{result[f'{row}_ms_median']:.1f} ms [{result[f'{row}_ms_p10']:.1f}-{result[f'{row}_ms_p90']:.1f}]")


def run_bench(args: argparse.Namespace) -> int:
    """Run the benchmark, write the JSON, print the summary."""
    from grasprepro.timing.bench import bench, write_json

    result = bench(settings_from_args(args))
    write_json(result, args.out)
    print("\n".join(summary_lines(result)))
    print(f"wrote {args.out}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `bench` subcommand."""
    parser = subparsers.add_parser("time-inference", help="time forward pass, full pipeline and reference pipeline",
                                   description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", default=None, help="time this trained checkpoint (the workflow's way)")
    add_model_options(parser, required=False)
    parser.add_argument("--record", default=None, help="dataset record JSON whose images (and crop) to time on "
                        "(default: synthetic image files written by the bench)")
    parser.add_argument("--device", choices=("cpu", "cuda"), default="cpu")
    parser.add_argument("--dtype", choices=("float32", "bfloat16"), default="float32", help="dtype of the main rows")
    parser.add_argument("--size", default=None, help="untrained network: input side in pixels (default 224)")
    parser.add_argument("--crop-size", default=None, help="untrained network: native crop side (default: the dataset's, "
                        "jacquard the image side, else --size)")
    parser.add_argument("--repeats", default="20", help="timed repeats per row (default 20)")
    parser.add_argument("--warmup", default="3", help="untimed warm-up calls per row (default 3)")
    parser.add_argument("--format", default="cornell", help="a dataset format (grasprepro.data.formats.FORMATS): file types "
                        "and size of the bench-written images (without --record)")
    parser.add_argument("--seed", default="0", help="seed of the bench-written images and the untrained weights")
    parser.add_argument("--threads", default=None, help="torch intra-op threads (default: torch's)")
    parser.add_argument("--targets-json", default=None, help="the config's timing.targets as JSON (needs --claims)")
    parser.add_argument("--claims", default=None, help="paper_tables/claims.yaml: the claim the pipeline target names")
    parser.add_argument("--ceiling-size", default="2048", help="side of the matrix product that measures the GFLOP/s ceiling "
                        "(the convolution beside it: side/8 channels at (side/32)^2 pixels)")
    parser.add_argument("--no-profile", action="store_true", help="skip the per-operator profile")
    parser.add_argument("--no-fast", action="store_true", help="skip the optimised (bf16) path")
    parser.add_argument("--fast-emulated", action="store_true",
                        help="time the bf16 path even where bf16 is emulated (about 20x slower than float32 there)")
    parser.add_argument("--no-reference", action="store_true", help="skip the reference-style pipeline")
    parser.add_argument("--precision", default=None, help="the run's precision decision (results/<preset>/precision.json): "
                        "whether bf16 is native here, for the fast path (default: probed now)")
    parser.add_argument("--label", default=None, help="name written as the JSON's 'model' (the config's model key)")
    parser.add_argument("--out", required=True, help="JSON file to write")
    parser.set_defaults(func=run_bench)
