"""The CNN policy of the grasp trials: a trained checkpoint cropping each object standing above the table."""

from __future__ import annotations

import os

import numpy as np

from grasprepro import GraspReproError
from grasprepro.data.foreground import region_centers, table_depth
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.grasp import GraspRectangle

POLICY_SCALES = ("metric", "pixels")


class GraspPolicy:
    """The simulation's Policy: ``predict(rgb, depth, camera)`` → grasps, best first, in the frame's pixels.

    One crop per region standing above the table (connected in the depth image), centred on its
    centroid (the image centre when nothing stands above the table); the crops go through the
    network as one batch, each is decoded with the checkpoint's settings, and the grasps of all
    crops are ranked by quality. With one object this is one crop centred on it. The crop's size: ``scale="metric"`` cuts the square the network was trained on
    in metres (``view.crop_metres``, from the training dataset's camera) out of the frame, using
    the camera's metres per pixel at the table's depth, so objects appear at their training scale;
    ``scale="pixels"`` cuts the training crop's native pixel count (no metric scale needed; the
    scale then depends on how the two cameras compare). Decoding is the checkpoint's, as in evaluation.
    """

    def __init__(self, predictor: GraspPredictor, num_grasps: int = 5, scale: str = "metric") -> None:
        if scale not in POLICY_SCALES:
            raise GraspReproError(f"unknown policy scale {scale!r}; choose one of {', '.join(POLICY_SCALES)}")
        if scale == "metric" and predictor.view.crop_metres is None:
            raise GraspReproError(
                "policy scale 'metric' needs the training dataset's metric scale (its checkpoint has no crop_metres: "
                "set datasets.<name>.metres_per_pixel for a real dataset) or use scale 'pixels'")
        self.predictor = predictor
        self.num_grasps = num_grasps
        self.scale = scale

    def crop_size(self, depth: np.ndarray, camera) -> float:
        """The crop side in this frame's pixels."""
        if self.scale == "pixels":
            return float(self.predictor.view.crop_size)
        if camera is None:
            raise GraspReproError("policy scale 'metric' needs the camera that rendered the frame")
        return float(self.predictor.view.crop_metres / camera.metres_per_pixel(table_depth(depth)))

    def predict(self, rgb: np.ndarray, depth: np.ndarray, camera=None) -> list[GraspRectangle]:
        depth = np.asarray(depth, dtype=np.float32)
        rgb = None if rgb is None else np.ascontiguousarray(np.asarray(rgb)[..., :3], dtype=np.uint8)
        crop = self.crop_size(depth, camera)
        centers = region_centers(depth) or [None]
        prepared = [self.predictor.prepare(rgb, depth, center, crop) for center in centers]
        q, c, s, w = self.predictor.predict_maps(np.stack([x for x, _ in prepared]))
        grasps = [g for i, (_, view) in enumerate(prepared)
                  for g in self.predictor.decode((q[i], c[i], s[i], w[i]), view, self.num_grasps)]
        return sorted(grasps, key=lambda g: -g.quality)[: self.num_grasps]



def load_policy(checkpoint_path: str | os.PathLike, device: str = "cpu", dtype: str = "float32",
                num_grasps: int = 5, scale: str = "metric") -> GraspPolicy:
    """A trained checkpoint as a simulation policy (its training view, its decoder)."""
    return GraspPolicy(GraspPredictor.from_checkpoint(checkpoint_path, device=device, dtype=dtype), num_grasps, scale)
