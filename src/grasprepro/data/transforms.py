"""From a dataset sample to a network input and its targets, as GR-ConvNet does.

The crop is a square of ``crop_size`` native pixels centred on the mean of all
ground-truth corners (kept inside the image), resized to ``input_size``. Training
augmentation rotates by a multiple of 90° about the crop centre and zooms by a
factor z ~ U(0.5, 1.0) (a crop of ``crop_size * z`` resized to the same input).
All of it is one affine map, applied to the images and to the rectangles alike.

Inputs: depth minus its mean, clipped to [-1, 1]; RGB / 255 minus its mean;
channel order depth, R, G, B (``channels="depth"`` gives depth only, for GG-CNN).

:func:`prepare_public_example` is the evaluation protocol ``public``: the public loaders' geometry
(GR-ConvNet's and GG-CNN's ``get_depth`` / ``get_rgb`` / ``get_gtbb``). The crop has an integer
top-left corner (the whole image when the crop covers it, as their Jacquard loader; else centred on
the int-cast mean of the rounded ground-truth corners, kept inside the image, as their Cornell loader);
the ground-truth corners are the annotation file's own points rounded to whole pixels where the format
stores corners (their Cornell ``load_from_cornell_file``; never refitted to a rectangle), else the
rectangles' corners (their Jacquard loader builds them from x;y;theta;w;h, as we do);
depth is normalised on the crop, then both images are resized with ``skimage.transform.resize``
(bilinear, anti-aliased when shrinking; RGB cast back to uint8 by truncation, as they do); the
ground-truth corners are offset, scaled by input/crop and cast to int (truncation, after the
``(p - c) + c`` of their ``rotate``/``zoom`` about c = input // 2).

:func:`prepare_foreground_example` is the evaluation protocol ``foreground``: the float geometry of
:func:`prepare_example`, but a crop that knows nothing of the labels, centred on the centroid of the depth
foreground (:mod:`grasprepro.data.foreground`), or on the image centre when nothing stands above the table.
Every example records what its crop is centred on (``crop_centre``, :data:`CROP_CENTRES`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from grasprepro import GraspReproError
from grasprepro.data.foreground import objects_center
from grasprepro.data.formats.sample import GraspSample
from grasprepro.grasp import GraspRectangle, grasp_target_maps, transform_corners

CHANNELS = ("rgbd", "depth")


@dataclass(frozen=True)
class ViewSettings:
    """How a dataset's images become network inputs: a square crop of `crop_size` native pixels
    resized to `input_size`; `crop_metres` is that crop's side on the table plane when the
    dataset's metric scale is known (the simulation policy crops its camera frame to it)."""

    crop_size: int
    input_size: int
    crop_metres: float | None = None

    @property
    def resize_factor(self) -> float:
        """Input pixels per native pixel."""
        return self.input_size / self.crop_size

    def as_dict(self) -> dict:
        return {"crop_size": self.crop_size, "input_size": self.input_size, "crop_metres": self.crop_metres}

    @classmethod
    def from_dict(cls, values: dict, where: str = "view settings") -> "ViewSettings":
        unknown = sorted(set(values) - {"crop_size", "input_size", "crop_metres"})
        if unknown or "crop_size" not in values or "input_size" not in values:
            raise GraspReproError(f"{where}: expected crop_size, input_size (and crop_metres), got {sorted(values)}")
        metres = values.get("crop_metres")
        return cls(int(values["crop_size"]), int(values["input_size"]), None if metres is None else float(metres))


@dataclass(frozen=True)
class View:
    """Which part of the image the network sees: crop centre (native px), crop side, rotation and zoom."""

    center: tuple[float, float]
    crop_size: float
    input_size: int
    rotation_k: int = 0
    zoom: float = 1.0

    def matrix(self) -> np.ndarray:
        """The 2x3 affine map from native pixel coordinates to input pixel coordinates."""
        scale = self.input_size / (self.crop_size * self.zoom)
        angle = self.rotation_k * math.pi / 2  # counter-clockwise on screen
        c, s = math.cos(angle) * scale, math.sin(angle) * scale
        # rotation CCW on screen with y down: x' = c*x + s*y, y' = -s*x + c*y
        linear = np.array([[c, s], [-s, c]])
        half = (self.input_size - 1) / 2.0
        offset = np.array([half, half]) - linear @ np.asarray(self.center, dtype=np.float64)
        return np.hstack([linear, offset[:, None]])

    def inverse(self) -> np.ndarray:
        """The 2x3 affine map from input coordinates back to native coordinates."""
        return cv2.invertAffineTransform(self.matrix())


#: Where an example's crop is centred (the per-image ``crop_centre`` column): on the ground truth, on the
#: depth foreground's centroid, or on the image centre (no foreground; or a public crop covering the image).
CROP_CENTRES = ("truth", "foreground", "image")


