"""The in-memory form of one annotated RGB-D image, whatever its on-disk format."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from grasprepro import GraspReproError
from grasprepro.grasp import GraspRectangle


@dataclass
class GraspSample:
    """One image: colour (uint8 HxWx3), depth in metres (float32 HxW) and its positive grasps."""

    image_id: str
    object_id: str
    rgb: np.ndarray
    depth: np.ndarray
    grasps: list[GraspRectangle]
    negatives: list[GraspRectangle] = field(default_factory=list)
    dropped_rectangles: int = 0  # rectangles skipped because a corner was NaN
    # (N, 4, 2) the annotation file's own corner points (x, y) of `grasps`, in order, when the format stores
    # corners (Cornell, multi-object); None when it stores centre, angle and size (Jacquard)
    raw_corners: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.raw_corners is not None and np.shape(self.raw_corners) != (len(self.grasps), 4, 2):
            raise GraspReproError(f"image {self.image_id}: raw_corners has shape {np.shape(self.raw_corners)}, "
                                  f"expected ({len(self.grasps)}, 4, 2) for its {len(self.grasps)} grasps")

    @property
    def shape(self) -> tuple[int, int]:
        return self.depth.shape[:2]
