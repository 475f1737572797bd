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
    from grasprepro import GraspReproError
    from grasprepro.cli._options import json_block, model_spec_from_args
    from grasprepro.data.record import load_record
    from grasprepro.data.sample_store import ByteBudget, SampleStore
    from grasprepro.data.splits import ids_of, load_fold
    from grasprepro.data.transforms import ViewSettings
    from grasprepro.evaluate.metric import MetricSettings
    from grasprepro.models.checkpoints import CheckpointHeader
    from grasprepro.models.postprocess import PostSettings
    from grasprepro.models.precision import resolve_device
    from grasprepro.provenance import Provenance, RunIdentity
    from grasprepro.train.training import TrainSettings, train

    try:  # first: a GPU preset on a node without a GPU fails before reading anything
        device = resolve_device(args.device).type
    except GraspReproError as error:
        raise GraspReproError(f"--device {args.device}: {error}") from None
    record = load_record(args.record)
    split, manifest_path, manifest = load_fold(args.splits, args.fold)
    recipe = json_block(args.recipe_json, "--recipe-json")
    precision = run_precision(recipe.get("bf16"), device, args.precision)
    if args.workers < 0:
        raise GraspReproError(f"--workers must be at least 0, got {args.workers}")
    settings = TrainSettings.from_recipe({**recipe, "bf16": precision.bf16}, args.seed, args.threads, workers=args.workers)
    print(f"precision: {precision.describe()}", flush=True)
    trained = CheckpointHeader(
        spec=model_spec_from_args(args),
        view=ViewSettings(record.crop_size, args.input_size, record.crop_metres()),
        post=PostSettings.for_input(args.input_size, args.peak_distance),
        width_target=settings.width_target,
        provenance=Provenance.here([record.ref("train", split.name, split.mode, manifest_path)], weights="(this checkpoint)",
                                   device=device, dtype=precision.dtype, precision=precision.describe(),
                                   train_dtype=precision.dtype, train_precision=precision.describe()),
        identity=RunIdentity.of_split(record.name, split, args.fold, args.seed, args.model_key),
    )
    metric = MetricSettings.from_config(json_block(args.metric_json, "--metric-json"), "--metric-json")
    if args.cache_mb is not None and args.cache_mb < 0:
        raise GraspReproError(f"--cache-mb must be at least 0, got {args.cache_mb:g}")
    index = record.open()
    budget = ByteBudget.from_mb(args.cache_mb)
    # one budget: the validation examples (kept first) and the training images; the validation images
    # themselves are only read to prepare their examples
    train_samples = SampleStore(index, ids_of(manifest, "train"), budget)
    val_samples = SampleStore(index, ids_of(manifest, "val"), ByteBudget(0))
    train(trained, train_samples, val_samples, settings, args.out, metric, budget=budget)
    print(f"cache: {budget.used / 1e6:.0f} MB of {'no limit' if budget.limit is None else f'{budget.limit / 1e6:.0f} MB'}; "
          f"{train_samples.kept}/{len(train_samples)} training images kept (kept before the first epoch, shared by the "
          "workers)", flush=True)
    return 0


def run_precision(setting: object, device: str, decision_path: str | None):
    """The training's precision: the run's decision (`decision_path`), else a forced ``true`` | ``false`` as asked;
    ``auto`` without the run's decision is an error (each training deciding on its own could split a run)."""
    from grasprepro import GraspReproError
    from grasprepro.models.bf16 import parse_bf16_setting
    from grasprepro.models.precision import choose_bf16
    from grasprepro.provenance import cpu_capability, device_name
    from grasprepro.train.precision_decision import load_decision

    if decision_path is None:
        if parse_bf16_setting(setting, "--recipe-json bf16") == "auto":
            raise GraspReproError("--recipe-json bf16 auto is decided once per run: give --precision FILE "
                                  "(grasprepro decide-precision writes it)")
        return choose_bf16(setting, device, "--recipe-json bf16")
    decision = load_decision(decision_path)
    choice = decision.choice(setting, device, decision_path)
    made_on = (decision.machine["device_name"], decision.machine["capability"])
    if made_on != (device_name(device), cpu_capability()):
        print(f"precision: decided on {made_on[0]} (capability {made_on[1]}), training on {device_name(device)} "
              f"(capability {cpu_capability()}): the run's decision is kept", flush=True)
    return choice
