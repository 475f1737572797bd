"""`grasprepro time-training`: training throughput (samples/s and GFLOP/s) per precision and memory format
(:mod:`grasprepro.timing.train_bench`).
"""

from __future__ import annotations

import argparse

from grasprepro.cli._options import add_model_options


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("time-training", help="training samples/s and GFLOP/s: float32 against bf16 (and channels-last)",
                              description=__doc__.splitlines()[0])
    p.add_argument("--record", required=True, help="dataset record JSON whose images to train on")
    add_model_options(p)
    p.add_argument("--input-size", type=int, required=True)
    p.add_argument("--batch-size", type=int, default=8)
    p.add_argument("--steps", type=int, default=20, help="timed optimisation steps per setting")
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--images", type=int, default=40, help="images loaded to draw batches from")
    p.add_argument("--threads", type=int, default=2, help="torch's threads (in the main process)")
    p.add_argument("--workers", default=None, type=worker_counts,
                   help="also time the whole loop with each of these numbers of loader workers, e.g. 0,1")
    p.add_argument("--include-emulated", action="store_true", help="time bf16 rows even where bf16 is emulated (slow)")
    p.add_argument("--out", default=None, help="also write the figures as JSON")
    p.set_defaults(func=run)


def worker_counts(text: str) -> list[int]:
    """``--workers``: comma-separated counts of worker processes, each 0 or more."""
    try:
        counts = [int(word) for word in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected counts like 0,1, got {text!r}") from None
    if not counts or any(n < 0 for n in counts):
        raise argparse.ArgumentTypeError(f"expected counts of 0 or more, got {text!r}")
    return counts


def run(args: argparse.Namespace) -> int:
    from grasprepro.cli._options import model_spec_from_args
    from grasprepro.timing.train_bench import TrainingBench, time_training

    return time_training(TrainingBench(args.record, model_spec_from_args(args), args.input_size, args.batch_size,
                                       args.steps, args.warmup, args.images, args.threads, tuple(args.workers or ()),
                                       args.include_emulated, args.out))
