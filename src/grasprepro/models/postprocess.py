"""From the network's four maps to grasp rectangles: GR-ConvNet's post-processing, one path for all.

Every caller — evaluation, training's validation, the simulation policy and timing —
decodes through :func:`decode_maps` with the :class:`PostSettings` stored in the checkpoint.

As the public code (``inference/post_process.py`` and ``detect_grasps``): quality and angle
are smoothed with a Gaussian of σ = 2, width with σ = 1, all with skimage's default border
(``mode='nearest'``, the edge pixel repeated); the angle is ½·atan2(sin 2θ, cos 2θ); width is
multiplied by 150; grasps are the local maxima of quality at least ``min_distance`` pixels
apart, more than ``threshold``, off the border, best first; a predicted rectangle's jaw size
is half its opening. A map with no peak above the threshold gives no grasp (a miss).

``peak_distance`` (a named setting): ``public`` keeps the published 20 px at any input size;
``scaled`` uses 20·input/224 (the same at 224; at reduced sizes it keeps the peaks as far
apart, relative to the image, as at 224).

The filters run through OpenCV (``cv2.GaussianBlur`` with skimage's kernel radius
``int(4σ + 0.5)`` and the replicated border; ``cv2.dilate`` with a square window as the
maximum filter): the same maps as skimage's ``gaussian`` to float32 rounding (< 1e-6).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Mapping

import cv2
import numpy as np
from scipy import ndimage

from grasprepro import GraspReproError
from grasprepro.grasp import WIDTH_SCALE, GraspRectangle

#: GR-ConvNet's minimum distance between peaks, in pixels, published for a 224-pixel input.
PEAK_DISTANCE_224 = 20
#: GR-ConvNet's quality threshold for a peak.
PEAK_THRESHOLD = 0.2
PEAK_DISTANCE_RULES = ("public", "scaled")
#: skimage's (and scipy's) default truncation of the Gaussian kernel, in standard deviations.
GAUSSIAN_TRUNCATE = 4.0
_CV2_FILTER_DTYPES = (np.uint8, np.uint16, np.int16, np.float32, np.float64)


def peak_distance(input_size: int, rule: str = "scaled") -> int:
    """The peak finder's minimum distance for an input size under `rule` (public: 20; scaled: 20·size/224)."""
    if rule not in PEAK_DISTANCE_RULES:
        raise GraspReproError(f"unknown peak_distance rule {rule!r}; choose one of {', '.join(PEAK_DISTANCE_RULES)}")
    if rule == "public":
        return PEAK_DISTANCE_224
    return max(1, round(PEAK_DISTANCE_224 * input_size / 224))


@dataclass(frozen=True)
class PostSettings:
    """The decoder's settings; a checkpoint carries the ones its evaluation, policy and timing use."""

    min_distance: int = PEAK_DISTANCE_224
    threshold: float = PEAK_THRESHOLD
    width_scale: float = WIDTH_SCALE  # the x150 of the public post-processing (grasprepro.grasp owns it)
    quality_sigma: float = 2.0
    angle_sigma: float = 2.0
    width_sigma: float = 1.0
    peak_distance_rule: str = "public"

    @classmethod
    def for_input(cls, input_size: int, rule: str) -> "PostSettings":
        """The public settings with the peak distance of `rule` at this input size."""
        return cls(min_distance=peak_distance(input_size, rule), peak_distance_rule=rule)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], where: str = "post-processing settings") -> "PostSettings":
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(values) - known)
        if unknown:
            raise GraspReproError(f"{where}: unknown key(s) {unknown}; expected {sorted(known)}")
        return cls(**dict(values))

    def as_dict(self) -> dict:
        return asdict(self)


def gaussian(image: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian filter of a 2-D map as float32, as skimage's ``gaussian(image, sigma)`` (border: nearest)."""
    image = np.ascontiguousarray(image, dtype=np.float32)
    radius = int(GAUSSIAN_TRUNCATE * sigma + 0.5)
    size = 2 * radius + 1
    return cv2.GaussianBlur(image, (size, size), sigmaX=sigma, sigmaY=sigma, borderType=cv2.BORDER_REPLICATE)


def maximum_filter(image: np.ndarray, size: int) -> np.ndarray:
    """Maximum over a `size` x `size` window, as ``scipy.ndimage.maximum_filter(image, size, mode="nearest")``."""
    if image.dtype.type not in _CV2_FILTER_DTYPES:
        return ndimage.maximum_filter(image, size=size, mode="nearest")
    kernel = np.ones((size, size), dtype=np.uint8)
    return cv2.dilate(np.ascontiguousarray(image), kernel, borderType=cv2.BORDER_REPLICATE)


def smooth_maps(quality: np.ndarray, cos: np.ndarray, sin: np.ndarray, width: np.ndarray,
                post: PostSettings = PostSettings()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Filtered quality, angle (radians) and width (pixels) maps from raw HxW head outputs."""
    q = gaussian(quality, post.quality_sigma)
    angle = gaussian(0.5 * np.arctan2(np.asarray(sin, np.float32), np.asarray(cos, np.float32)), post.angle_sigma)
    w = gaussian(np.asarray(width, dtype=np.float32) * post.width_scale, post.width_sigma)
    return q, angle, w


def find_peaks(quality: np.ndarray, min_distance: int = PEAK_DISTANCE_224, threshold: float = PEAK_THRESHOLD,
               num_peaks: int = 1) -> list[tuple[int, int]]:
    """Up to `num_peaks` (row, col) local maxima above `threshold`, best first, `min_distance` apart and off the border.

    As skimage's ``peak_local_max(q, min_distance, threshold_abs=threshold, num_peaks)`` with its default
    ``exclude_border=True``.
    """
    size = 2 * min_distance + 1
    quality = np.asarray(quality)
    is_max = (quality == maximum_filter(quality, size)) & (quality > threshold)
    border = min(min_distance, min(quality.shape) // 2 - 1)
    if border > 0:
        is_max[:border] = is_max[-border:] = False
        is_max[:, :border] = is_max[:, -border:] = False
    rows, cols = np.nonzero(is_max)
    order = np.argsort(-quality[rows, cols], kind="stable")
    peaks: list[tuple[int, int]] = []
    for i in order:
        r, c = int(rows[i]), int(cols[i])
        if all(max(abs(r - pr), abs(c - pc)) > min_distance for pr, pc in peaks):
            peaks.append((r, c))
            if len(peaks) == num_peaks:
                break
    return peaks


def decode_maps(quality: np.ndarray, cos: np.ndarray, sin: np.ndarray, width: np.ndarray,
                post: PostSettings = PostSettings(), num_grasps: int = 1) -> list[GraspRectangle]:
    """Grasp rectangles in input pixel coordinates from one image's raw head outputs, best first."""
    q, angle, w = smooth_maps(quality, cos, sin, width, post)
    grasps = []
    for r, c in find_peaks(q, post.min_distance, post.threshold, num_grasps):
        length = float(w[r, c])
        grasps.append(GraspRectangle(float(c), float(r), float(angle[r, c]), length, length / 2.0, float(q[r, c])))
    return grasps
