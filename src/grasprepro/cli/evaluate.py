"""`grasprepro evaluate`: the rectangle metric for a trained run's best and last checkpoints.

The images are cropped at the EVALUATED dataset's crop (its record) and resized to the
network's input size; the maps are decoded with the checkpoint's decoder settings.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("evaluate", help="score a run's best.pt and last.pt on validation and test images")
    p.add_argument("--run", required=True, help="run folder with best.pt, last.pt and metrics.csv")
    p.add_argument("--dataset", required=True, help="record JSON of the dataset to evaluate on")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--splits", help="split folder of the training: scores fold --fold's val and test parts")
    what.add_argument("--all-images", action="store_true", help="score every image of the dataset as a test split (transfer)")
    p.add_argument("--fold", type=int, help="with --splits: the fold")
    p.add_argument("--metric-json", required=True, help="the rectangle metric as JSON (num_grasps, iou_threshold, max_angle_deg)")
    p.add_argument("--per-image", required=True, help="per-image CSV output")
    p.add_argument("--summary", required=True, help="summary JSON output")
    p.set_defaults(func=run)


def _images(args: argparse.Namespace, index, record) -> tuple[dict[str, list[str]], object]:
    """The image ids per part, and the evaluated dataset's provenance entry."""
    from grasprepro import GraspReproError
    from grasprepro.splits import ids_of, load_fold

    if args.all_images:
        return {"test": index.ids}, record.ref("evaluate")
    if args.fold is None:
        raise GraspReproError("--splits needs --fold")
    split, manifest_path, manifest = load_fold(args.splits, args.fold)
    parts = {s: ids_of(manifest, s) for s in ("val", "test") if ids_of(manifest, s)}
    return parts, record.ref("evaluate", split["name"], split["mode"], manifest_path)


def run(args: argparse.Namespace) -> int:
    import pandas as pd

    from grasprepro import GraspReproError
    from grasprepro.atomic import atomic_path, write_text_atomic
    from grasprepro.checkpoints import load_model
    from grasprepro.cli._options import json_block
    from grasprepro.dataset_record import load_record
    from grasprepro.evaluation import MetricSettings, accuracy_summary, score_examples
    from grasprepro.inference import GraspPredictor
    from grasprepro.provenance import Provenance
    from grasprepro.training import load_samples, validation_examples
    from grasprepro.transforms import ViewSettings

    run_dir = Path(args.run)
    record = load_record(args.dataset)
    index = record.open()
    parts, eval_ref = _images(args, index, record)
    metric = MetricSettings.from_config(json_block(args.metric_json, "--metric-json"), "--metric-json")
    metrics = pd.read_csv(run_dir / "metrics.csv")
    samples = {part: load_samples(index, ids) for part, ids in parts.items()}
    results, provenance, frames = {}, {}, []
    for checkpoint in ("best", "last"):
        path = run_dir / f"{checkpoint}.pt"
        model, trained = load_model(path)
        if trained.identity is None:
            raise GraspReproError(f"{path}: checkpoint records no run identity (not made by `grasprepro train`)")
        view = ViewSettings(record.crop_size, trained.view.input_size, record.crop_metres())
        predictor = GraspPredictor.from_trained(model, trained, view=view)
        results[checkpoint] = {}
        for part, part_samples in samples.items():
            per_image, _ = score_examples(predictor, validation_examples(part_samples, trained, view), metric)
            results[checkpoint][part] = accuracy_summary(per_image)
            frames.append(per_image.assign(checkpoint=checkpoint, split=part))
        train_prov = trained.provenance
        provenance[checkpoint] = Provenance.here(train_prov.datasets_of("train") + (eval_ref,), weights=trained.weights,
                                                 weights_origin=train_prov.weights_origin,
                                                 weights_source=train_prov.weights_source).as_dict()
    summary = {
        "run": trained.identity.as_dict(), "eval_dataset": record.name,
        "model_spec": trained.spec.as_dict(), "description": trained.spec.label,
        "parameters": trained.spec.parameters(), "parameters_full_width": trained.spec.full_width_parameters(),
        "best_epoch": int(metrics.loc[metrics["val_accuracy"].idxmax(), "epoch"]), "epochs": int(metrics["epoch"].max()),
        "metric": metric.as_dict(), "view": {**view.as_dict(), "resize_factor": view.resize_factor,
                                             "training_crop_size": trained.view.crop_size},
        "post": trained.post.as_dict(), "width_target": trained.width_target,
        "results": results, "provenance": provenance,
    }
    with atomic_path(args.per_image) as tmp:
        pd.concat(frames).to_csv(tmp, index=False, float_format="%.6g")
    write_text_atomic(args.summary, json.dumps(summary, indent=2) + "\n")
    for checkpoint, parts_ in results.items():
        for part, r in parts_.items():
            print(f"{checkpoint:4s} {part:4s} n={r['n']} accuracy={r['exact']['accuracy']:.3f} (raster {r['raster']['accuracy']:.3f})")
    return 0
