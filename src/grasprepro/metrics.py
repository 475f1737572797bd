"""The rectangle metric (Jiang et al. 2011), the Wilson interval and the exact McNemar test.

A predicted grasp is correct when its angle is within 30° of some ground-truth
rectangle (modulo 180°) and its IoU with that same rectangle exceeds 0.25.
Two IoUs are offered: the exact polygon IoU (shapely) and the rasterised IoU that
the public GR-ConvNet code computes with ``skimage.draw.polygon``.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable

import numpy as np
import shapely
from shapely.geometry import Polygon

from grasprepro.grasp import angle_difference, as_corners, corner_angle

RectLike = "np.ndarray | GraspRectangle"


#: Precision grid (pixels) of the polygon overlay in :func:`rectangle_iou`.
OVERLAY_GRID = 1e-9


def rectangle_iou(a: RectLike, b: RectLike) -> float:
    """Exact IoU of two rectangles given as ``(4, 2)`` corner arrays (or GraspRectangles)."""
    pa, pb = Polygon(as_corners(a)), Polygon(as_corners(b))
    if not pa.is_valid:
        pa = pa.buffer(0)
    if not pb.is_valid:
        pb = pb.buffer(0)
    # GEOS's snap-rounding overlay (a fixed precision grid) is robust where the floating overlay is not: two
    # rectangles sharing nearly collinear edges got an empty intersection one way round and 80% the other
    union = shapely.union(pa, pb, grid_size=OVERLAY_GRID).area
    if union <= 0.0:
        return 0.0
    return float(min(1.0, max(0.0, shapely.intersection(pa, pb, grid_size=OVERLAY_GRID).area / union)))


def rectangle_iou_raster(a: RectLike, b: RectLike) -> float:
    """The rasterised IoU of the public GR-ConvNet code (``GraspRectangle.iou``), pixel for pixel.

    Each rectangle is drawn with ``skimage.draw.polygon`` (rows = y, columns = x) without an
    image shape, which keeps only pixels at non-negative coordinates: the parts of a rectangle
    left of x = 0 or above y = 0 are lost, as in the public code. IoU = pixels drawn by both /
    pixels drawn by either; 0 when either rectangle draws no pixel (the public code's bare
    ``except: return 0``). The angle test is :func:`grasp_correct`'s, not part of this IoU.
    """
    from skimage.draw import polygon

    ca, cb = as_corners(a), as_corners(b)
    rr1, cc1 = polygon(ca[:, 1], ca[:, 0])
    rr2, cc2 = polygon(cb[:, 1], cb[:, 0])
    if rr1.size == 0 or rr2.size == 0:
        return 0.0
    width = int(max(cc1.max(), cc2.max())) + 1
    first = np.unique(rr1.astype(np.int64) * width + cc1)
    second = np.unique(rr2.astype(np.int64) * width + cc2)
    both = np.intersect1d(first, second, assume_unique=True).size
    union = first.size + second.size - both
    return 0.0 if union == 0 else float(both / union)


def grasp_correct(
    pred: RectLike,
    truths: Iterable[RectLike],
    iou_threshold: float = 0.25,
    max_angle_deg: float = 30.0,
    iou: Callable[[RectLike, RectLike], float] = rectangle_iou,
) -> bool:
    """True when `pred` is within `max_angle_deg` (mod 180°) of a truth and their IoU exceeds the threshold."""
    pred_angle = corner_angle(as_corners(pred))
    limit = math.radians(max_angle_deg)
    for truth in truths:
        if angle_difference(pred_angle, corner_angle(as_corners(truth))) > limit + 1e-12:
            continue
        if iou(pred, truth) > iou_threshold:
            return True
    return False


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (scipy's implementation)."""
    if trials <= 0:
        raise ValueError("a Wilson interval needs at least one trial")
    from scipy.stats import binomtest  # here, not at the top: scipy.stats costs a training job 0.9 s to import

    ci = binomtest(int(successes), int(trials)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def exact_mcnemar_p(b: int, c: int) -> float:
    """The exact McNemar test's two-sided p-value: the binomial test of b of the b + c discordant pairs at 1/2 (scipy)."""
    if b + c == 0:
        return 1.0
    from scipy.stats import binomtest

    return float(binomtest(int(b), int(b + c), 0.5, alternative="two-sided").pvalue)
