"""An evaluation job: the rectangle metric for a training run's best and last checkpoints (the workflow's ``evaluate``
rule), or for any one checkpoint (trained here, or imported with ``import-weights``) on any dataset record.

The images are a run's fold's val and test parts, or every image of another dataset (a transfer); for one checkpoint,
every image or one part of a split's fold (:func:`run_parts`, :func:`checkpoint_parts`). They are cropped at the
EVALUATED dataset's crop (its record) and resized to the network's input size; the maps are decoded with the
checkpoint's decoder settings; each protocol of the metric prepares and judges the images its own way
(:mod:`grasprepro.evaluate.scoring`). The images are read a batch at a time, each once for every checkpoint and
protocol, so the memory it needs does not grow with their number.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.data.record import DatasetRecord, load_record
from grasprepro.data.sample_store import ByteBudget, SampleStore
from grasprepro.data.splits import EVALUATED_PARTS, PARTS, ids_of, load_fold
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.protocol import PROTOCOLS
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
from grasprepro.provenance import DatasetRef

#: The rectangle metric a standalone evaluation uses unless a metric is given (the paper's).
STANDALONE_METRIC = {"num_grasps": 1, "iou_threshold": 0.25, "max_angle_deg": 30.0}
Parts = dict[str, list[str]]


def standalone_metric(protocol: str | None, also: Sequence[str] = ()) -> MetricSettings:
    """The paper's metric under `protocol` (with `also` beside it), for one checkpoint evaluated by hand."""
    if protocol is None:
        raise GraspReproError(f"--checkpoint needs --protocol {'|'.join(PROTOCOLS)} (or --metric-json)")
    return MetricSettings.from_config({**STANDALONE_METRIC, "protocol": protocol, "also_protocols": list(also)})


def run_parts(index, record: DatasetRecord, splits: str | None, fold: int | None,
              all_images: bool) -> tuple[Parts, DatasetRef]:
    """A run's images per part, and the evaluated dataset's provenance entry: every image of another dataset as the
    test part (`all_images`, a transfer), else fold `fold`'s val and test parts of `splits`."""
    if all_images:
        return {"test": index.ids}, record.ref("evaluate")
    if splits is None or fold is None:
        raise GraspReproError("--run needs --splits with --fold, or --all-images")
    split, manifest_path, manifest = load_fold(splits, fold)
    parts = {part: ids_of(manifest, part) for part in EVALUATED_PARTS if ids_of(manifest, part)}
    return parts, record.ref("evaluate", split.name, split.mode, manifest_path)


def checkpoint_parts(index, record: DatasetRecord, images: str | None, splits: str | None,
                     fold: int | None) -> tuple[Parts, DatasetRef]:
    """One checkpoint's images: every image (`images` ``all``, the default) or one part of a split's fold."""
    images = images or "all"
    if images == "all":
        if splits is not None:
            raise GraspReproError("--images all scores every image: drop --splits (or name a part)")
        return {"all": index.ids}, record.ref("evaluate")
    if images not in PARTS:
        raise GraspReproError(f"--images: expected all or one of {list(PARTS)}, got {images!r}")
    if splits is None or fold is None:
        raise GraspReproError(f"--images {images} needs --splits DIR and --fold F")
    split, manifest_path, manifest = load_fold(splits, fold)
    ids = ids_of(manifest, images)
    if not ids:
        raise GraspReproError(f"{manifest_path}: fold {fold} has no {images!r} images")
    return {images: ids}, record.ref("evaluate", split.name, split.mode, manifest_path)


def evaluate_run(run: str | Path, record_path: str | Path, metric: MetricSettings, per_image: str | Path,
                 summary: str | Path, splits: str | None = None, fold: int | None = None,
                 all_images: bool = False) -> list[str]:
    """``grasprepro evaluate --run``: a run's best and last checkpoints; returns the lines it reports."""
    record = load_record(record_path)
    index = record.open()
    parts, eval_ref = run_parts(index, record, splits, fold, all_images)
    paths = {"best": Path(run) / BEST_FILE, "last": Path(run) / LAST_FILE}
    return _evaluate(paths, record, index, parts, eval_ref, metric, per_image, summary, run=run)


def evaluate_checkpoint(checkpoint: str | Path, record_path: str | Path, metric: MetricSettings, per_image: str | Path,
                        summary: str | Path | None = None, images: str | None = None, splits: str | None = None,
                        fold: int | None = None) -> list[str]:
    """``grasprepro evaluate --checkpoint``: one checkpoint on every image or one part (summary: beside the per-image
    CSV by default); returns the lines it reports."""
    record = load_record(record_path)
    index = record.open()
    parts, eval_ref = checkpoint_parts(index, record, images, splits, fold)
    return _evaluate({"checkpoint": Path(checkpoint)}, record, index, parts, eval_ref, metric, per_image,
                     summary or summary_of(per_image), checkpoint=checkpoint)


def _evaluate(paths: dict[str, Path], record: DatasetRecord, index, parts: Parts, eval_ref: DatasetRef,
              metric: MetricSettings, per_image: str | Path, summary_path: str | Path, run: str | Path | None = None,
              checkpoint: str | Path | None = None) -> list[str]:
    """Score the checkpoints of `paths` on `parts`, write the per-image CSV and the summary; the lines to report."""
    samples = {part: SampleStore(index, ids, ByteBudget(0)) for part, ids in parts.items()}
    checkpoints, provenance, epochs, lines = {}, {}, {}, []
    for label, path in paths.items():
        model, trained = load_model(path)
        if run is not None and trained.identity is None:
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
                                 checkpoint_path=None if checkpoint is None else str(checkpoint))
    if run is not None and (summary.best_epoch is None or summary.epochs is None):
        raise GraspReproError(f"{run}: {BEST_FILE} or {LAST_FILE} records no epoch (not made by `grasprepro train`)")
    with atomic_path(per_image) as tmp:
        pd.concat(frames).to_csv(tmp, index=False, float_format="%.6g")
    write_text_atomic(summary_path, summary.to_json())
    for label, per_protocol in by_checkpoint.items():
        lines += print_results(label, per_protocol, metric)
    if checkpoint is not None:
        lines.append(f"weights: {provenance['checkpoint']['weights_origin']}; summary: {summary_path}")
    return lines