def keep_inside(center: tuple[float, float], shape: tuple[int, int], crop_size: float) -> tuple[float, float]:
    """`center` moved so a square crop of `crop_size` pixels around it stays inside an image of `shape`."""
    height, width = shape[:2]
    half = (crop_size - 1) / 2.0  # pixel centres: the crop spans [c - half, c + half]
    cx = float(np.clip(center[0], half, max(half, width - 1 - half)))
    cy = float(np.clip(center[1], half, max(half, height - 1 - half)))
    return cx, cy


def crop_center(sample: GraspSample, crop_size: float) -> tuple[float, float]:
    """Centre of the crop: the mean of all ground-truth corners, moved so the crop stays inside the image."""
    corners = np.concatenate([g.corners() for g in sample.grasps])
    cx, cy = corners.mean(axis=0)
    return keep_inside((float(cx), float(cy)), sample.shape, crop_size)


def foreground_center(sample: GraspSample, crop_size: float) -> tuple[tuple[float, float], str]:
    """A label-free crop centre and what it came from (:data:`CROP_CENTRES`): the centroid of the depth
    foreground (:func:`grasprepro.data.foreground.objects_center`), else the image centre; kept inside the image."""
    found = objects_center(sample.depth)
    height, width = sample.shape
    center, source = (found, "foreground") if found is not None else (((width - 1) / 2.0, (height - 1) / 2.0), "image")
    return keep_inside(center, sample.shape, crop_size), source


