"""Property tests: the IoU's invariants and parsers that never crash on arbitrary text."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from grasprepro import GraspReproError
from grasprepro.data.formats.jacquard import parse_grasps
from grasprepro.data.formats.rectfiles import parse_rectangle_text
from grasprepro.grasp import GraspRectangle
from grasprepro.metrics import rectangle_iou

coord = st.floats(-200, 200, allow_nan=False)
size = st.floats(1.0, 120.0, allow_nan=False)
angle = st.floats(-math.pi, math.pi, allow_nan=False)
rects = st.builds(GraspRectangle, coord, coord, angle, size, size)


@given(rects, rects)
def test_iou_is_symmetric_and_bounded(a, b):
    ab, ba = rectangle_iou(a, b), rectangle_iou(b, a)
    assert 0.0 <= ab <= 1.0
    assert math.isclose(ab, ba, abs_tol=1e-9)


@given(rects)
def test_iou_of_a_rectangle_with_itself_is_one(a):
    assert math.isclose(rectangle_iou(a, a), 1.0, abs_tol=1e-9)


def _moved(corners, theta, shift):
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    return corners @ rot.T + shift


@given(rects, rects, angle, coord, coord)
def test_iou_unchanged_when_both_move_together(a, b, theta, dx, dy):
    before = rectangle_iou(a, b)
    after = rectangle_iou(_moved(a.corners(), theta, (dx, dy)), _moved(b.corners(), theta, (dx, dy)))
    assert math.isclose(before, after, abs_tol=1e-6)


@settings(max_examples=300)
@given(st.text())
def test_rectangle_parser_returns_rectangles_or_its_own_error(text):
    try:
        rects, dropped = parse_rectangle_text(text)
    except GraspReproError:
        return
    assert all(r.shape == (4, 2) and np.isfinite(r).all() for r in rects) and dropped >= 0


@settings(max_examples=300)
@given(st.text(alphabet=st.sampled_from(list("0123456789.-; \n\r\tnaNeE+x"))))
def test_rectangle_parser_on_numeric_looking_text(text):
    test_rectangle_parser_returns_rectangles_or_its_own_error.hypothesis.inner_test(text)


@settings(max_examples=300)
@given(st.text(alphabet=st.sampled_from(list("0123456789.-; \n\r\tnaNeE+x"))))
def test_jacquard_parser_returns_grasps_or_its_own_error(text):
    try:
        grasps, dropped = parse_grasps(text)
    except GraspReproError:
        return
    assert all(math.isfinite(g.x) and g.length >= 0 for g in grasps) and dropped >= 0


def test_iou_of_rectangles_sharing_nearly_collinear_edges_is_symmetric():
    """The case hypothesis found: the floating overlay gave 0.0 one way round and 0.80 the other."""
    a = GraspRectangle(0.0, 76.40868073819264, 2.0933710089775506, 69.4140625, 90.5)
    b = GraspRectangle(0.0, 76.40868073819264, 2.0933710089775506, 86.5625, 90.5)
    # b contains a along its jaw axis and shares its jaw-size extent: IoU = area(a) / area(b)
    expected = (69.4140625 * 90.5) / (86.5625 * 90.5)
    assert math.isclose(rectangle_iou(a, b), expected, rel_tol=1e-6)
    assert math.isclose(rectangle_iou(b, a), expected, rel_tol=1e-6)
