"""Image and depth file I/O with clear errors; writers are atomic."""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path
from grasprepro.data.formats.pcd import pcd_depth, read_pcd


def _imread(path: Path, flags: int) -> np.ndarray:
    if not path.exists():
        raise GraspReproError(f"{path}: image file missing")
    image = cv2.imread(str(path), flags)
    if image is None:
        raise GraspReproError(f"{path}: cannot decode image (corrupted or not an image)")
    return image


def read_rgb(path: str | Path) -> np.ndarray:
    """A colour image as uint8 HxWx3 in RGB order."""
    image = _imread(Path(path), cv2.IMREAD_COLOR)
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def write_rgb(path: str | Path, rgb: np.ndarray, jpeg_quality: int = 95) -> None:
    """Write an RGB uint8 image (PNG or JPEG by suffix)."""
    params = [cv2.IMWRITE_JPEG_QUALITY, jpeg_quality] if Path(path).suffix.lower() in (".jpg", ".jpeg") else []
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2BGR), params):
            raise GraspReproError(f"{path}: cannot write image")


def read_gray(path: str | Path) -> np.ndarray:
    """A single-channel image (e.g. a mask) as stored, uint8 or uint16."""
    image = _imread(Path(path), cv2.IMREAD_UNCHANGED)
    if image.ndim != 2:
        raise GraspReproError(f"{path}: expected a single-channel image, got shape {image.shape}")
    return image


def write_gray(path: str | Path, image: np.ndarray) -> None:
    """Write a single-channel uint8 or uint16 PNG."""
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), image):
            raise GraspReproError(f"{path}: cannot write image")


def read_depth_tiff(path: str | Path) -> np.ndarray:
    """A float32 depth image in metres from a TIFF file."""
    depth = _imread(Path(path), cv2.IMREAD_UNCHANGED)
    if depth.ndim != 2 or depth.dtype != np.float32:
        raise GraspReproError(f"{path}: expected a float32 single-channel TIFF, got {depth.dtype} {depth.shape}")
    return depth


def write_depth_tiff(path: str | Path, depth: np.ndarray) -> None:
    """Write float32 depth (metres) as TIFF."""
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), np.ascontiguousarray(depth, dtype=np.float32)):
            raise GraspReproError(f"{path}: cannot write TIFF")


def inpaint_depth(depth: np.ndarray, missing: np.ndarray | None = None) -> np.ndarray:
    """Fill missing depth pixels with OpenCV's Navier–Stokes inpainting; valid pixels are returned unchanged.

    Missing means non-positive (0, or Jacquard stereo's −1) or not finite, unless `missing` is given.
    """
    depth = np.asarray(depth, dtype=np.float32)
    if missing is None:
        missing = ~np.isfinite(depth) | (depth <= 0)
    if not missing.any():
        return depth.copy()
    if missing.all():
        raise GraspReproError("depth image has no valid pixel to inpaint from")
    filled = np.where(missing, 0.0, depth).astype(np.float32)
    scale = float(np.abs(filled).max()) or 1.0
    padded = cv2.copyMakeBorder(filled / scale, 1, 1, 1, 1, cv2.BORDER_DEFAULT)
    mask = cv2.copyMakeBorder(missing.astype(np.uint8), 1, 1, 1, 1, cv2.BORDER_DEFAULT)
    result = cv2.inpaint(padded, mask, 1, cv2.INPAINT_NS)[1:-1, 1:-1] * scale
    return np.where(missing, result, depth).astype(np.float32)  # valid pixels exactly as given


DEPTH_MM_SUFFIXES = (".png",)
DEPTH_TIFF_SUFFIXES = (".tiff", ".tif")
DEPTH_PCD_SUFFIXES = (".txt", ".pcd")  # Cornell's ASCII point clouds (pcdXXXX.txt)


def read_depth(path: str | os.PathLike, inpaint: bool = True) -> np.ndarray:
    """Depth in metres (float32): a float32 TIFF in metres, a 16-bit PNG in millimetres, or a Cornell PCD
    (``pcdXXXX.txt``, converted as the dataset's ``convert_cornell_depth`` rule does).

    With `inpaint`, missing pixels (zero, negative, NaN) are filled as the dataset loaders do;
    an image without holes is returned as read, without a copy.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in DEPTH_TIFF_SUFFIXES:
        depth = read_depth_tiff(path)
    elif suffix in DEPTH_MM_SUFFIXES:
        raw = read_gray(path)
        if raw.dtype != np.uint16:
            raise GraspReproError(f"{path}: expected 16-bit depth in millimetres, got {raw.dtype}")
        depth = raw.astype(np.float32) * np.float32(1e-3)
    elif suffix in DEPTH_PCD_SUFFIXES:
        depth = pcd_depth(read_pcd(path), source=str(path))  # its holes are inpainted below
    else:
        raise GraspReproError(f"{path}: unknown depth file type {suffix!r} (expected .tiff in metres, 16-bit .png in mm "
                              "or a Cornell PCD .txt)")
    if inpaint:
        missing = ~(depth > 0)  # also true for NaN
        if missing.any():
            depth = inpaint_depth(depth, missing)
    return depth


def load_image_pair(rgb_path: str | os.PathLike | None, depth_path: str | os.PathLike, inpaint: bool = True) -> tuple[np.ndarray | None, np.ndarray]:
    """Read one RGB image (uint8 HxWx3, RGB order; None when `rgb_path` is None) and its depth (metres)."""
    depth = read_depth(depth_path, inpaint)
    if rgb_path is None:
        return None, depth
    rgb = read_rgb(rgb_path)
    if rgb.shape[:2] != depth.shape:
        raise GraspReproError(f"{depth_path}: depth {depth.shape} does not match RGB {rgb.shape[:2]} of {rgb_path}")
    return rgb, depth


# ---------------------------------------------------------------------------- views
