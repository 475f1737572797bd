"""The centre-grasp baseline beside every trained model (the workflow's ``baseline`` rule).

A horizontal grasp at the centre of the crop (centred on the ground truth under the ``public`` and
``exact`` protocols, on the depth foreground under ``foreground``), its opening the median
ground-truth opening of the fold's training images, scored with the same metric on the same images as the models.
A model must beat this to show it learned more than where the crop is.

Every image is read once and dropped after use (the training images for the opening, then each evaluated
image under every protocol), so the memory it needs does not grow with the number of images.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import pandas as pd

from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.record import load_record
from grasprepro.data.sample_store import ByteBudget, SampleStore
from grasprepro.data.splits import EVALUATED_PARTS, ids_of, load_fold
from grasprepro.data.transforms import ViewSettings, prepare_example
from grasprepro.evaluate.evaluation import accuracy_summary, centre_grasp, median_opening, protocol_preparer
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.protocol import PROTOCOL_IOU
from grasprepro.evaluate.summary import BASELINE, EvaluationSummary
from grasprepro.machine import jobclock
from grasprepro.provenance import Provenance, RunIdentity


def score_baseline(samples: Mapping[str, Sequence[GraspSample]], view: ViewSettings, opening: float,
                   metric: MetricSettings) -> tuple[dict, list[pd.DataFrame]]:
    """``{protocol: {"none": {part: accuracy summary}}}`` of the centre grasp of `opening` px on each part's images
    under every protocol of `metric`, and the per-image frames part by part, protocol by protocol; each image is
    read once."""
    by_protocol, frames = {p: {"none": {}} for p in metric.protocols}, []
    for part, part_samples in samples.items():
        rows: dict[str, list[dict]] = {p: [] for p in metric.protocols}
        for sample in part_samples:
            for protocol in metric.protocols:
                example = protocol_preparer(protocol)(sample, view, "depth", width_encoding="scale150")
                rows[protocol].append(centre_grasp(example, opening, metric.under(protocol)))
        for protocol in metric.protocols:
            per_image = pd.DataFrame(rows[protocol])
            by_protocol[protocol]["none"][part] = accuracy_summary(per_image)
            frames.append(per_image.assign(checkpoint="none", part=part))
    return by_protocol, frames


def evaluate_baseline(train_record: str | Path, splits: str | Path, fold: int, input_size: int,
                      record: str | Path | None, metric: MetricSettings, per_image: str | Path,
                      summary_path: str | Path) -> list[str]:
    """``grasprepro baseline``: the centre grasp of fold `fold`'s training images' median opening, scored on the
    fold's val and test parts (or every image of `record`, another dataset); writes the per-image CSV and the
    :class:`~grasprepro.evaluate.summary.EvaluationSummary`; returns a line per part."""
    trained_on = load_record(train_record)
    split, manifest_path, manifest = load_fold(splits, fold)
    train_index = trained_on.open()
    train_view = ViewSettings(trained_on.crop_size, input_size)
    train_samples = SampleStore(train_index, ids_of(manifest, "train"), ByteBudget(0))
    opening = median_opening(prepare_example(s, train_view, "depth") for s in train_samples)
    train_ref = trained_on.ref("train", split.name, split.mode, manifest_path)
    if record is None:
        scored, index = trained_on, train_index
        parts = {part: ids_of(manifest, part) for part in EVALUATED_PARTS if ids_of(manifest, part)}
        eval_ref = trained_on.ref("evaluate", split.name, split.mode, manifest_path)
    else:
        scored = load_record(record)
        index = scored.open()
        parts, eval_ref = {"test": index.ids}, scored.ref("evaluate")
    view = ViewSettings(scored.crop_size, input_size)
    samples = {part: SampleStore(index, ids, ByteBudget(0)) for part, ids in parts.items()}
    jobclock.mark(jobclock.SET_UP)  # the training images' median opening is the set-up's
    by_protocol, frames = score_baseline(samples, view, opening, metric)
    jobclock.mark("images", sum(len(ids) for ids in parts.values()), "image")
    results = by_protocol[metric.protocol]
    summary = EvaluationSummary(
        # no network, so no seed: the baseline records seed 0 beside the runs of every seed
        run=RunIdentity.of_split(trained_on.name, split, fold, 0, BASELINE),
        eval_dataset=scored.name, model_spec=None,
        description=f"centre grasp, horizontal, opening {opening:.1f} px (median of the fold's training rectangles)",
        parameters=0, parameters_full_width=0, best_epoch=0, epochs=0, metric=metric.metric_dict(),
        protocol=metric.protocol, also_protocols=metric.also_protocols,
        sensitivity={p: by_protocol[p] for p in metric.also_protocols},
        view={**view.as_dict(), "resize_factor": view.resize_factor, "training_crop_size": trained_on.crop_size},
        post=None, width_target=None, results=results,
        provenance={"none": Provenance.here((train_ref, eval_ref), weights="none (no network)").as_dict()},
    )
    with atomic_path(per_image) as tmp:
        pd.concat(frames).to_csv(tmp, index=False, float_format="%.6g")
    write_text_atomic(summary_path, summary.to_json())
    return [f"baseline {part:4s} protocol={metric.protocol} n={r['n']} accuracy={r[PROTOCOL_IOU[metric.protocol]]['accuracy']:.3f}"
            for part, r in results["none"].items()]
