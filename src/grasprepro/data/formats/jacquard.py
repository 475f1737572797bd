"""The Jacquard dataset on disk.

Layout: ``<obj>/<i>_<obj>_RGB.png``, ``_perfect_depth.tiff``, ``_stereo_depth.tiff``
(float32 metres), ``_mask.png`` (255 on the object), ``_grasps.txt`` with lines
``x;y;theta;w;h`` in pixels of the square image (1024 in the real set); Windows
(CRLF) line endings are accepted. The real depth TIFFs are float32, LZW-compressed.
Stereo depth marks invalid pixels with −1: every non-positive or NaN depth pixel is
inpainted (as :func:`images.inpaint_depth`). The object id of an image is its folder
name.

Conventions implemented (those of the public loaders): ``theta`` is in degrees,
measured in image coordinates with y pointing down, so it turns clockwise on
screen; our angle (counter-clockwise on screen) is ``-radians(theta)``. ``w`` is the
jaw opening (our ``length``) and ``h`` the jaw size (our ``width``). Rectangles
stay in native pixels here; resizing to the network input scales them with the image.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.data.formats import images
from grasprepro.data.formats.sample import GraspSample
from grasprepro.grasp import GraspRectangle, wrap_angle

_RGB = re.compile(r"^(\d+)_(.+)_RGB\.png$")


DEPTH_KINDS = ("perfect", "stereo")


def check_depth_kind(depth_kind: str) -> None:
    """Raise unless `depth_kind` is ``perfect`` or ``stereo``."""
    if depth_kind not in DEPTH_KINDS:
        raise GraspReproError(f"unknown Jacquard depth kind {depth_kind!r} (perfect or stereo)")


def _image_id(path: Path) -> str:
    """``<obj>/<i>_<obj>`` from an RGB path; a file name that does not name its folder's object is an error."""
    match = _RGB.match(path.name)
    if match is None or match.group(2) != path.parent.name:
        raise GraspReproError(f"{path}: expected <obj>/<i>_<obj>_RGB.png with <obj> = {path.parent.name!r}")
    return f"{path.parent.name}/{match.group(1)}_{match.group(2)}"


def image_ids(root: str | Path) -> list[str]:
    """Every image id ``<obj>/<i>_<obj>`` under the root, sorted."""
    root = Path(root)
    ids = sorted(_image_id(p) for p in root.glob("*/*_RGB.png"))
    if not ids:
        raise GraspReproError(f"{root}: no Jacquard images (<obj>/<i>_<obj>_RGB.png) found")
    return ids


def object_of(image_id: str) -> str:
    """The object of an image id: its folder name."""
    return image_id.split("/")[0]


def path_of(root: str | Path, image_id: str, suffix: str) -> Path:
    """``<root>/<image_id>_<suffix>``, suffix e.g. ``RGB.png``, ``grasps.txt``."""
    return Path(root) / f"{image_id}_{suffix}"


def parse_grasps(text: str, source: str = "<text>") -> tuple[list[GraspRectangle], int]:
    """Parse ``x;y;theta;w;h`` lines; NaN lines are dropped and counted, malformed ones are errors."""
    grasps, dropped = [], 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        fields = line.split(";")
        if len(fields) != 5:
            raise GraspReproError(f"{source}:{lineno}: expected 'x;y;theta;w;h', got {line!r}")
        try:
            x, y, theta, w, h = (float(f) for f in fields)
        except ValueError:
            raise GraspReproError(f"{source}:{lineno}: not a number in {line!r}") from None
        values = (x, y, theta, w, h)
        if any(math.isnan(v) for v in values):
            dropped += 1
            continue
        if any(math.isinf(v) for v in values) or w < 0 or h < 0:
            raise GraspReproError(f"{source}:{lineno}: invalid grasp values {line!r}")
        grasps.append(GraspRectangle(x, y, float(wrap_angle(-math.radians(theta))), w, h))
    return grasps, dropped


def format_grasps(grasps: list[GraspRectangle]) -> str:
    """Grasps as Jacquard text lines."""
    return "".join(f"{g.x:.2f};{g.y:.2f};{-math.degrees(g.angle):.2f};{g.length:.2f};{g.width:.2f}\n" for g in grasps)


def read_grasp_file(path: str | Path) -> tuple[list[GraspRectangle], int]:
    """The grasps of one ``_grasps.txt`` and the number dropped for NaN; an absent or unreadable file is an error."""
    from grasprepro.data.formats.rectfiles import read_annotation_text

    return parse_grasps(read_annotation_text(path), str(path))


def image_files(root: str | Path, image_id: str, depth_kind: str = "perfect") -> tuple[Path, Path]:
    """The RGB file and the depth TIFF of `depth_kind` (perfect | stereo) of one image."""
    check_depth_kind(depth_kind)
    return path_of(root, image_id, "RGB.png"), path_of(root, image_id, f"{depth_kind}_depth.tiff")


def load_sample(root: str | Path, image_id: str, depth_kind: str = "perfect") -> GraspSample:
    """One Jacquard image; `depth_kind` is ``perfect`` or ``stereo`` (its invalid pixels, −1, inpainted)."""
    rgb_path, depth_path = image_files(root, image_id, depth_kind)
    rgb = images.read_rgb(rgb_path)
    depth = images.read_depth_tiff(depth_path)
    if depth.shape != rgb.shape[:2] or depth.shape[0] != depth.shape[1]:
        raise GraspReproError(f"{rgb_path}: Jacquard images must be square and match their depth")
    grasp_path = path_of(root, image_id, "grasps.txt")
    grasps, dropped = read_grasp_file(grasp_path)
    if not grasps:
        raise GraspReproError(f"{grasp_path}: no valid grasp")
    return GraspSample(image_id, object_of(image_id), rgb, images.inpaint_depth(depth), grasps, [], dropped)


def write_sample(root: str | Path, image_id: str, rgb: np.ndarray, perfect: np.ndarray, stereo: np.ndarray, mask: np.ndarray, grasps: list[GraspRectangle]) -> None:
    """Write one image in Jacquard's layout."""
    images.write_rgb(path_of(root, image_id, "RGB.png"), rgb)
    images.write_depth_tiff(path_of(root, image_id, "perfect_depth.tiff"), perfect)
    images.write_depth_tiff(path_of(root, image_id, "stereo_depth.tiff"), stereo)
    images.write_gray(path_of(root, image_id, "mask.png"), (mask > 0).astype(np.uint8) * 255)
    write_text_atomic(path_of(root, image_id, "grasps.txt"), format_grasps(grasps))
