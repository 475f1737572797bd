"""A reference-style inference pipeline, built the way the public GR-ConvNet code runs inference.

It is the comparison row of the timing harness, written here from the public code's
documented behaviour (not copied): every image is handled on its own, in float64 where
scikit-image puts it, with a round trip numpy → torch → numpy per image:

* read with imageio (``imageio.v2.imread``) — RGB PNG/JPEG, float32 TIFF depth (or
  16-bit PNG depth in mm);
* per image and per channel group: a rotation by the evaluation angle (0) about the
  crop centre with ``skimage.transform.rotate`` over the whole native image
  (``mode="symmetric"``, ``preserve_range``), the crop, normalisation, the evaluation
  "zoom" of factor 1 (``skimage.transform.resize`` to the same shape) and a resize to the
  network input when the crop is larger (``skimage.transform.resize``);
* ``torch.from_numpy`` of the concatenated channels, a float32 forward under ``no_grad``;
* post-processing on numpy copies: ``torch.atan2`` then ``.cpu().numpy()``, width × 150,
  ``skimage.filters.gaussian`` (σ 2, 2, 1; ``preserve_range``; float64);
* peaks with ``skimage.feature.peak_local_max(min_distance=20, threshold_abs=0.2)``;
* one rectangle per peak, mapped back to native image coordinates.

The crop's top-left corner is ``round(centre - (crop - 1) / 2)``, kept inside the image, so
that for ``crop_size == input_size`` it sees exactly the pixels of
:func:`grasprepro.evaluate.crops.inference_view`.
"""

from __future__ import annotations

import os
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import torch
from skimage.feature import peak_local_max
from skimage.filters import gaussian
from skimage.transform import resize, rotate

from grasprepro import GraspReproError
from grasprepro.data.transforms import ViewSettings
from grasprepro.grasp import WIDTH_SCALE, GraspRectangle
from grasprepro.models.spec import ModelSpec

EVAL_ROTATION_DEG = 0.0
EVAL_ZOOM = 1.0


def read_rgb(path: str | os.PathLike) -> np.ndarray:
    """RGB uint8 HxWx3 through imageio."""
    image = imageio.imread(path)
    if image.ndim != 3 or image.shape[2] < 3:
        raise GraspReproError(f"{path}: expected a colour image, got shape {image.shape}")
    return image[..., :3]


def read_depth(path: str | os.PathLike) -> np.ndarray:
    """Depth in metres through imageio: float TIFF as stored, 16-bit PNG divided by 1000."""
    image = imageio.imread(path)
    if Path(path).suffix.lower() == ".png":
        return image.astype(np.float32) / 1000.0
    return image


def crop_box(center: tuple[float, float], crop_size: int, shape: tuple[int, int]) -> tuple[int, int, int, int]:
    """``(top, left, bottom, right)`` of the square crop around ``center = (x, y)``, kept inside the image."""
    height, width = shape[:2]
    size = int(min(crop_size, height, width))
    left = int(round(center[0] - (size - 1) / 2.0))
    top = int(round(center[1] - (size - 1) / 2.0))
    left = max(0, min(left, width - size))
    top = max(0, min(top, height - size))
    return top, left, top + size, left + size


def _rotate(image: np.ndarray, center: tuple[float, float]) -> np.ndarray:
    return rotate(image, EVAL_ROTATION_DEG, center=center, mode="symmetric", preserve_range=True).astype(image.dtype)


def _zoom(image: np.ndarray) -> np.ndarray:
    rows = int(image.shape[0] * (1 - EVAL_ZOOM)) // 2
    cols = int(image.shape[1] * (1 - EVAL_ZOOM)) // 2
    kept = image[rows : image.shape[0] - rows, cols : image.shape[1] - cols].copy()
    return resize(kept, image.shape, mode="symmetric", preserve_range=True).astype(image.dtype)


def _resize(image: np.ndarray, size: int) -> np.ndarray:
    if image.shape[:2] == (size, size):
        return image
    return resize(image, (size, size) + image.shape[2:], preserve_range=True).astype(image.dtype)


