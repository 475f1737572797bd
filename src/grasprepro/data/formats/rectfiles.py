"""Cornell-style rectangle files: 4 lines per rectangle, each ``x y`` (floats).

Used by Cornell (``pcdXXXXcpos.txt`` / ``cneg.txt``) and by the multi-object
Cornell set. A rectangle with a NaN coordinate is dropped and counted; anything
else malformed raises :class:`GraspReproError` naming the file and the line.
Windows line endings and blank lines are accepted.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.grasp import GraspRectangle


def parse_rectangle_text(text: str, source: str = "<text>") -> tuple[list[np.ndarray], int]:
    """Parse rectangle text into ``(4, 2)`` corner arrays; returns (rectangles, number dropped for NaN)."""
    points: list[tuple[float, float, int]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        fields = line.split()
        if len(fields) != 2:
            raise GraspReproError(f"{source}:{lineno}: expected 2 numbers 'x y', got {raw.strip()!r}")
        try:
            x, y = float(fields[0]), float(fields[1])
        except ValueError:
            raise GraspReproError(f"{source}:{lineno}: not a number in {raw.strip()!r}") from None
        if math.isinf(x) or math.isinf(y):
            raise GraspReproError(f"{source}:{lineno}: infinite coordinate in {raw.strip()!r}")
        points.append((x, y, lineno))
    if len(points) % 4:
        last = points[-1][2] if points else 0
        raise GraspReproError(f"{source}:{last}: {len(points)} points is not a multiple of 4 (file truncated?)")
    rects, dropped = [], 0
    for i in range(0, len(points), 4):
        corners = np.array([p[:2] for p in points[i : i + 4]], dtype=np.float64)
        if np.isnan(corners).any():
            dropped += 1
            continue
        rects.append(corners)
    return rects, dropped


def read_annotation_text(path: str | Path) -> str:
    """The text of an annotation file (any format); an absent or unreadable file is an error naming it."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise GraspReproError(f"{path}: annotation file missing") from None
    except (UnicodeDecodeError, OSError) as error:
        raise GraspReproError(f"{path}: cannot read annotation file ({error})") from None


def read_rectangle_file(path: str | Path) -> tuple[list[np.ndarray], int]:
    """Read a rectangle file; an unreadable file is an error naming it."""
    return parse_rectangle_text(read_annotation_text(path), str(path))


class CornerGrasps(NamedTuple):
    """The rectangles of one file: refitted grasps, the file's own corners ``(N, 4, 2)`` (x, y) in the same
    order, and the number dropped for a NaN corner."""

    grasps: list[GraspRectangle]
    corners: np.ndarray
    dropped: int


def read_corner_grasps(path: str | Path) -> CornerGrasps:
    """A rectangle file as grasps (each refitted from its 4 corners) and the raw corners they came from."""
    rects, dropped = read_rectangle_file(path)
    corners = np.array(rects, dtype=np.float64).reshape(len(rects), 4, 2)
    return CornerGrasps([GraspRectangle.from_corners(c) for c in rects], corners, dropped)


def format_rectangles(rects: list[np.ndarray]) -> str:
    """Rectangles as Cornell text: 4 ``x y`` lines each."""
    return "".join(f"{x:.6g} {y:.6g}\n" for corners in rects for x, y in np.asarray(corners))


def write_rectangle_file(path: str | Path, rects: list[np.ndarray]) -> None:
    """Write rectangles in Cornell's format, atomically."""
    write_text_atomic(path, format_rectangles(rects))
