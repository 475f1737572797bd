"""`grasprepro baseline`: the centre-grasp baseline beside every trained model (:mod:`grasprepro.evaluate.baseline`)."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("baseline", help="score the centre-grasp baseline on a fold's val and test images")
    p.add_argument("--train-record", required=True, help="record JSON of the training dataset (its train part gives the opening)")
    p.add_argument("--splits", required=True, help="split folder of the training dataset")
    p.add_argument("--fold", type=int, required=True)
    p.add_argument("--input-size", type=int, required=True, help="network input side the models use")
    p.add_argument("--record", help="record JSON of the dataset to score (default: the training dataset's val/test parts)")
    p.add_argument("--metric-json", required=True, help="the rectangle metric as JSON")
    p.add_argument("--per-image", required=True)
    p.add_argument("--summary", required=True)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.evaluate.baseline import evaluate_baseline
    from grasprepro.evaluate.metric import MetricSettings

    print("\n".join(evaluate_baseline(args.train_record, args.splits, args.fold, args.input_size, args.record,
                                       MetricSettings.from_json(args.metric_json), args.per_image, args.summary)))
    return 0
