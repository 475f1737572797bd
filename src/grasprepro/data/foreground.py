"""What stands above the table in a depth image: the label-free part of finding objects.

Depth is in metres everywhere in the harness (:class:`~grasprepro.data.formats.sample.GraspSample`: Cornell's
converted point clouds, Jacquard's TIFFs, the multi-object set's millimetre PNGs scaled by the loaders, the
simulator's frames), nearer surfaces smaller. The table is the farthest surface the overhead camera sees
(95th depth percentile); the foreground is every pixel at least ``min_height`` metres nearer. The simulation
policy crops on it (:class:`grasprepro.simulation.cnn_policy.GraspPolicy`) and so does the ``foreground`` evaluation
protocol (:func:`grasprepro.data.transforms.foreground_center`).
"""

from __future__ import annotations

import numpy as np

#: Height above the table (metres) from which a pixel counts as foreground.
MIN_HEIGHT_M = 0.01


def table_depth(depth: np.ndarray) -> float:
    """The z-depth of the table: the farthest surface the overhead camera sees (95th depth percentile)."""
    return float(np.percentile(depth, 95))


def foreground_mask(depth: np.ndarray, min_height: float = MIN_HEIGHT_M) -> np.ndarray:
    """Pixels at least `min_height` metres nearer than the table (boolean, the depth's shape)."""
    return depth < table_depth(depth) - min_height


def objects_center(depth: np.ndarray, min_height: float = MIN_HEIGHT_M) -> tuple[float, float] | None:
    """Centroid (x, y) of the pixels at least `min_height` metres nearer than the table, or None if there are none."""
    rows, cols = np.nonzero(foreground_mask(depth, min_height))
    if len(rows) == 0:
        return None
    return float(cols.mean()), float(rows.mean())


def region_centers(depth: np.ndarray, min_height: float = MIN_HEIGHT_M, min_pixels: int = 50) -> list[tuple[float, float]]:
    """Centroids (x, y) of the connected regions standing at least `min_height` above the table (at least
    `min_pixels` each), largest first; none when nothing stands above the table."""
    import cv2

    above = foreground_mask(depth, min_height).astype(np.uint8)
    count, _, stats, centroids = cv2.connectedComponentsWithStats(above, connectivity=8)
    regions = [(int(stats[i, cv2.CC_STAT_AREA]), i) for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= min_pixels]
    return [(float(centroids[i][0]), float(centroids[i][1])) for _, i in sorted(regions, key=lambda r: (-r[0], r[1]))]
