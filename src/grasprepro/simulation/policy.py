"""Grasp policies: what turns a rendered RGB-D frame into ranked grasp rectangles.

A policy implements :class:`Policy`. Two kinds exist:

* ``heuristic`` (:class:`HeuristicPolicy`): a geometric baseline that needs no
  training. It reads heights above the table from the depth image, cuts the
  above-table pixels into regions at height steps, and grasps each region across
  its minor axis (PCA of the region's pixels) with a jaw opening of the region's
  minor extent plus a margin on each side. Regions that fit the gripper come
  first, the highest (least likely to be under something) first among them.
* a checkpoint: a trained network, loaded by :func:`grasprepro.simulation.cnn_policy.load_policy`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import cv2
import numpy as np

from grasprepro import GraspReproError
from grasprepro.data.scene import Camera
from grasprepro.grasp import GraspRectangle, wrap_angle
from grasprepro.provenance import Provenance
from grasprepro.simulation.policy_kinds import HEURISTIC
from grasprepro.simulation.robot import GRIPPER_MAX_OPENING


class Policy(Protocol):
    """Predicts grasps in a rendered frame: best first, pixel coordinates of that frame."""

    def predict(self, rgb: np.ndarray, depth: np.ndarray, camera: Camera) -> list[GraspRectangle]:
        ...


def height_map(depth: np.ndarray, camera: Camera) -> np.ndarray:
    """World height (metres) of every pixel of a z-depth image."""
    h, w = depth.shape
    ys, xs = np.mgrid[0:h, 0:w]
    points = camera.pixel_to_camera(xs, ys, depth.astype(np.float64))
    pose = camera.camera_to_world()
    return points @ pose[2, :3] + pose[2, 3]


@dataclass(frozen=True)
class HeuristicPolicy:
    """Geometric baseline: grasp the highest region that fits the gripper across its minor axis.

    Ranking: regions whose opening fits the gripper first; among them, higher tops
    first (in `height_bin` steps), then larger regions.

    * Table height: the `table_percentile` percentile of all pixel heights.
    * Object pixels: more than `min_height` above the table.
    * Regions: object pixels split where neighbouring heights differ by more than
      `edge_step` (a 3x3 max − min), 4-connected, at least `min_area` m² in size;
      a connected group of object pixels in which no such region is big enough
      (e.g. a hollow part seen from its open side) counts as one region.
    * Grasp: centre = the region's centroid, or the most interior pixel of the
      region with its holes filled when the centroid falls outside that; jaw axis =
      the minor principal axis of the region's pixels; opening = the region's
      extent along that axis + 2 × `margin`; jaw size = `jaw_size`.
    """

    min_height: float = 0.006
    edge_step: float = 0.008
    min_area: float = 4e-4
    height_bin: float = 0.01
    margin: float = 0.012
    jaw_size: float = 0.022
    max_opening: float = GRIPPER_MAX_OPENING
    table_percentile: float = 2.0

    def predict(self, rgb: np.ndarray, depth: np.ndarray, camera: Camera) -> list[GraspRectangle]:
        heights = height_map(depth, camera)
        table = float(np.percentile(heights, self.table_percentile))
        above = (heights > table + self.min_height).astype(np.uint8)
        kernel = np.ones((3, 3), np.uint8)
        h32 = heights.astype(np.float32)
        smooth = (cv2.dilate(h32, kernel) - cv2.erode(h32, kernel)) <= self.edge_step
        n_coarse, coarse = cv2.connectedComponents(above, connectivity=4)
        n_fine, fine, stats, _ = cv2.connectedComponentsWithStats(above & smooth.astype(np.uint8), connectivity=4)
        scored, covered = [], set()
        for label in range(1, n_fine):
            x, y, w, h, _ = stats[label]
            grasp = self._grasp_region(fine[y:y + h, x:x + w] == label, (x, y), heights, depth, camera, table)
            if grasp is not None:
                scored.append(grasp)
                covered.add(int(coarse[np.nonzero(fine == label)][0]))
        for label in range(1, n_coarse):
            if label not in covered:
                ys, xs = np.nonzero(coarse == label)
                x, y = xs.min(), ys.min()
                crop = coarse[y:ys.max() + 1, x:xs.max() + 1] == label
                grasp = self._grasp_region(crop, (x, y), heights, depth, camera, table)
                if grasp is not None:
                    scored.append(grasp)
        scored.sort(key=lambda item: (-item[0], -item[1], -item[2], item[3].y, item[3].x))
        return [grasp for *_, grasp in scored]

    def _grasp_region(self, crop: np.ndarray, origin: tuple[int, int], heights: np.ndarray, depth: np.ndarray,
                      camera: Camera, table: float):
        """Score and grasp one region given as a boolean crop whose top-left pixel is `origin`; None if too small."""
        ys, xs = np.nonzero(crop)
        ys, xs = ys + origin[1], xs + origin[0]
        z = float(np.median(depth[ys, xs]))
        metres_per_px = camera.metres_per_pixel(z)
        if xs.size * metres_per_px**2 < self.min_area:
            return None
        pts = np.stack([xs, ys], axis=1).astype(np.float64)
        mean = pts.mean(axis=0)
        _, eigvecs = np.linalg.eigh(np.cov((pts - mean).T))
        minor = eigvecs[:, 0]
        proj = (pts - mean) @ minor
        extent_px = float(proj.max() - proj.min() + 1.0)
        filled = fill_holes(crop)
        cx, cy = mean
        if not filled[int(round(cy)) - origin[1], int(round(cx)) - origin[0]]:
            interior = cv2.distanceTransform(filled.astype(np.uint8), cv2.DIST_L2, 3)
            iy, ix = np.unravel_index(int(np.argmax(interior)), interior.shape)
            cx, cy = float(ix + origin[0]), float(iy + origin[1])
        length_px = extent_px + 2 * self.margin / metres_per_px
        angle = float(wrap_angle(math.atan2(-minor[1], minor[0])))
        top = float(heights[ys, xs].max()) - table
        fits = length_px * metres_per_px <= self.max_opening
        rect = GraspRectangle(float(cx), float(cy), angle, length_px, self.jaw_size / metres_per_px, quality=top)
        return (1 if fits else 0, math.floor(top / self.height_bin), xs.size, rect)


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """A boolean mask with the holes inside its outer contours filled."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    filled = np.zeros(mask.shape, np.uint8)
    cv2.drawContours(filled, contours, -1, 1, thickness=cv2.FILLED)
    return filled.astype(bool)


