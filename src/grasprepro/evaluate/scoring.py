"""Scoring checkpoints on a dataset under each evaluation protocol: what ``grasprepro evaluate`` runs.

The images are cropped at the EVALUATED dataset's crop (its record) and resized to the network's
input size (the checkpoint's); the maps are decoded with the checkpoint's decoder settings. Each
protocol of the metric (headline first, then ``also_protocols``) prepares the images its own way
(:func:`grasprepro.evaluate.evaluation.protocol_preparer`, with the checkpoint's channels and width target) and
judges them with its own IoU.

The images are read once, a batch at a time (:data:`BATCH` images, the batches of
:func:`~grasprepro.evaluate.evaluation.score_examples`), and every checkpoint and protocol scores each batch
before the next is loaded, so no more than one batch of full images is held whatever the number of images.
A checkpoint that would score every image as an earlier one does (identical weights, architecture, decoder,
width target and view: a run whose best epoch is its last) is scored once, and its rows are the earlier one's.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import pandas as pd
import torch

from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.sample_store import chunks
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.evaluation import accuracy_summary, protocol_preparer, score_batch
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.evaluate.summary import EvaluationSummary
from grasprepro.machine import jobclock
from grasprepro.models.checkpoints import CheckpointHeader
from grasprepro.provenance import DatasetRef, Provenance

#: Images per forward pass, and per batch of images loaded (score_examples' default batch size).
BATCH = 8


def evaluation_view(crop_size: int, trained: CheckpointHeader, crop_metres: float | None = None) -> ViewSettings:
    """The evaluated dataset's crop at the network's input size."""
    return ViewSettings(int(crop_size), trained.view.input_size, crop_metres)


Scored = tuple[torch.nn.Module, CheckpointHeader, ViewSettings]


def score_alike(a: Scored, b: Scored) -> bool:
    """Whether two checkpoints (model, header, view) score every image alike: the same architecture, decoder, width
    target and view, and identical weights."""
    (model_a, trained_a, view_a), (model_b, trained_b, view_b) = a, b
    if (trained_a.spec, trained_a.post, trained_a.width_target, view_a) != (trained_b.spec, trained_b.post,
                                                                            trained_b.width_target, view_b):
        return False
    state_a, state_b = model_a.state_dict(), model_b.state_dict()
    return state_a.keys() == state_b.keys() and all(torch.equal(state_a[k], state_b[k]) for k in state_a)


def scoring_twins(checkpoints: Mapping[str, Scored]) -> dict[str, str]:
    """``{label: earlier label}`` for each checkpoint that scores alike (:func:`score_alike`) an earlier, scored one."""
    twins: dict[str, str] = {}
    labels = list(checkpoints)
    for i, label in enumerate(labels):
        twin = next((e for e in labels[:i] if e not in twins and score_alike(checkpoints[e], checkpoints[label])), None)
        if twin is not None:
            twins[label] = twin
    return twins


def score_checkpoints(checkpoints: Mapping[str, Scored], samples: Mapping[str, Sequence[GraspSample]],
                      metric: MetricSettings, batch: int = BATCH,
                      twins: Mapping[str, str] | None = None) -> tuple[dict, dict[str, list[pd.DataFrame]]]:
    """``{checkpoint: {protocol: {part: accuracy summary}}}`` for every checkpoint (model, its record, the view it
    is evaluated at) and every protocol of `metric`, and per checkpoint its per-image frames (columns ``protocol``
    and ``part``), protocol by protocol, each part in turn; the images of each part are read once, `batch` at a time.
    A checkpoint in `twins` (default: :func:`scoring_twins`) gets the rows of the one it names, unscored."""
    twins = scoring_twins(checkpoints) if twins is None else twins
    predictors = {label: GraspPredictor.from_trained(model, trained, view=view)
                  for label, (model, trained, view) in checkpoints.items() if label not in twins}
    jobclock.mark(jobclock.SET_UP)
    rows: dict[tuple[str, str, str], list[dict]] = {}
    for part, part_samples in samples.items():
        for images in chunks(part_samples, batch):
            prepared: dict[tuple, list] = {}  # checkpoints that crop alike (best and last) share the batch's examples
            for label, (_, trained, view) in checkpoints.items():
                if label in twins:
                    continue
                for protocol in metric.protocols:
                    key = (protocol, view, trained.spec.channels, trained.width_target)
                    if key not in prepared:
                        prepare = protocol_preparer(protocol)
                        prepared[key] = [prepare(s, view, key[2], width_encoding=key[3]) for s in images]
                    batch_rows, _ = score_batch(predictors[label], prepared[key], metric.under(protocol))
                    rows.setdefault((label, protocol, part), []).extend(batch_rows)
    jobclock.mark("images", sum(len(part_samples) for part_samples in samples.values()), "image")
    results: dict = {label: {p: {} for p in metric.protocols} for label in checkpoints}
    frames: dict[str, list[pd.DataFrame]] = {label: [] for label in checkpoints}
    for label in checkpoints:
        for protocol in metric.protocols:
            for part in samples:
                per_image = pd.DataFrame(rows.get((twins.get(label, label), protocol, part), []))
                results[label][protocol][part] = accuracy_summary(per_image)
                frames[label].append(per_image.assign(part=part))
    return results, frames


def evaluation_provenance(trained: CheckpointHeader, eval_ref: DatasetRef) -> Provenance:
    """The provenance of an evaluation: the checkpoint's training datasets, the evaluated one, this machine, and the
    dtype and precision the checkpoint trained in; released weights stay ``released`` with their source."""
    prov = trained.provenance
    released = prov.weights_origin == "released"
    return Provenance.here(prov.datasets_of("train") + (eval_ref,), weights=trained.weights,
                           weights_origin="released" if released else "",
                           weights_source=prov.weights_source if released else "", **prov.training_fields())


def split_by_protocol(by_checkpoint: Mapping[str, Mapping[str, dict]], metric: MetricSettings) -> tuple[dict, dict]:
    """``{checkpoint: {protocol: parts}}`` as the summary's ``results`` (headline protocol) and ``sensitivity``
    (``{protocol: {checkpoint: parts}}`` for the others)."""
    headline = {checkpoint: per_protocol[metric.protocol] for checkpoint, per_protocol in by_checkpoint.items()}
    others = {p: {checkpoint: per_protocol[p] for checkpoint, per_protocol in by_checkpoint.items()}
              for p in metric.also_protocols}
    return headline, others


def evaluation_summary(trained: CheckpointHeader, view: ViewSettings, metric: MetricSettings, eval_dataset: str,
                       results: dict, sensitivity: dict, provenance: dict, *, best_epoch: int | None,
                       epochs: int | None, checkpoint_path: str | None) -> EvaluationSummary:
    """The summary of an evaluation of `trained` (the last checkpoint scored: its run, model and decoder) at `view`."""
    return EvaluationSummary(
        run=trained.identity, eval_dataset=eval_dataset, model_spec=trained.spec.as_dict(),
        description=trained.spec.label, parameters=trained.spec.parameters(),
        parameters_full_width=trained.spec.full_width_parameters(), metric=metric.metric_dict(),
        protocol=metric.protocol, also_protocols=metric.also_protocols,
        view={**view.as_dict(), "resize_factor": view.resize_factor, "training_crop_size": trained.view.crop_size},
        post=trained.post.as_dict(), width_target=trained.width_target, best_epoch=best_epoch, epochs=epochs,
        results=results, sensitivity=sensitivity, provenance=provenance, checkpoint_path=checkpoint_path,
    )


def print_results(label: str, results: Mapping[str, Mapping[str, dict]], metric: MetricSettings) -> list[str]:
    """One line per protocol and part: n, the protocol's accuracy and both IoU rules'."""
    from grasprepro.evaluate.protocol import PROTOCOL_IOU

    lines = []
    for protocol, parts in results.items():
        for part, r in parts.items():
            verdict = r[PROTOCOL_IOU[protocol]]
            lines.append(f"{label} {part} protocol={protocol} n={r['n']} correct={verdict['correct']} "
                         f"accuracy={verdict['accuracy']:.3f} (polygon IoU {r['exact']['accuracy']:.3f}, "
                         f"raster IoU {r['raster']['accuracy']:.3f})")
    return lines
