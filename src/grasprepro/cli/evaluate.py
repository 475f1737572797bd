"""`grasprepro evaluate`: the rectangle metric for a training run's best and last checkpoints, or for any one checkpoint.

Two modes: ``--run DIR`` scores a run's ``best.pt`` and ``last.pt`` (what the workflow runs);
``--checkpoint CKPT`` scores one checkpoint (trained here, or imported with ``import-weights``) on
any dataset record, with no run folder. The images are cropped at the EVALUATED dataset's crop (its
record) and resized to the network's input size; the maps are decoded with the checkpoint's decoder
settings; each protocol of the metric prepares and judges the images its own way
(:mod:`grasprepro.evaluate.scoring`). The images are read a batch at a time, each once for every checkpoint and
protocol, so the memory it needs does not grow with their number.
"""

from __future__ import annotations

import argparse
from pathlib import Path

#: The rectangle metric a standalone evaluation uses unless --metric-json says otherwise (the paper's).
STANDALONE_METRIC = {"num_grasps": 1, "iou_threshold": 0.25, "max_angle_deg": 30.0}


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


def _metric(args: argparse.Namespace):
    from grasprepro import GraspReproError
    from grasprepro.cli._options import json_block
    from grasprepro.evaluate.metric import MetricSettings
    from grasprepro.evaluate.protocol import PROTOCOLS

    if args.metric_json is not None:
        if args.protocol or args.also_protocol:
            raise GraspReproError("--metric-json states the protocol: drop --protocol/--also-protocol")
        return MetricSettings.from_config(json_block(args.metric_json, "--metric-json"), "--metric-json")
    if args.run is not None:
        raise GraspReproError("--run needs --metric-json (the config's evaluation block)")
    if args.protocol is None:
        raise GraspReproError(f"--checkpoint needs --protocol {'|'.join(PROTOCOLS)} (or --metric-json)")
    return MetricSettings.from_config({**STANDALONE_METRIC, "protocol": args.protocol, "also_protocols": args.also_protocol})


def _run_parts(args: argparse.Namespace, index, record) -> tuple[dict[str, list[str]], object]:
    """--run: the image ids per part, and the evaluated dataset's provenance entry."""
    from grasprepro import GraspReproError
    from grasprepro.data.splits import EVALUATED_PARTS, ids_of, load_fold

    if args.all_images:
        return {"test": index.ids}, record.ref("evaluate")
    if args.splits is None or args.fold is None:
        raise GraspReproError("--run needs --splits with --fold, or --all-images")
    split, manifest_path, manifest = load_fold(args.splits, args.fold)
    parts = {part: ids_of(manifest, part) for part in EVALUATED_PARTS if ids_of(manifest, part)}
    return parts, record.ref("evaluate", split.name, split.mode, manifest_path)


def _checkpoint_parts(args: argparse.Namespace, index, record) -> tuple[dict[str, list[str]], object]:
    """--checkpoint: every image (``--images all``) or one part of a split's fold."""
    from grasprepro import GraspReproError
    from grasprepro.data.splits import PARTS, ids_of, load_fold

    if args.all_images:
        raise GraspReproError("--checkpoint takes --images all|<part>, not --all-images")
    images = args.images or "all"
    if images == "all":
        if args.splits is not None:
            raise GraspReproError("--images all scores every image: drop --splits (or name a part)")
        return {"all": index.ids}, record.ref("evaluate")
    if images not in PARTS:
        raise GraspReproError(f"--images: expected all or one of {list(PARTS)}, got {images!r}")
    if args.splits is None or args.fold is None:
        raise GraspReproError(f"--images {images} needs --splits DIR and --fold F")
    split, manifest_path, manifest = load_fold(args.splits, args.fold)
    ids = ids_of(manifest, images)
    if not ids:
        raise GraspReproError(f"{manifest_path}: fold {args.fold} has no {images!r} images")
    return {images: ids}, record.ref("evaluate", split.name, split.mode, manifest_path)


def run(args: argparse.Namespace) -> int:
    import pandas as pd

    from grasprepro import GraspReproError
    from grasprepro.atomic import atomic_path, write_text_atomic
    from grasprepro.data.record import load_record
    from grasprepro.data.sample_store import ByteBudget, SampleStore
    from grasprepro.evaluate.scoring import (
        evaluation_provenance,
        evaluation_summary,
        evaluation_view,
        print_results,
        score_checkpoints,
        scoring_twins,
        split_by_protocol,
    )
    from grasprepro.layout import BEST_FILE, LAST_FILE, summary_of
    from grasprepro.models.checkpoints import load_model

    metric = _metric(args)
    record = load_record(args.record)
    index = record.open()
    if args.run is not None:
        if args.images is not None:
            raise GraspReproError("--images is for --checkpoint; --run takes --splits/--fold or --all-images")
        if args.summary is None:
            raise GraspReproError("--run needs --summary")
        parts, eval_ref = _run_parts(args, index, record)
        paths = {"best": Path(args.run) / BEST_FILE, "last": Path(args.run) / LAST_FILE}
    else:
        parts, eval_ref = _checkpoint_parts(args, index, record)
        paths = {"checkpoint": Path(args.checkpoint)}
    summary_path = args.summary or str(summary_of(args.per_image))
    samples = {part: SampleStore(index, ids, ByteBudget(0)) for part, ids in parts.items()}
    checkpoints, provenance, epochs = {}, {}, {}
    for label, path in paths.items():
        model, trained = load_model(path)
        if args.run is not None and trained.identity is None:
            raise GraspReproError(f"{path}: checkpoint records no run identity (not made by `grasprepro train`)")
        view = evaluation_view(record.crop_size, trained, record.crop_metres())
        checkpoints[label] = (model, trained, view)
        provenance[label] = evaluation_provenance(trained, eval_ref).as_dict()
        epochs[label] = trained.epoch
    twins = scoring_twins(checkpoints)
    for label, earlier in twins.items():
        print(f"{label}: the same weights, architecture, decoder and view as {earlier}; scored once", flush=True)
    by_checkpoint, label_frames = score_checkpoints(checkpoints, samples, metric, twins=twins)
    frames = [f.assign(checkpoint=label) for label in checkpoints for f in label_frames[label]]
    results, sensitivity = split_by_protocol(by_checkpoint, metric)
    summary = evaluation_summary(trained, view, metric, record.name, results, sensitivity, provenance,
                                 best_epoch=epochs.get("best"), epochs=epochs.get("last", epochs.get("checkpoint")),
                                 checkpoint_path=None if args.run is not None else str(args.checkpoint))
    if args.run is not None and (summary.best_epoch is None or summary.epochs is None):
        raise GraspReproError(f"{args.run}: {BEST_FILE} or {LAST_FILE} records no epoch (not made by `grasprepro train`)")
    with atomic_path(args.per_image) as tmp:
        pd.concat(frames).to_csv(tmp, index=False, float_format="%.6g")
    write_text_atomic(summary_path, summary.to_json())
    for label, per_protocol in by_checkpoint.items():
        print("\n".join(print_results(label, per_protocol, metric)))
    if args.run is None:
        print(f"weights: {provenance['checkpoint']['weights_origin']}; summary: {summary_path}")
    return 0
