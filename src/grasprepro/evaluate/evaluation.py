"""The rectangle metric over a set of images, through the one inference path.

Each image is cropped as in training (centred on its ground truth, no augmentation) at the
predictor's view; the maps come from :meth:`GraspPredictor.predict_maps` and are decoded by
:meth:`GraspPredictor.decode_input` (the checkpoint's :class:`~grasprepro.models.postprocess.PostSettings`),
exactly as the simulation policy and the timing decode them. An image counts as correct when
any of its top-k grasps passes :func:`grasp_correct` against the image's ground-truth rectangles
(in the same input coordinates; IoU and angle are unchanged by the crop's similarity transform).
Both IoUs are reported: exact polygons (shapely) and the rasterised IoU of the public GR-ConvNet code.

The evaluation protocol (:data:`grasprepro.evaluate.protocol.PROTOCOLS`, the config's ``evaluation.protocol``) says how images
become inputs, what the ground truth is and which IoU decides an image's verdict:

- ``exact``: the harness's float geometry (:func:`~grasprepro.data.transforms.prepare_example`: one
  bilinear affine warp, float ground-truth corners) judged with the exact polygon IoU;
- ``public``: the public loaders (:func:`~grasprepro.data.transforms.prepare_public_example`: an integer
  crop, scikit-image's anti-aliased resize, depth normalised before resizing, ground-truth corners
  cast to int as their ``get_gtbb`` does, Cornell-format ones the file's own points rounded, never
  refitted) judged with their rasterised IoU;
- ``foreground``: ``exact``'s geometry and IoU, but a crop that knows nothing of the labels
  (:func:`~grasprepro.data.transforms.prepare_foreground_example`: centred on the centroid of the depth
  foreground, or the image centre when none). ``exact`` and ``public`` centre the crop on the ground
  truth, which leaks the labels' position into the input.

:func:`protocol_preparer` is the one place that says how each protocol prepares an example; every
per-image row records what its crop was centred on (``crop_centre``: truth | foreground | image).

``evaluation.also_protocols`` lists protocols reported beside the headline one (a "protocol
sensitivity"); each row of every result says which protocol it was judged under.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable, Sequence

import numpy as np
import pandas as pd
import torch
import torch.nn.functional as F

from grasprepro import GraspReproError
from grasprepro.data.transforms import (
    CROP_CENTRES,
    Example,
    prepare_example,
    prepare_foreground_example,
    prepare_public_example,
)
from grasprepro.evaluate.metric import MetricSettings, check_protocol
from grasprepro.evaluate.protocol import PROTOCOL_IOU
from grasprepro.grasp import GraspRectangle
from grasprepro.metrics import grasp_correct, rectangle_iou, rectangle_iou_raster

MAP_NAMES = ("quality", "cos", "sin", "width")
#: How each protocol prepares an un-augmented example: (sample, view, channels, width_encoding) -> Example.
PREPARERS: dict[str, Callable[..., Example]] = {"public": prepare_public_example, "exact": prepare_example,
                                                 "foreground": prepare_foreground_example}


def protocol_preparer(protocol: str) -> Callable[..., Example]:
    """The function that prepares an un-augmented example under `protocol`:
    ``prepare(sample, view, channels, width_encoding=...)``."""
    return PREPARERS[check_protocol(protocol)]


def split_maps(maps: torch.Tensor | Sequence[torch.Tensor]) -> tuple[torch.Tensor, ...]:
    """The four (B, 1, H, W) maps from a model's outputs or from one stacked (B, 4, H, W) tensor."""
    if isinstance(maps, torch.Tensor):
        return tuple(maps[:, i : i + 1] for i in range(4))
    return tuple(maps)


def grasp_loss(outputs: torch.Tensor | Sequence[torch.Tensor], targets: torch.Tensor) -> torch.Tensor:
    """Smooth-L1 loss on each of the four maps, summed (GR-ConvNet's loss)."""
    return sum(F.smooth_l1_loss(out.float(), targets[:, i : i + 1]) for i, out in enumerate(split_maps(outputs)))


def target_tensor(examples: Sequence[Example]) -> torch.Tensor:
    """The (B, 4, H, W) training targets of prepared examples."""
    return torch.from_numpy(np.stack([np.stack([e.targets[n] for n in MAP_NAMES]) for e in examples]))


