"""The Cornell grasping dataset on disk.

Layout: folders ``01`` .. ``10``; per image ``pcdXXXXr.png`` (RGB 640x480),
``pcdXXXX.txt`` (ASCII PCD: header, then points ``x y z rgb index``, millimetres),
``pcdXXXXcpos.txt`` / ``pcdXXXXcneg.txt`` (rectangles, see :mod:`rectfiles`).
Depth is made from the PCD: row = index // 640, col = index % 640,
depth = sqrt(x² + y² + z²) / 1000 metres, missing pixels inpainted, saved as
float32 ``pcdXXXXd.tiff``.

Object ids come only from ``z.txt`` (the dataset's processed-data files, described in
the second part of its README): one line per labelled rectangle, four
whitespace-separated fields ``image object description background`` (image id as four
digits ``0000``–``1034`` meaning ``pcdXXXX``, object id ``0``–``281``, a one-token
description, a background image id). It is placed by hand at ``<root>/z.txt``; without
it the dataset has no object ids (``read_object_ids`` returns None).

The format beside it: an object list ``cgd_objects.txt`` (tnikolla/robot-grasp-detection@2de3eed, the one public copy
of Cornell's object ids found), one line per rectangle, ``image-index object-id object-name background-id`` with the
index as four digits ``0000``-``1034`` and the background as ``pcdb_NNNN`` (:func:`parse_object_list`). Its index is
read as the image's pcd number (:data:`INDEX_READING`: a reading, not verified against the images). Placed at
``<root>/cgd_objects.txt`` instead of ``z.txt``, it gives the object ids; both at once is an error.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from grasprepro import GraspReproError
from grasprepro.data.formats import images, rectfiles
from grasprepro.data.formats.pcd import HEIGHT, WIDTH, pcd_depth, read_pcd, write_pcd
from grasprepro.data.formats.sample import GraspSample

_ID = re.compile(r"^pcd(\d{4})r\.png$")


def _image_id(path: Path) -> str | None:
    """The id of an RGB file ``NN/pcdNNxxr.png``; None for other names; an image outside its folder is an error."""
    match = _ID.match(path.name)
    if match is None:
        return None
    image_id = f"pcd{match.group(1)}"
    if path.parent.name != folder_of(image_id):
        raise GraspReproError(f"{path}: image {image_id} belongs in folder {folder_of(image_id)}, where the reader looks for its files")
    return image_id


def image_ids(root: str | Path) -> list[str]:
    """Every ``pcdXXXX`` id under the dataset root, sorted."""
    root = Path(root)
    ids = sorted(i for p in root.glob("[0-9][0-9]/pcd*r.png") if (i := _image_id(p)) is not None)
    if not ids:
        raise GraspReproError(f"{root}: no Cornell images (NN/pcdXXXXr.png) found")
    return ids


def folder_of(image_id: str) -> str:
    """The two-digit folder of an image id (pcd0123 → 01)."""
    return image_id[3:5]


def path_of(root: str | Path, image_id: str, suffix: str) -> Path:
    """The file ``<root>/NN/<image_id><suffix>``, e.g. suffix ``r.png``, ``.txt``, ``cpos.txt``, ``d.tiff``."""
    return Path(root) / folder_of(image_id) / f"{image_id}{suffix}"


Z_FILE = "z.txt"
_Z_IMAGE = re.compile(r"^\d{4}$")
_INTEGER = re.compile(r"^\d+$")


def image_number(image_id: str) -> int:
    """The number of a ``pcdXXXX`` image id (pcd0123 -> 123)."""
    return int(image_id[3:7])


def format_z_lines(rows: list[tuple[str, int, str, int]]) -> str:
    """``z.txt`` text: one line per labelled rectangle, ``image object description background``.

    `rows` holds ``(image_id, object_id, description, background_id)`` per rectangle (image ids
    as ``pcdXXXX``, written as the four digits the real file uses); a description must be one token.
    """
    lines = []
    for image_id, object_id, description, background in rows:
        if not description or any(ch.isspace() for ch in description):
            raise GraspReproError(f"z.txt description must be one token, got {description!r}")
        lines.append(f"{image_number(image_id):04d} {int(object_id)} {description} {int(background)}\n")
    return "".join(lines)


def write_z_file(root: str | Path, rows: list[tuple[str, int, str, int]]) -> None:
    """Write ``<root>/z.txt`` (see :func:`format_z_lines`), atomically."""
    from grasprepro.atomic import write_text_atomic

    write_text_atomic(Path(root) / Z_FILE, format_z_lines(rows))


def _z_fields(line: str, where: str) -> tuple[str, str]:
    """``(pcdXXXX, object id)`` from one z.txt line; malformed lines are errors naming `where`."""
    fields = line.split()
    if len(fields) != 4:
        raise GraspReproError(f"{where}: expected 4 fields 'image object description background', got {len(fields)} in {line.strip()!r}")
    image, obj, _description, background = fields
    if not _Z_IMAGE.match(image):
        raise GraspReproError(f"{where}: image id must be 4 digits (0000-1034), got {image!r}")
    for name, value in (("object", obj), ("background", background)):
        if not _INTEGER.match(value):
            raise GraspReproError(f"{where}: {name} id must be a non-negative integer, got {value!r}")
    return f"pcd{image}", str(int(obj))


def parse_z_text(text: str, source: str = "<z.txt>") -> dict[str, str]:
    """The image → object mapping (``pcdXXXX`` → object id) from z.txt text.

    Several lines per image are expected (one per labelled rectangle); an image whose
    lines name different objects is an error naming the line and the earlier one.
    """
    mapping: dict[str, str] = {}
    first_line: dict[str, int] = {}
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        image_id, obj = _z_fields(line, f"{source}:{lineno}")
        if image_id in mapping and mapping[image_id] != obj:
            raise GraspReproError(
                f"{source}:{lineno}: image {image_id[3:]} has object {obj}, but line {first_line[image_id]} gives object {mapping[image_id]}"
            )
        mapping.setdefault(image_id, obj)
        first_line.setdefault(image_id, lineno)
    if not mapping:
        raise GraspReproError(f"{source}: no z.txt lines (expected 'image object description background' per rectangle)")
    return mapping


def z_path(root: str | Path) -> Path:
    """Where the Cornell object ids are read from: ``<root>/z.txt``."""
    return Path(root) / Z_FILE


def object_ids_path(root: str | Path) -> Path | None:
    """Where the object ids are read from: ``<root>/z.txt`` or ``<root>/cgd_objects.txt``; None when neither is there;
    both is an error (two sources of one fact)."""
    present = [p for p in (z_path(root), object_list_path(root)) if p.exists()]
    if len(present) > 1:
        raise GraspReproError(f"{Path(root)}: both {Z_FILE} and {OBJECT_LIST_FILE} give object ids; keep one")
    return present[0] if present else None


def read_object_ids(root: str | Path) -> dict[str, str] | None:
    """The image → object mapping from ``<root>/z.txt`` or ``<root>/cgd_objects.txt``; None when neither is there."""
    path = object_ids_path(root)
    if path is None:
        return None
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except (UnicodeDecodeError, OSError) as error:
        raise GraspReproError(f"{path}: cannot read the object ids ({error})") from None
    if path.name == OBJECT_LIST_FILE:
        return {line.image_id: line.object_id for line in parse_object_list(text, str(path))}
    return parse_z_text(text, str(path))


OBJECT_LIST_FILE = "cgd_objects.txt"
#: The images Cornell distributes: ids 0100-0949 and 1000-1034 in folders 01..10 (885; config/datasets.yaml's layout).
DISTRIBUTED_RANGES = ((100, 949), (1000, 1034))
_BACKGROUND = re.compile(r"^pcdb_\d{4}$")
#: How an object list's image index maps to an image, and how far that is established.
INDEX_READING = ("index i is image pcd{i:04d}: the list's indices run 0000-1034 with none missing, the 1,035 images the "
                 "original Cornell set numbered (the 885 distributed are 0100-0949 and 1000-1034), so an index over the "
                 "885 alone would end at 0884; not verified against the images, whose rectangle files are not available "
                 "here")


def distributed_ids() -> list[str]:
    """The 885 image ids Cornell distributes, sorted."""
    return [f"pcd{i:04d}" for lo, hi in DISTRIBUTED_RANGES for i in range(lo, hi + 1)]


@dataclass(frozen=True)
class ObjectListLine:
    """One line of an object list: its line number, the image index as written, object id, name, background."""

    line: int
    index: int
    object_id: str
    name: str
    background: str

    @property
    def image_id(self) -> str:
        """The image this line is about, by :data:`INDEX_READING`."""
        return f"pcd{self.index:04d}"


def parse_object_list(text: str, source: str = "<cgd_objects.txt>") -> list[ObjectListLine]:
    """The lines of an object list (``image-index object-id object-name background-id``); a malformed line, or an
    image whose lines name two objects or two backgrounds, is an error naming the line (and the earlier one)."""
    lines: list[ObjectListLine] = []
    first: dict[int, ObjectListLine] = {}
    for number, raw in enumerate(text.split("\n"), start=1):
        line = raw[:-1] if raw.endswith("\r") else raw
        if not line:
            if number == text.count("\n") + 1:
                continue  # the end of the file
            raise GraspReproError(f"{source}:{number}: a blank line in the object list")
        fields = line.split()
        if len(fields) != 4:
            raise GraspReproError(f"{source}:{number}: expected 4 fields 'image-index object-id object-name background-id', "
                                  f"got {len(fields)} in {line.strip()!r}")
        index, obj, name, background = fields
        if not _Z_IMAGE.match(index):
            raise GraspReproError(f"{source}:{number}: image index must be 4 digits (0000-1034), got {index!r}")
        if not _INTEGER.match(obj):
            raise GraspReproError(f"{source}:{number}: object id must be a non-negative integer, got {obj!r}")
        if not _BACKGROUND.match(background):
            raise GraspReproError(f"{source}:{number}: background id must be pcdb_NNNN, got {background!r}")
        entry = ObjectListLine(number, int(index), str(int(obj)), name, background)
        earlier = first.setdefault(entry.index, entry)
        if (earlier.object_id, earlier.background) != (entry.object_id, entry.background):
            raise GraspReproError(f"{source}:{number}: image index {index} has object {entry.object_id} on {background}, but "
                                  f"line {earlier.line} gives object {earlier.object_id} on {earlier.background}")
        lines.append(entry)
    if not lines:
        raise GraspReproError(f"{source}: no object list lines")
    return lines


def object_list_path(root: str | Path) -> Path:
    return Path(root) / OBJECT_LIST_FILE


def pcd_to_depth(frame: pd.DataFrame, shape: tuple[int, int] = (HEIGHT, WIDTH), source: str = "<pcd>") -> np.ndarray:
    """Depth in metres from PCD points (:func:`grasprepro.data.formats.pcd.pcd_depth`), missing pixels inpainted."""
    return images.inpaint_depth(pcd_depth(frame, shape, source))


def convert_pcd_file(pcd_path: str | Path, tiff_path: str | Path) -> None:
    """Convert one ``pcdXXXX.txt`` to ``pcdXXXXd.tiff``."""
    images.write_depth_tiff(tiff_path, pcd_to_depth(read_pcd(pcd_path), source=str(pcd_path)))


def _object_id(root: str | Path, image_id: str, object_ids: dict[str, str] | None) -> str:
    """The image's object id; the image id itself only when the dataset has no object ids (None)."""
    if object_ids is None:
        return image_id
    if image_id not in object_ids:
        raise GraspReproError(f"{object_ids_path(root)}: no object id for image {image_id} (the object ids must cover "
                              "every image)")
    return object_ids[image_id]


