"""`grasprepro train`: train one model on one fold of a dataset (the workflow's ``train`` rule)."""

from __future__ import annotations

import argparse

from grasprepro.cli._options import add_model_options
from grasprepro.train.recipe import RECIPE_KEYS


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("train", help="train one model on one fold (writes metrics.csv, last.pt, best.pt)")
    p.add_argument("--record", required=True, help="dataset record JSON (grasprepro dataset-record)")
    p.add_argument("--splits", required=True, help="split folder (grasprepro splits): fold<i>.csv and summary.json")
    p.add_argument("--fold", type=int, required=True)
    p.add_argument("--out", required=True, help="run folder")
    p.add_argument("--model-key", required=True, help="the model's name in the config (recorded in the checkpoint)")
    add_model_options(p)
    p.add_argument("--recipe-json", required=True, help=f"the recipe as JSON: {', '.join(RECIPE_KEYS)} "
                   "(bf16: auto | true | false; width_target: public | scale150)")
    p.add_argument("--input-size", type=int, required=True, help="network input side in pixels")
    p.add_argument("--peak-distance", choices=("public", "scaled"), required=True,
                   help="decoder peak distance: public = 20 px at any size, scaled = 20 * input / 224")
    p.add_argument("--metric-json", required=True, help="the rectangle metric that picks the best epoch, as JSON")
    p.add_argument("--device", choices=("cpu", "cuda"), required=True,
                   help="where to train (the train rule: cuda when the preset's training.resources.gpu asks for a GPU); "
                        "cuda on a machine without one is an error")
    p.add_argument("--precision", default=None,
                   help="the run's precision decision (grasprepro decide-precision; the train rule passes "
                        "results/<preset>/precision.json), required with bf16 auto: a training never decides on its own")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--threads", type=int, default=1, help="torch's threads in the main process")
    p.add_argument("--workers", type=int, default=0,
                   help="worker processes that make the batches while the steps run (default 0: the main process "
                        "makes them); the results are the same for any number. The train rule passes "
                        "training.loader_workers (auto: the job's threads - 1, grasprepro.plan.resources.loader_workers)")
    p.add_argument("--cache-mb", type=float, default=None,
                   help="MB of images and validation examples kept in memory (the validation examples first); the rest "
                        "is loaded again when used. Default: no limit (all kept). The train rule passes half of its "
                        "mem_mb (grasprepro.data.sample_store.cache_mb)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.train.job import train_job

    lines = train_job(args.record, args.splits, args.fold, args.model_key, args.model_spec, args.recipe_json,
                      args.input_size, args.peak_distance, args.metric_json, args.device, args.precision, args.seed,
                      args.threads, args.workers, args.cache_mb, args.out)
    print("\n".join(lines), flush=True)
    return 0