def judge_example(example: Example, grasps: list[GraspRectangle], metric: MetricSettings) -> dict:
    """One per-image row: the top grasp, whether the top-k pass the metric under both IoUs against the
    example's ground truth, and the verdict of the metric's protocol (``correct``)."""
    grasps = grasps[: metric.num_grasps]
    truths = list(example.truths) if example.truths is not None else [g.corners() for g in example.grasps]
    kwargs = {"iou_threshold": metric.iou_threshold, "max_angle_deg": metric.max_angle_deg}
    exact = any(grasp_correct(g.corners(), truths, iou=rectangle_iou, **kwargs) for g in grasps)
    raster = any(grasp_correct(g.corners(), truths, iou=rectangle_iou_raster, **kwargs) for g in grasps)
    top = grasps[0] if grasps else None
    return {
        "image_id": example.image_id,
        "protocol": metric.protocol,
        "crop_centre": example.crop_centre,
        "n_truths": len(truths),
        "n_predicted": len(grasps),
        "pred_x": top.x if top else math.nan,
        "pred_y": top.y if top else math.nan,
        "pred_angle_deg": math.degrees(top.angle) if top else math.nan,
        "pred_length": top.length if top else math.nan,
        "pred_quality": top.quality if top else math.nan,
        "max_iou": max((rectangle_iou(top.corners(), t) for t in truths), default=0.0) if top else 0.0,
        "correct": raster if PROTOCOL_IOU[metric.protocol] == "raster" else exact,
        "correct_polygon": exact,
        "correct_raster": raster,
    }


def score_examples(predictor, examples: Sequence[Example], metric: MetricSettings, batch_size: int = 8,
                   with_loss: bool = False) -> tuple[pd.DataFrame, float | None]:
    """Per-image results (and, with `with_loss`, the mean loss against the examples' targets).

    `predictor` is a :class:`grasprepro.evaluate.predictor.GraspPredictor`; one forward per batch gives
    both the decoded grasps and the loss.
    """
    batches = (examples[start : start + batch_size] for start in range(0, len(examples), batch_size))
    return score_batches(predictor, batches, metric, with_loss)


def score_batches(predictor, batches: Iterable[Sequence[Example]], metric: MetricSettings,
                  with_loss: bool = False) -> tuple[pd.DataFrame, float | None]:
    """:func:`score_examples` over examples that come in `batches` (one forward pass each), e.g. from a loader."""
    rows, total, n = [], 0.0, 0
    for batch in batches:
        batch_rows, batch_loss = score_batch(predictor, list(batch), metric, with_loss)
        rows += batch_rows
        total += batch_loss
        n += len(batch_rows)
    loss = total / max(n, 1) if with_loss else None
    return pd.DataFrame(rows), loss


def score_batch(predictor, batch: Sequence[Example], metric: MetricSettings, with_loss: bool = False) -> tuple[list[dict], float]:
    """The per-image rows of one batch through one forward pass, and (with `with_loss`) the batch's loss times
    its size (0.0 without); :func:`score_examples` over batches of its `batch_size`."""
    stacked = predictor.forward(predictor.to_tensor(np.stack([e.x for e in batch])))
    loss = float(grasp_loss(stacked, target_tensor(batch).to(stacked.device))) * len(batch) if with_loss else 0.0
    maps = stacked.cpu().numpy()
    rows = [judge_example(example, predictor.decode_input(m, metric.num_grasps), metric) for example, m in zip(batch, maps)]
    return rows, loss


def accuracy_summary(per_image: pd.DataFrame) -> dict:
    """Correct images and accuracy under both IoU rules against the examples' ground truth: ``exact`` (polygon
    IoU) and ``raster`` (the public code's); a protocol's verdict is ``PROTOCOL_IOU[protocol]``. The counts are
    all a confidence interval needs: the accuracy table adds the Wilson interval (:mod:`grasprepro.report.results`),
    so an evaluation job does not import scipy.stats. ``crop_centres`` counts the images by what their crop was
    centred on (:data:`CROP_CENTRES`)."""
    n = int(len(per_image))
    summary: dict = {"n": n}
    if "crop_centre" in per_image:
        counts = per_image["crop_centre"].value_counts()
        summary["crop_centres"] = {c: int(counts.get(c, 0)) for c in CROP_CENTRES if counts.get(c, 0)}
    for column, key in (("correct_polygon", "exact"), ("correct_raster", "raster")):
        k = int(per_image[column].sum()) if n else 0
        summary[key] = {"correct": k, "accuracy": k / n if n else math.nan}
    return summary


def median_opening(examples: Iterable[Example]) -> float:
    """The median ground-truth jaw opening (input pixels) over the examples' rectangles (an iterable is read once,
    one example at a time)."""
    lengths = [g.length for e in examples for g in e.grasps]
    if not lengths:
        raise GraspReproError("no ground-truth rectangles to take a median opening from")
    return float(np.median(lengths))


def centre_grasp(example: Example, length: float, metric: MetricSettings = MetricSettings()) -> dict:
    """The centre baseline's per-image row for one example: one horizontal grasp of opening `length` at the crop
    centre (jaw size half the opening, as a decoded grasp)."""
    c = (example.view.input_size - 1) / 2.0
    return judge_example(example, [GraspRectangle(c, c, 0.0, length, length / 2.0, 1.0)], metric)
