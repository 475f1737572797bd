"""The multi-object Cornell set (ivalab grasp_multiObject) on disk.

Files: ``rgb_XXXX.jpg`` (RGB), ``depth_XXXX.png`` next to it (16-bit, millimetres,
0 = missing) and ``rgb_XXXX_annotations.txt`` (Cornell's 4-line rectangle format) in a
folder named ``annotation`` (the dataset README's name) or ``annotations`` (the
repository's folder). The released archives unpack into their own folders
(``rgbd/``, ``grasp_multiObject-<commit>/annotations/``), so files are looked for in the
root and in folders up to two levels below it. Editor backups (``...txt~``, which the
repository holds) and any other name are ignored.

:func:`discover` is the one place that finds these files: the reader and the layout
check (``download.verify_layout``) both use it, so a layout that passes the check is
one the reader can index.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

import numpy as np

from grasprepro import GraspReproError
from grasprepro.data.formats import images, rectfiles
from grasprepro.data.formats.sample import GraspSample

ANNOTATION_FOLDERS = ("annotation", "annotations")
_RGB = re.compile(r"^rgb_(\d{4})\.jpg$")
_DEPTH = re.compile(r"^depth_(\d{4})\.png$")
_ANNOTATION = re.compile(r"^rgb_(\d{4})_annotations\.txt$")


class MultiFiles(NamedTuple):
    """The three files of one image."""

    rgb: Path
    depth: Path
    annotation: Path


def _candidates(root: Path) -> list[Path]:
    """Every file in `root` or in folders up to two levels below it, sorted."""
    return sorted(p for pattern in ("*", "*/*", "*/*/*") for p in root.glob(pattern) if p.is_file())


def _collect(files: list[Path], regex: re.Pattern, what: str, problems: list[str]) -> dict[str, Path]:
    """Image number → path for the files whose name matches `regex`; a number found twice is a problem."""
    found: dict[str, Path] = {}
    for path in files:
        match = regex.match(path.name)
        if match is None:
            continue
        number = match.group(1)
        if number in found:
            problems.append(f"{path}: duplicate {what} for image {number} (also {found[number]})")
            continue
        found[number] = path
    return found


def scan(root: str | Path) -> tuple[dict[str, MultiFiles], list[str]]:
    """The complete images under `root` and a list of problems (duplicates, missing companions)."""
    root = Path(root)
    if not root.is_dir():
        return {}, [f"{root}: folder does not exist"]
    problems: list[str] = []
    files = _candidates(root)
    rgbs = _collect(files, _RGB, "RGB image", problems)
    depths = _collect(files, _DEPTH, "depth image", problems)
    in_folders = [p for p in files if p.parent.name in ANNOTATION_FOLDERS]
    annotations = _collect(in_folders, _ANNOTATION, "annotation file", problems)
    found = {}
    for number, rgb in sorted(rgbs.items()):
        depth = rgb.parent / f"depth_{number}.png"
        if depths.get(number) != depth:
            where = f" (found {depths[number]})" if number in depths else ""
            problems.append(f"{depth}: missing (companion of {rgb}){where}")
        elif number not in annotations:
            problems.append(f"{root}: no rgb_{number}_annotations.txt in an annotation/ or annotations/ folder (for {rgb})")
        else:
            found[number] = MultiFiles(rgb, depth, annotations[number])
    for number in sorted(set(depths) - set(rgbs)):
        problems.append(f"{depths[number]}: depth image without rgb_{number}.jpg next to it")
    for number in sorted(set(annotations) - set(rgbs)):
        problems.append(f"{annotations[number]}: annotation file without an rgb_{number}.jpg")
    if not rgbs:
        problems.append(f"{root}: no multi-object images (rgb_XXXX.jpg, up to two folders down) found")
    return found, problems


def discover(root: str | Path) -> dict[str, MultiFiles]:
    """Image number (``XXXX``) → its files, sorted; any problem :func:`scan` finds is an error."""
    found, problems = scan(root)
    if problems:
        more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
        raise GraspReproError(problems[0] + more)
    return found


def image_ids(root: str | Path) -> list[str]:
    """Every ``XXXX`` image number under the root, sorted."""
    return sorted(discover(root))


def paths_of(root: str | Path, image_id: str) -> MultiFiles:
    """The RGB, depth and annotation paths of one image."""
    found = discover(root)
    if image_id not in found:
        raise GraspReproError(f"{root}: no multi-object image {image_id!r}")
    return found[image_id]


def read_rectangles(path: Path) -> rectfiles.CornerGrasps:
    """The valid rectangles of one annotation file, their raw corners and the number dropped for NaN corners."""
    return rectfiles.read_corner_grasps(path)


def load_sample(root: str | Path, image_id: str, files: MultiFiles | None = None) -> GraspSample:
    """One multi-object image; depth converted to metres and holes inpainted.

    `files` are the image's paths from :func:`discover` (looked up when not given). The
    set has no object ids: the sample's ``object_id`` is the image id.
    """
    rgb_path, depth_path, ann_path = files if files is not None else paths_of(root, image_id)
    rgb = images.read_rgb(rgb_path)
    raw = images.read_gray(depth_path)
    if raw.dtype != np.uint16:
        raise GraspReproError(f"{depth_path}: expected 16-bit depth in millimetres, got {raw.dtype}")
    if raw.shape != rgb.shape[:2]:
        raise GraspReproError(f"{depth_path}: depth {raw.shape} does not match RGB {rgb.shape[:2]}")
    rects = read_rectangles(ann_path)
    if not rects.grasps:
        raise GraspReproError(f"{ann_path}: no valid rectangle")
    depth = images.inpaint_depth(raw.astype(np.float32) / 1000.0)
    return GraspSample(image_id, image_id, rgb, depth, rects.grasps, [], rects.dropped, rects.corners)


def write_sample(root: str | Path, image_id: str, rgb: np.ndarray, depth_m: np.ndarray, rects: list[np.ndarray]) -> None:
    """Write one image in the grasp_multiObject layout (``rgbd/``, ``annotations/``)."""
    root = Path(root)
    rgb_path, depth_path = root / "rgbd" / f"rgb_{image_id}.jpg", root / "rgbd" / f"depth_{image_id}.png"
    ann_path = root / "annotations" / f"rgb_{image_id}_annotations.txt"
    images.write_rgb(rgb_path, rgb)
    images.write_gray(depth_path, np.clip(np.round(depth_m * 1000.0), 0, 65535).astype(np.uint16))
    rectfiles.write_rectangle_file(ann_path, rects)
