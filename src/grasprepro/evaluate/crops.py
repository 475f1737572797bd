"""The crop the network sees at inference: its centre and size in the native image, and the prepared input.

The crop is cut and resized with the same :class:`~grasprepro.data.transforms.View` and
:func:`~grasprepro.data.transforms.warp` as training, and normalised the same way.
"""

from __future__ import annotations

import numpy as np

from grasprepro import GraspReproError
from grasprepro.data.transforms import View, ViewSettings, network_input, warp
from grasprepro.models.spec import ModelSpec


def image_center(shape: tuple[int, int]) -> tuple[float, float]:
    """The centre ``(x, y)`` of an image of `shape` (rows, cols), in pixel-centre coordinates."""
    height, width = shape[:2]
    return (width - 1) / 2.0, (height - 1) / 2.0


def inference_view(settings: ViewSettings, shape: tuple[int, int], center: tuple[float, float] | None = None,
                   crop_size: float | None = None) -> View:
    """The crop the network sees: `crop_size` (default ``settings.crop_size``) native px, at most the image,
    around `center`, kept inside the image; resized to ``settings.input_size``."""
    height, width = shape[:2]
    crop = float(min(settings.crop_size if crop_size is None else crop_size, height, width))
    cx, cy = image_center(shape) if center is None else (float(center[0]), float(center[1]))
    half = (crop - 1) / 2.0
    cx = float(np.clip(cx, half, width - 1 - half))
    cy = float(np.clip(cy, half, height - 1 - half))
    return View((cx, cy), crop, settings.input_size)


def prepare_input(spec: ModelSpec, settings: ViewSettings, rgb: np.ndarray | None, depth: np.ndarray,
                  center: tuple[float, float] | None = None, crop_size: float | None = None) -> tuple[np.ndarray, View]:
    """Crop, resize and normalise one RGB-D image as in training: the CxHxW input and its view."""
    if rgb is None and spec.channels != "depth":
        raise GraspReproError(f"a {spec.label} model (input {spec.channels!r}) needs an RGB image")
    view = inference_view(settings, depth.shape, center, crop_size)
    rgb_view = warp(rgb, view) if spec.channels != "depth" else None
    return network_input(rgb_view, warp(depth, view), spec.channels), view


# ---------------------------------------------------------------------------- model preparation