def image_files(root: str | Path, image_id: str) -> tuple[Path, Path]:
    """The RGB file and the converted depth TIFF of one image."""
    return path_of(root, image_id, "r.png"), path_of(root, image_id, "d.tiff")


def load_sample(root: str | Path, image_id: str, object_ids: dict[str, str] | None = None) -> GraspSample:
    """One Cornell image with its converted depth (``pcdXXXXd.tiff``, made by the convert rule) and rectangles.

    `object_ids` is the z.txt mapping, or None when the dataset has none: the sample's
    ``object_id`` is then the image id (each image stands for itself).
    """
    rgb_path, depth_path = image_files(root, image_id)
    rgb = images.read_rgb(rgb_path)
    depth = images.read_depth_tiff(depth_path)
    if depth.shape != rgb.shape[:2]:
        raise GraspReproError(f"{depth_path}: depth {depth.shape} does not match RGB {rgb.shape[:2]}")
    positives = rectfiles.read_corner_grasps(path_of(root, image_id, "cpos.txt"))
    negatives = rectfiles.read_corner_grasps(path_of(root, image_id, "cneg.txt")).grasps
    if not positives.grasps:
        raise GraspReproError(f"{path_of(root, image_id, 'cpos.txt')}: no valid positive rectangle")
    obj = _object_id(root, image_id, object_ids)
    return GraspSample(image_id, obj, rgb, depth, positives.grasps, negatives, positives.dropped, positives.corners)


