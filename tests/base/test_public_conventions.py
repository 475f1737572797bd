"""The public GR-ConvNet code's conventions, which the paper's numbers rest on, with hand-derived values.

- the rasterised IoU loses the pixels of a rectangle at negative coordinates (skimage's polygon
  drawn without an image shape), and is 0 when a rectangle draws no pixel;
- GR-AttNet's released residual block is relu(x + f(x)); GR-ConvNet's is x + f(x).
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from grasprepro.metrics import grasp_correct, rectangle_iou, rectangle_iou_raster
from grasprepro.models.blocks import ResidualBlock


def box(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """An axis-aligned rectangle's corners (x, y), opening along x."""
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def test_raster_iou_of_boxes_inside_the_image_counts_pixels():
    # skimage's polygon fills the pixel centres inside: [0, 10] x [0, 10] gives 11 x 11 = 121 pixels
    a, b = box(0, 0, 10, 10), box(5, 0, 15, 10)
    both = 6 * 11  # columns 5..10
    assert rectangle_iou_raster(a, b) == pytest.approx(both / (121 + 121 - both))
    assert rectangle_iou(a, b) == pytest.approx(50 / 150)


def test_raster_iou_loses_what_lies_left_of_x0_as_the_public_code_does():
    # exact IoU of [-10, 10] x [0, 10] and [0, 10] x [0, 10] is 0.5; the public code draws only
    # the part at x >= 0 of the first, which is the second: IoU 1
    a, b = box(-10, 0, 10, 10), box(0, 0, 10, 10)
    assert rectangle_iou(a, b) == pytest.approx(0.5)
    assert rectangle_iou_raster(a, b) == 1.0
    assert rectangle_iou_raster(box(0, -10, 10, 10), b) == 1.0  # the same above y = 0


def test_raster_iou_flips_a_verdict_that_exact_iou_would_give():
    # mostly off the image: exact IoU 10 / 210 = 0.048, below 0.25; the raster IoU sees only the visible part: 1
    a, b = box(-20, 0, 1, 10), box(0, 0, 1, 10)
    assert rectangle_iou(a, b) < 0.25 < rectangle_iou_raster(a, b)
    assert not grasp_correct(a, [b], iou=rectangle_iou) and grasp_correct(a, [b], iou=rectangle_iou_raster)


def test_raster_iou_is_zero_when_a_rectangle_draws_no_pixel():
    assert rectangle_iou_raster(box(-20, -20, -5, -5), box(0, 0, 10, 10)) == 0.0
    assert rectangle_iou_raster(box(0, 0, 10, 10), box(-20, 0, -5, 10)) == 0.0


def rotated(centre: np.ndarray, length: float, width: float, angle: float) -> np.ndarray:
    d = np.array([np.cos(angle), np.sin(angle)])
    n = np.array([-d[1], d[0]])
    return np.array([centre + (sx * length * d + sy * width * n) / 2 for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])


def test_raster_iou_equals_the_exact_iou_of_the_parts_at_non_negative_coordinates():
    """An independent formulation of the public semantics: clip both rectangles to the quadrant whose pixel
    centres are >= 0 (x, y >= -0.5), take the exact polygon IoU; the raster IoU agrees to discretisation
    (< 0.04) on 300 seeded pairs that cross x = 0 or y = 0, where shifting both into positive coordinates
    (the old convention) would differ by up to 0.5."""
    from shapely.geometry import Polygon
    from shapely.geometry import box as quadrant_box

    rng = np.random.default_rng(0)
    quadrant = quadrant_box(-0.5, -0.5, 1e4, 1e4)
    deviations, unclipped = [], []
    for _ in range(300):
        c = rng.uniform(-15, 50, 2)
        a = rotated(c, rng.uniform(40, 80), rng.uniform(20, 40), rng.uniform(0, np.pi))
        b = rotated(c + rng.uniform(-15, 15, 2), rng.uniform(40, 80), rng.uniform(20, 40), rng.uniform(0, np.pi))
        pa, pb = Polygon(a).intersection(quadrant), Polygon(b).intersection(quadrant)
        clipped = 0.0 if pa.area == 0 or pb.area == 0 else pa.intersection(pb).area / pa.union(pb).area
        deviations.append(abs(rectangle_iou_raster(a, b) - clipped))
        unclipped.append(abs(rectangle_iou(a, b) - clipped))
    assert max(deviations) < 0.04
    assert sum(d > 0.1 for d in unclipped) > 50  # the clipping matters on these pairs


def test_residual_block_with_and_without_relu_after_the_sum():
    torch.manual_seed(0)
    plain, released = ResidualBlock(4), ResidualBlock(4, relu_after_sum=True)
    released.load_state_dict(plain.state_dict())
    x = -torch.rand(1, 4, 6, 6) - 1.0  # negative input: x + f(x) has negative entries
    with torch.no_grad():
        a, b = plain.eval()(x), released.eval()(x)
    assert (a < 0).any()
    assert torch.equal(b, torch.relu(a))


def test_released_variant_uses_relu_after_the_sum_and_no_squeeze_activation():
    from grasprepro.models.spec import ModelSpec

    released = ModelSpec("grattnet", (3, 7), "released").build()
    paper = ModelSpec("grattnet", (3, 7), "paper").build()
    assert all(block.relu_after_sum for block in released.residuals) and len(released.residuals) == 3
    assert not any(block.relu_after_sum for block in paper.residuals) and len(paper.residuals) == 5
    assert released.attention.squeeze_activation == "none" and paper.attention.squeeze_activation == "relu"
