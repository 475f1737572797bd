"""The rectangle metric on hand-computed cases."""

import math

import numpy as np
import pytest

from grasprepro.grasp import GraspRectangle
from grasprepro.metrics import grasp_correct, rectangle_iou, rectangle_iou_raster, wilson_interval

SQUARE = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])


def test_identical_rectangles_have_iou_one():
    assert rectangle_iou(SQUARE, SQUARE) == pytest.approx(1.0)


def test_disjoint_rectangles_have_iou_zero():
    assert rectangle_iou(SQUARE, SQUARE + 10.0) == 0.0


def test_half_overlap():
    # two 2x2 squares sharing a 1x2 strip: intersection 2, union 6
    assert rectangle_iou(SQUARE, SQUARE + [1.0, 0.0]) == pytest.approx(2.0 / 6.0)


def test_square_and_its_45_degree_rotation():
    rotated = GraspRectangle(1.0, 1.0, math.pi / 4, 2.0, 2.0).corners()
    # the octagon where they overlap has area 8(sqrt2 - 1); union = 8 - that
    inter = 8 * (math.sqrt(2) - 1)
    assert rectangle_iou(SQUARE, rotated) == pytest.approx(inter / (8 - inter))


def test_raster_iou_is_close_to_exact_for_large_rectangles():
    a = GraspRectangle(100, 100, 0.3, 80, 30)
    b = GraspRectangle(110, 104, 0.5, 70, 30)
    assert rectangle_iou_raster(a, b) == pytest.approx(rectangle_iou(a, b), abs=0.03)


def test_angles_179_and_1_degree_are_2_degrees_apart():
    a = GraspRectangle(50, 50, math.radians(179), 40, 20)
    b = GraspRectangle(50, 50, math.radians(1), 40, 20)
    assert grasp_correct(a, [b], max_angle_deg=30.0)
    assert grasp_correct(a, [b], max_angle_deg=2.5)
    assert not grasp_correct(a, [b], max_angle_deg=1.5)


def test_angle_beyond_30_degrees_is_wrong_even_with_high_iou():
    truth = GraspRectangle(50, 50, 0.0, 40, 40)  # a square: IoU stays high when rotated
    pred = GraspRectangle(50, 50, math.radians(35), 40, 40)
    assert rectangle_iou(pred, truth) > 0.5
    assert not grasp_correct(pred.corners(), [truth.corners()])


def test_correct_needs_iou_above_threshold_with_the_same_truth():
    pred = GraspRectangle(50, 50, 0.0, 40, 20)
    far_but_aligned = GraspRectangle(200, 200, 0.0, 40, 20)
    near_but_rotated = GraspRectangle(50, 50, math.radians(60), 40, 20)
    assert not grasp_correct(pred, [far_but_aligned, near_but_rotated])
    assert grasp_correct(pred, [far_but_aligned, GraspRectangle(55, 50, 0.1, 40, 20)])


def test_corner_angle_follows_corner_0_to_1():
    corners = np.array([[0.0, 0.0], [10.0, -10.0], [12.0, -8.0], [2.0, 2.0]])  # edge 0->1 goes up-right on screen
    assert GraspRectangle.from_corners(corners).angle == pytest.approx(math.pi / 4)


Z = 1.959963984540054  # the 97.5% quantile of the standard normal


def test_wilson_with_no_successes():
    # k = 0: the centre (z²/2)/(n + z²) equals the half-width, so lower = 0 and upper = z²/(n + z²)
    assert wilson_interval(0, 10) == pytest.approx((0.0, Z**2 / (10 + Z**2)), abs=1e-12)
    assert wilson_interval(0, 10)[1] == pytest.approx(0.2775328, abs=1e-7)


def test_wilson_with_only_successes():
    # k = n: the mirror image, lower = n/(n + z²) and upper = 1
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + Z**2), 1.0), abs=1e-12)


def test_wilson_symmetric_case():
    # k = 5 of 10: centred on 1/2, half-width z·sqrt(k(n-k)/n + z²/4)/(n + z²) = z·sqrt(2.5 + z²/4)/(10 + z²)
    h = Z * math.sqrt(0.25 * 10 + Z**2 / 4) / (10 + Z**2)
    assert wilson_interval(5, 10) == pytest.approx((0.5 - h, 0.5 + h), abs=1e-12)
    assert h == pytest.approx(0.2634069, abs=1e-7)


def test_wilson_other_confidence_and_bad_trials():
    z90 = 1.6448536269514722
    assert wilson_interval(0, 10, confidence=0.90)[1] == pytest.approx(z90**2 / (10 + z90**2), abs=1e-12)
    with pytest.raises(ValueError):
        wilson_interval(0, 0)
