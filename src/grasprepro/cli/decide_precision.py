"""`grasprepro decide-precision`: a preset run's one precision (the workflow's ``precision`` rule), as JSON.

``--bf16 auto`` times a training step of each model (``--models-json``) in float32 and in bf16, round-robin, and
applies the rule of :mod:`grasprepro.train.precision_decision`; ``true`` and ``false`` are written as forced
decisions, untimed. Every training and timing job of the run reads the file (``--precision``).
"""

from __future__ import annotations

import argparse

from grasprepro.train.precision_decision import ROUNDS, RULE, WARMUP


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("decide-precision", help="the run's one training precision (bf16: auto timed once)",
                              description=__doc__.splitlines()[0])
    p.add_argument("--bf16", required=True, help="training.bf16: auto | true | false")
    p.add_argument("--models-json", required=True,
                   help="the models the preset trains, as a JSON list of {key, spec, input_size, trainings}")
    p.add_argument("--batch-size", type=int, required=True, help="the recipe's batch size")
    p.add_argument("--channels-last", choices=("true", "false"), required=True, help="the recipe's memory format")
    p.add_argument("--device", choices=("cpu", "cuda"), required=True, help="where the trainings run")
    p.add_argument("--threads", type=int, default=1, help="the trainings' threads")
    p.add_argument("--rounds", type=int, default=ROUNDS, help=f"timed rounds (default {ROUNDS}); rule: {RULE}")
    p.add_argument("--warmup", type=int, default=WARMUP, help=f"untimed warm-up rounds (default {WARMUP})")
    p.add_argument("--out", required=True, help="the decision file (results/<preset>/precision.json)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.cli._options import json_block
    from grasprepro.train.precision_decision import decide_precision

    print("\n".join(decide_precision(args.bf16, json_block(args.models_json, "--models-json"), args.batch_size, args.channels_last == "true",
                                      args.device, args.threads, args.rounds, args.warmup, args.out)), flush=True)
    return 0
