"""From a grasp rectangle in the rendered image to a top-down grasp in the world.

* Centre: the rectangle's centre pixel (rounded, clipped into the image) with the
  depth rendered there is back-projected through the camera (pixel + z-depth →
  camera frame → world, :meth:`grasprepro.data.scene.Camera.pixel_to_world`). Its world
  height is the surface the grasp aims at.
* Jaw axis and opening: the two ends of the rectangle's length (the jaw opening)
  are back-projected at the centre's depth; the world direction between them is the
  jaw axis and their distance the requested opening (metres). The commanded
  opening is that distance clipped to the gripper's maximum.
* TCP height: ``finger_depth`` below the surface, never lower than
  ``min_tcp_height`` above the table (:func:`execute.grasp_tcp_height`).
"""

from __future__ import annotations

import math

import numpy as np

from grasprepro.data.scene import Camera
from grasprepro.grasp import GraspRectangle
from grasprepro.simulation.execute import ExecutionConfig, WorldGrasp, clip_opening, grasp_tcp_height


def centre_pixel(rect: GraspRectangle, shape: tuple[int, int]) -> tuple[int, int]:
    """The rectangle centre as an integer ``(x, y)`` pixel inside an image of ``(h, w)`` `shape`."""
    h, w = shape
    return int(np.clip(round(rect.x), 0, w - 1)), int(np.clip(round(rect.y), 0, h - 1))


def jaw_endpoints(rect: GraspRectangle) -> tuple[tuple[float, float], tuple[float, float]]:
    """Pixel ends of the jaw opening: half the length either side of the centre along the (screen CCW) angle."""
    dx, dy = math.cos(rect.angle) * rect.length / 2, -math.sin(rect.angle) * rect.length / 2
    return (rect.x - dx, rect.y - dy), (rect.x + dx, rect.y + dy)


def rectangle_to_world(rect: GraspRectangle, depth: np.ndarray, camera: Camera, table_height: float = 0.0,
                       config: ExecutionConfig = ExecutionConfig()) -> WorldGrasp:
    """Map an image grasp to the world (see the module docstring for the rules)."""
    px, py = centre_pixel(rect, depth.shape)
    z = float(depth[py, px])
    surface = camera.pixel_to_world(px + 0.0, py + 0.0, z)
    (x0, y0), (x1, y1) = jaw_endpoints(rect)
    end0, end1 = camera.pixel_to_world(x0, y0, z), camera.pixel_to_world(x1, y1, z)
    axis = end1[:2] - end0[:2]
    requested = float(np.linalg.norm(axis))
    axis_angle = math.atan2(axis[1], axis[0]) if requested > 0 else 0.0
    tcp_z = grasp_tcp_height(float(surface[2]), table_height, config)
    return WorldGrasp(
        position=(float(surface[0]), float(surface[1]), tcp_z),
        axis_angle=axis_angle,
        opening=clip_opening(requested),
        requested_opening=requested,
        surface_height=float(surface[2]),
    )

