"""Scoring checkpoints on a dataset under each evaluation protocol: what ``grasprepro evaluate`` runs.

The images are cropped at the EVALUATED dataset's crop (its record) and resized to the network's
input size (the checkpoint's); the maps are decoded with the checkpoint's decoder settings. Each
protocol of the metric (headline first, then ``also_protocols``) prepares the images its own way
(:func:`grasprepro.training.validation_examples`) and judges them with its own IoU.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import pandas as pd
import torch

from grasprepro.checkpoints import TrainedModel
from grasprepro.datasets.sample import GraspSample
from grasprepro.evaluation import MetricSettings, accuracy_summary, score_examples
from grasprepro.inference import GraspPredictor
from grasprepro.provenance import DatasetRef, Provenance
from grasprepro.training import validation_examples
from grasprepro.transforms import ViewSettings


def evaluation_view(crop_size: int, trained: TrainedModel, crop_metres: float | None = None) -> ViewSettings:
    """The evaluated dataset's crop at the network's input size."""
    return ViewSettings(int(crop_size), trained.view.input_size, crop_metres)


def score_parts(model: torch.nn.Module, trained: TrainedModel, samples: Mapping[str, Sequence[GraspSample]],
                view: ViewSettings, metric: MetricSettings) -> tuple[dict, list[pd.DataFrame]]:
    """``{protocol: {part: accuracy summary}}`` for every protocol of `metric`, and the per-image frames
    (columns ``protocol`` and ``split``)."""
    predictor = GraspPredictor.from_trained(model, trained, view=view)
    results: dict = {}
    frames: list[pd.DataFrame] = []
    for protocol in metric.protocols:
        judged = metric.under(protocol)
        results[protocol] = {}
        for part, part_samples in samples.items():
            examples = validation_examples(list(part_samples), trained, view, protocol)
            per_image, _ = score_examples(predictor, examples, judged)
            results[protocol][part] = accuracy_summary(per_image)
            frames.append(per_image.assign(split=part))
    return results, frames


def evaluation_provenance(trained: TrainedModel, eval_ref: DatasetRef) -> Provenance:
    """The provenance of an evaluation: the checkpoint's training datasets, the evaluated one, this machine;
    released weights stay ``released`` with their source."""
    prov = trained.provenance
    released = prov.weights_origin == "released"
    return Provenance.here(prov.datasets_of("train") + (eval_ref,), weights=trained.weights,
                           weights_origin="released" if released else "",
                           weights_source=prov.weights_source if released else "")


def split_by_protocol(by_checkpoint: Mapping[str, Mapping[str, dict]], metric: MetricSettings) -> tuple[dict, dict]:
    """``{checkpoint: {protocol: parts}}`` as the summary's ``results`` (headline protocol) and ``sensitivity``
    (``{protocol: {checkpoint: parts}}`` for the others)."""
    headline = {checkpoint: per_protocol[metric.protocol] for checkpoint, per_protocol in by_checkpoint.items()}
    others = {p: {checkpoint: per_protocol[p] for checkpoint, per_protocol in by_checkpoint.items()}
              for p in metric.also_protocols}
    return headline, others


def summary_block(trained: TrainedModel, view: ViewSettings, metric: MetricSettings) -> dict:
    """The entries every evaluation summary has about the model and how it was judged."""
    return {
        "model_spec": trained.spec.as_dict(), "description": trained.spec.label,
        "parameters": trained.spec.parameters(), "parameters_full_width": trained.spec.full_width_parameters(),
        "metric": metric.metric_dict(), "protocol": metric.protocol, "also_protocols": list(metric.also_protocols),
        "view": {**view.as_dict(), "resize_factor": view.resize_factor, "training_crop_size": trained.view.crop_size},
        "post": trained.post.as_dict(), "width_target": trained.width_target,
    }


def print_results(label: str, results: Mapping[str, Mapping[str, dict]], metric: MetricSettings) -> list[str]:
    """One line per protocol and part: n, the protocol's accuracy and both IoU rules'."""
    from grasprepro.evaluation import PROTOCOL_IOU

    lines = []
    for protocol, parts in results.items():
        for part, r in parts.items():
            verdict = r[PROTOCOL_IOU[protocol]]
            lines.append(f"{label} {part} protocol={protocol} n={r['n']} correct={verdict['correct']} "
                         f"accuracy={verdict['accuracy']:.3f} (polygon IoU {r['exact']['accuracy']:.3f}, "
                         f"raster IoU {r['raster']['accuracy']:.3f})")
    return lines