def write_sample(root: str | Path, image_id: str, rgb: np.ndarray, points: np.ndarray, positives: list[np.ndarray], negatives: list[np.ndarray]) -> None:
    """Write one image in Cornell's layout (RGB PNG, PCD, cpos, cneg); depth comes later from the PCD."""
    images.write_rgb(path_of(root, image_id, "r.png"), rgb)
    write_pcd(path_of(root, image_id, ".txt"), points)
    rectfiles.write_rectangle_file(path_of(root, image_id, "cpos.txt"), positives)
    rectfiles.write_rectangle_file(path_of(root, image_id, "cneg.txt"), negatives)


def depth_to_points(ray_depth_m: np.ndarray, rgb: np.ndarray, camera, keep: np.ndarray) -> np.ndarray:
    """PCD points (mm, camera frame; packed rgb; pixel index) for the pixels in `keep`, from ray distance in metres."""
    height, width = ray_depth_m.shape
    rows, cols = np.nonzero(keep)
    direction = camera.pixel_to_camera(cols.astype(float), rows.astype(float), np.ones(len(rows)))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    xyz = direction * ray_depth_m[rows, cols, None] * 1000.0
    r, g, b = (rgb[rows, cols, i].astype(np.uint32) for i in range(3))
    packed = ((r << 16) | (g << 8) | b).astype(np.float64)  # written as a number, as in the real files
    return np.column_stack([xyz, packed, rows * width + cols])