def depth_input(depth: np.ndarray, center: tuple[float, float], box: tuple[int, int, int, int], size: int) -> np.ndarray:
    """Rotate, crop, normalise (mean-subtract, clip to [-1, 1]), zoom and resize one depth image."""
    top, left, bottom, right = box
    image = _rotate(depth, center)[top:bottom, left:right]
    image = np.clip(image - image.mean(), -1.0, 1.0)
    return _resize(_zoom(image), size)


def rgb_input(rgb: np.ndarray, center: tuple[float, float], box: tuple[int, int, int, int], size: int) -> np.ndarray:
    """Rotate, crop, zoom, resize, then scale to [0, 1] minus the mean, as CxHxW."""
    top, left, bottom, right = box
    image = _resize(_zoom(_rotate(rgb, center)[top:bottom, left:right]), size)
    image = image.astype(np.float32) / 255.0
    image -= image.mean()
    return image.transpose((2, 0, 1))


def post_process(outputs: tuple[torch.Tensor, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quality, angle and width maps as float64 numpy, each through ``skimage.filters.gaussian``."""
    quality, cos, sin, width = outputs
    q = quality.cpu().numpy().squeeze()
    angle = (torch.atan2(sin, cos) / 2.0).cpu().numpy().squeeze()
    w = width.cpu().numpy().squeeze() * WIDTH_SCALE
    return (gaussian(q, 2.0, preserve_range=True), gaussian(angle, 2.0, preserve_range=True),
            gaussian(w, 1.0, preserve_range=True))


def detect_grasps(q: np.ndarray, angle: np.ndarray, width: np.ndarray, num_grasps: int = 1,
                  min_distance: int = 20, threshold: float = 0.2) -> list[GraspRectangle]:
    """One grasp per ``peak_local_max`` peak (input pixel coordinates), jaw size half the opening."""
    peaks = peak_local_max(q, min_distance=min_distance, threshold_abs=threshold, num_peaks=num_grasps)
    grasps = []
    for row, col in peaks:
        length = float(width[row, col])
        grasps.append(GraspRectangle(float(col), float(row), float(angle[row, col]), length, length / 2.0, float(q[row, col])))
    return grasps


def to_native(grasps: list[GraspRectangle], box: tuple[int, int, int, int], size: int) -> list[GraspRectangle]:
    """Rectangles from input pixels back to native pixels (pixel centres: input i ↦ left + (i + ½)·scale − ½)."""
    top, left, bottom, _ = box
    scale = (bottom - top) / size
    offset = np.array([left, top], dtype=np.float64) + (scale - 1.0) / 2.0
    native = []
    for grasp in grasps:
        corners = grasp.corners() * scale + offset
        native.append(GraspRectangle.from_corners(corners, grasp.quality))
    return native


def reference_predict_files(model: torch.nn.Module, spec: ModelSpec, view: ViewSettings, rgb_path: str | os.PathLike | None,
                            depth_path: str | os.PathLike, center: tuple[float, float] | None = None,
                            num_grasps: int = 1, device: str | torch.device = "cpu") -> list[GraspRectangle]:
    """The whole reference-style pipeline for one image: files → grasps in native coordinates, best first.

    `model` must already be on `device` in eval mode; it runs in float32 as the public code runs it.
    """
    depth = read_depth(depth_path)
    height, width = depth.shape[:2]
    center = ((width - 1) / 2.0, (height - 1) / 2.0) if center is None else center
    box = crop_box(center, view.crop_size, depth.shape)
    channels = [depth_input(depth, center, box, view.input_size)[None]]
    if spec.channels != "depth":
        if rgb_path is None:
            raise GraspReproError(f"a {spec.label} model (input {spec.channels!r}) needs an RGB image")
        channels.append(rgb_input(read_rgb(rgb_path), center, box, view.input_size))
    x = torch.from_numpy(np.expand_dims(np.concatenate(channels, 0), 0).astype(np.float32)).to(device)
    with torch.no_grad():
        outputs = model(x)
    grasps = detect_grasps(*post_process(outputs), num_grasps=num_grasps)
    return to_native(grasps, box, view.input_size)