def load_checkpoint_policy(path: str | Path, scale: str = "metric") -> Policy:
    """A trained network's policy (:func:`~grasprepro.simulation.cnn_policy.load_policy`; `scale`: metric | pixels)."""
    if not Path(path).is_file():
        raise GraspReproError(f"--policy {path}: no such checkpoint file (or give 'heuristic')")
    from grasprepro.simulation.cnn_policy import load_policy  # torch only for a CNN policy

    return load_policy(path, scale=scale)


def make_policy(spec: str, scale: str = "metric") -> Policy:
    """The policy named by a CLI value: ``heuristic`` or the path of a checkpoint (cropped at `scale`)."""
    if spec == HEURISTIC:
        return HeuristicPolicy()
    return load_checkpoint_policy(spec, scale)


#: The weights field of the heuristic policy's provenance: it has no network.
HEURISTIC_WEIGHTS = "none (geometric heuristic)"


@functools.lru_cache(maxsize=None)
def _checkpoint_header(path: str):
    """A checkpoint's header, read once per process (the setup's description and its provenance both need it)."""
    from grasprepro.models.checkpoints import load_checkpoint, read_header

    return read_header(load_checkpoint(path), path)


def describe_policy(spec: str, scale: str) -> dict:
    """What a policy is, as recorded beside its trials: architecture, model spec, crop scale (and training view)."""
    if spec == HEURISTIC:
        return {"policy_architecture": HEURISTIC, "policy_spec": None, "policy_scale": None}
    trained = _checkpoint_header(spec)
    return {"policy_architecture": trained.spec.name, "policy_spec": trained.spec.as_dict(), "policy_scale": scale,
            "policy_view": trained.view.as_dict()}


def policy_provenance(spec: str) -> Provenance:
    """The provenance of trials run now with the policy `spec`: the policy's weights and training data, and where
    the trials run (this machine's CPU, torch, the harness's version and commit; the policy runs on the CPU)."""
    if spec == HEURISTIC:
        return Provenance.here(weights=HEURISTIC_WEIGHTS, device="cpu")
    trained = _checkpoint_header(spec)
    weights = trained.provenance
    return Provenance.here(weights.datasets, weights=trained.weights, device="cpu",
                           weights_origin=weights.weights_origin, weights_source=weights.weights_source,
                           **weights.training_fields())
