"""`grasprepro evaluate`: the rectangle metric for a training run's best and last checkpoints, or for any one checkpoint
(:mod:`grasprepro.evaluate.job`)."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    from grasprepro.data.splits import PARTS
    from grasprepro.evaluate.protocol import PROTOCOLS

    p = subparsers.add_parser("evaluate", help="score a run's best.pt and last.pt, or any one checkpoint, on a dataset",
                              description=__doc__.splitlines()[0])
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--run", help="run folder with best.pt and last.pt (made by `grasprepro train`)")
    which.add_argument("--checkpoint", help="one checkpoint (trained here or imported with import-weights)")
    p.add_argument("--record", required=True, help="record JSON of the dataset to evaluate on")
    p.add_argument("--images", default=None, help="with --checkpoint: 'all' (default) or a part "
                                                  f"({'|'.join(PARTS)}, needs --splits and --fold)")
    p.add_argument("--splits", help="split folder: with --run, scores fold --fold's val and test parts")
    p.add_argument("--all-images", action="store_true", help="with --run: score every image of the dataset as the test part (transfer)")
    p.add_argument("--fold", type=int, help="with --splits: the fold")
    p.add_argument("--metric-json", help="the config's evaluation block as JSON (required with --run)")
    p.add_argument("--protocol", choices=PROTOCOLS, help="with --checkpoint and no --metric-json: the evaluation protocol "
                   "(top-1 grasp, IoU > 0.25, 30 degrees)")
    p.add_argument("--also-protocol", action="append", default=[], choices=PROTOCOLS,
                   help="with --protocol: also report this protocol (repeatable)")
    p.add_argument("--per-image", required=True, help="per-image CSV output")
    p.add_argument("--summary", help="summary JSON output (required with --run; default: the per-image path with .json)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro import GraspReproError
    from grasprepro.evaluate.job import evaluate_checkpoint, evaluate_run, standalone_metric
    from grasprepro.evaluate.metric import MetricSettings

    if args.metric_json is not None and (args.protocol or args.also_protocol):
        raise GraspReproError("--metric-json states the protocol: drop --protocol/--also-protocol")
    if args.run is not None:
        if args.metric_json is None:
            raise GraspReproError("--run needs --metric-json (the config's evaluation block)")
        if args.images is not None:
            raise GraspReproError("--images is for --checkpoint; --run takes --splits/--fold or --all-images")
        if args.summary is None:
            raise GraspReproError("--run needs --summary")
        lines = evaluate_run(args.run, args.record, MetricSettings.from_json(args.metric_json), args.per_image,
                             args.summary, args.splits, args.fold, args.all_images)
    else:
        if args.all_images:
            raise GraspReproError("--checkpoint takes --images all|<part>, not --all-images")
        metric = (MetricSettings.from_json(args.metric_json) if args.metric_json is not None
                  else standalone_metric(args.protocol, args.also_protocol))
        lines = evaluate_checkpoint(args.checkpoint, args.record, metric, args.per_image, args.summary, args.images,
                                    args.splits, args.fold)
    print("\n".join(lines))
    return 0