def warp(image: np.ndarray, view: View) -> np.ndarray:
    """Resample an image into the view (bilinear, edge pixels repeated)."""
    return cv2.warpAffine(image, view.matrix(), (view.input_size, view.input_size), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def transform_grasps(grasps: list[GraspRectangle], matrix: np.ndarray) -> list[GraspRectangle]:
    """Map rectangles with a 2x3 similarity transform (corners mapped, then refitted)."""
    return [GraspRectangle.from_corners(transform_corners(g.corners(), matrix), g.quality) for g in grasps]


def normalise_depth(depth: np.ndarray) -> np.ndarray:
    """Depth minus its mean, clipped to [-1, 1]."""
    return np.clip(depth - depth.mean(), -1.0, 1.0).astype(np.float32)


def normalise_rgb(rgb: np.ndarray) -> np.ndarray:
    """RGB scaled to [0, 1] minus its mean, as CxHxW."""
    img = rgb.astype(np.float32) / 255.0
    return (img - img.mean()).transpose(2, 0, 1)


def network_input(rgb: np.ndarray, depth: np.ndarray, channels: str = "rgbd") -> np.ndarray:
    """The float32 CxHxW network input from view-sized RGB and depth."""
    if channels not in CHANNELS:
        raise GraspReproError(f"unknown input channels {channels!r}; expected one of {', '.join(CHANNELS)}")
    d = normalise_depth(depth)[None]
    if channels == "depth":
        return d
    return np.concatenate([d, normalise_rgb(rgb)], axis=0)


@dataclass
class Example:
    """One prepared example: network input, target maps, grasps in input coordinates, and its view."""

    x: np.ndarray
    targets: dict[str, np.ndarray]
    grasps: list[GraspRectangle]
    view: View
    image_id: str
    truths: np.ndarray | None = None  # (N, 4, 2) ground-truth corners to judge against, when not the grasps' own
    crop_centre: str = "truth"  # what the crop is centred on (CROP_CENTRES)


def prepare_example(
    sample: GraspSample,
    settings: ViewSettings,
    channels: str = "rgbd",
    rotation_k: int = 0,
    zoom: float = 1.0,
    width_encoding: str = "scale150",
) -> Example:
    """Crop (centred on the ground truth), augment and normalise one sample and paint its training targets
    (width under `width_encoding`)."""
    crop_size = min(settings.crop_size, *sample.shape)
    view = View(crop_center(sample, crop_size), crop_size, settings.input_size, rotation_k, zoom)
    return example_in_view(sample, view, channels, width_encoding)


def prepare_foreground_example(sample: GraspSample, settings: ViewSettings, channels: str = "rgbd",
                               width_encoding: str = "scale150") -> Example:
    """An un-augmented example under the ``foreground`` protocol: :func:`prepare_example`'s geometry with the crop
    centred without the labels (:func:`foreground_center`); its ``crop_centre`` says on what."""
    crop_size = min(settings.crop_size, *sample.shape)
    center, source = foreground_center(sample, crop_size)
    example = example_in_view(sample, View(center, crop_size, settings.input_size), channels, width_encoding)
    example.crop_centre = source
    return example


def example_in_view(sample: GraspSample, view: View, channels: str = "rgbd", width_encoding: str = "scale150") -> Example:
    """`sample` warped into `view` (bilinear), normalised, its rectangles mapped and its targets painted."""
    rgb, depth = warp(sample.rgb, view), warp(sample.depth, view)
    grasps = transform_grasps(sample.grasps, view.matrix())
    targets = grasp_target_maps(grasps, (view.input_size, view.input_size), width_encoding)
    return Example(network_input(rgb, depth, channels), targets, grasps, view, sample.image_id)


def random_augmentation(rng: np.random.Generator) -> tuple[int, float]:
    """A rotation by a multiple of 90° and a zoom in U(0.5, 1.0), the GR-ConvNet training augmentation."""
    return int(rng.integers(4)), float(rng.uniform(0.5, 1.0))


# ---------------------------------------------------------------------------- the public loaders' geometry


def public_corners(sample: GraspSample) -> np.ndarray:
    """The ground-truth corners ``(N, 4, 2)`` as the public loaders read them: the file's own points rounded to
    whole pixels (Python's ``round``, half to even, as their ``_gr_text_to_no``) when the sample keeps them
    (``raw_corners``), else the rectangles' corners (formats storing centre, angle and size)."""
    if sample.raw_corners is not None:
        return np.round(np.asarray(sample.raw_corners, dtype=np.float64))
    return np.stack([g.corners() for g in sample.grasps])


def public_crop(sample: GraspSample, crop_size: int) -> tuple[int, int, int]:
    """The public loaders' crop: (left, top, side) in native pixels, integers.

    The whole image when the crop covers its shorter side (their Jacquard loader); otherwise centred on
    the int-cast mean of the ground-truth corners rounded to whole pixels, kept inside the image (their
    Cornell loader: ``left = max(0, min(cx - side // 2, W - side))``).
    """
    height, width = sample.shape
    side = int(min(crop_size, height, width))
    if side == min(height, width):
        return (width - side) // 2, (height - side) // 2, side
    corners = np.round(public_corners(sample)).reshape(-1, 2)
    cx, cy = (int(v) for v in corners.mean(axis=0))
    return max(0, min(cx - side // 2, width - side)), max(0, min(cy - side // 2, height - side)), side


def skimage_resize(image: np.ndarray, size: int) -> np.ndarray:
    """``skimage.transform.resize(image, (size, size), preserve_range=True)`` cast back to the image's dtype
    (truncation for uint8), and the image itself when it already has that size, as the public ``Image.resize``."""
    from skimage.transform import resize

    if image.shape[:2] == (size, size):
        return image
    return resize(image, (size, size), preserve_range=True).astype(image.dtype)


def public_truths(sample: GraspSample, left: int, top: int, factor: float, input_size: int) -> np.ndarray:
    """Ground-truth corners (N, 4, 2) as the public ``get_gtbb``: :func:`public_corners` offset, scaled, then
    cast to int about c = input // 2 (``((p - c) + c).astype(int)``, truncation toward zero)."""
    corners = public_corners(sample) - np.array([left, top], dtype=np.float64)
    if factor != 1.0:
        corners = corners * factor
    c = float(input_size // 2)
    return np.trunc((corners - c) + c)


def prepare_public_example(sample: GraspSample, settings: ViewSettings, channels: str = "rgbd",
                           width_encoding: str = "scale150") -> Example:
    """An un-augmented example under the ``public`` protocol (see the module docstring); its ``truths`` are
    the int-cast corners, its ``grasps`` those corners refitted (for the targets), its view the crop's map."""
    if channels not in CHANNELS:
        raise GraspReproError(f"unknown input channels {channels!r}; expected one of {', '.join(CHANNELS)}")
    left, top, side = public_crop(sample, settings.crop_size)
    size = settings.input_size
    depth = normalise_depth(sample.depth[top : top + side, left : left + side])
    x = skimage_resize(depth, size)[None]
    if channels == "rgbd":
        rgb = skimage_resize(np.ascontiguousarray(sample.rgb[top : top + side, left : left + side]), size)
        x = np.concatenate([x, normalise_rgb(rgb)], axis=0)
    truths = public_truths(sample, left, top, size / side, size)
    grasps = [GraspRectangle.from_corners(t) for t in truths]
    # input pixel i is native left + (i + 0.5) * side / size - 0.5 (skimage's pixel centres): a plain similarity
    view = View((left + (side - 1) / 2.0, top + (side - 1) / 2.0), side, size)
    targets = grasp_target_maps(grasps, (size, size), width_encoding)
    centre = "image" if side == min(sample.shape) else "truth"  # public_crop: the whole image, or on the truth
    return Example(x.astype(np.float32), targets, grasps, view, sample.image_id, truths, centre)
