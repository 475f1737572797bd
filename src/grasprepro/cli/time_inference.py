"""`grasprepro time-inference`: time a model's forward pass, full pipeline and the reference-style pipeline.

The workflow times a trained checkpoint on its dataset's own images (``--checkpoint`` and
``--record``, a dataset record). By hand, ``--model-spec`` times an untrained
network (on ``--record`` images, or on image files the bench writes itself). Writes one JSON
file (atomically) with the timings, the targets checked and a provenance block; prints a summary.
"""

from __future__ import annotations

import argparse

from grasprepro.cli._options import add_model_options, json_block, model_spec_from_args


def run_bench(args: argparse.Namespace) -> int:
    """Run the benchmark, write the JSON, print the summary."""
    from grasprepro.timing.inference import bench_settings, time_inference

    settings = bench_settings(args.checkpoint, model_spec_from_args(args), args.record, args.device, args.dtype, args.size,
                              args.crop_size, args.repeats, args.warmup, args.format, args.seed, args.threads,
                              not args.no_profile, not args.no_fast, args.fast_emulated, not args.no_reference,
                              args.ceiling_size, args.label,
                              None if args.targets_json is None else json_block(args.targets_json, "--targets-json"),
                              args.claims, args.precision)
    print("\n".join(time_inference(settings, args.out)))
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
