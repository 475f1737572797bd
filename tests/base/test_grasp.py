"""Grasp rectangles, target maps, crops and post-processing."""

import math

import numpy as np
import pytest

from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.transforms import View, ViewSettings, crop_center, prepare_example
from grasprepro.grasp import WIDTH_SCALE, GraspRectangle, grasp_target_maps, width_target
from grasprepro.metrics import grasp_correct
from grasprepro.models.postprocess import PostSettings, decode_maps, find_peaks, peak_distance


@pytest.mark.parametrize("angle", [-1.5, -0.7, 0.0, 0.4, 1.2])
def test_corners_round_trip(angle):
    g = GraspRectangle(120.5, 80.25, angle, 60.0, 20.0)
    back = GraspRectangle.from_corners(g.corners())
    assert (back.x, back.y, back.angle, back.length, back.width) == pytest.approx((g.x, g.y, g.angle, g.length, g.width))


def test_target_maps_paint_the_middle_third():
    g = GraspRectangle(50, 40, math.radians(45), 60, 20)
    maps = grasp_target_maps([g], (100, 100))
    assert maps["quality"][40, 50] == 1.0
    assert maps["quality"][40 - 18, 50 + 18] == 0.0  # beyond the middle third of the 60 px opening, along it
    assert maps["cos"][40, 50] == pytest.approx(0.0, abs=1e-6) and maps["sin"][40, 50] == pytest.approx(1.0)
    assert maps["width"][40, 50] == pytest.approx(60 / WIDTH_SCALE)
    # outside every rectangle the public data code's angle map is 0: cos 2θ = 1, sin 2θ = 0 (not 0 and 0)
    assert maps["cos"][5, 5] == 1.0 and maps["sin"][5, 5] == 0.0 and maps["quality"][5, 5] == 0.0


def test_target_pixels_are_skimage_polygon_pixels_of_the_middle_third():
    from skimage.draw import polygon

    g = GraspRectangle(30.3, 20.7, 0.3, 30, 12)
    core = GraspRectangle(g.x, g.y, g.angle, g.length / 3, g.width).corners()
    rr, cc = polygon(core[:, 1], core[:, 0], (48, 64))
    expected = np.zeros((48, 64), bool)
    expected[rr, cc] = True
    assert np.array_equal(grasp_target_maps([g], (48, 64))["quality"] > 0, expected)


def test_width_targets_public_and_scale150():
    # the public data code: clip(length, 0, size/2) / (size/2); ours by name: min(length / 150, 1)
    assert width_target(56.0, 224, "public") == pytest.approx(0.5)
    assert width_target(200.0, 224, "public") == 1.0
    assert width_target(56.0, 96, "public") == 1.0 and width_target(24.0, 96, "public") == pytest.approx(0.5)
    assert width_target(75.0, 224, "scale150") == pytest.approx(0.5)
    g = GraspRectangle(50, 40, 0.0, 56, 20)
    assert grasp_target_maps([g], (224, 224), "public")["width"][40, 50] == pytest.approx(0.5)
    # decoded with the public x150, a network trained on public targets predicts 150/112 = 1.34x the opening
    assert 0.5 * WIDTH_SCALE / 56 == pytest.approx(1.339, abs=1e-3)
    with pytest.raises(ValueError, match="unknown width target"):
        grasp_target_maps([g], (64, 64), "pixels")


def test_postprocess_recovers_a_planted_grasp():
    planted = GraspRectangle(70, 45, math.radians(35), 40, 20)
    maps = grasp_target_maps([planted], (128, 128))
    found = decode_maps(maps["quality"], maps["cos"], maps["sin"], maps["width"])
    assert len(found) == 1
    g = found[0]
    assert (g.x, g.y) == pytest.approx((70, 45), abs=2)
    assert math.degrees(g.angle) == pytest.approx(35, abs=3)
    assert g.length == pytest.approx(40, rel=0.1)
    assert grasp_correct(g, [planted])


def test_no_peak_below_threshold():
    assert find_peaks(np.full((64, 64), 0.1, np.float32)) == []


def test_smoothing_equals_skimage_gaussian_with_its_nearest_border():
    from skimage.filters import gaussian as sk_gaussian

    from grasprepro.models.postprocess import gaussian

    image = np.random.default_rng(3).random((40, 50)).astype(np.float32)
    image[:, :3] = 5.0  # a bright edge: the border mode matters here
    for sigma in (1.0, 2.0):
        np.testing.assert_allclose(gaussian(image, sigma), sk_gaussian(image, sigma, preserve_range=True), atol=2e-6)


def test_peak_distance_rules():
    assert peak_distance(224, "public") == peak_distance(224, "scaled") == 20
    assert peak_distance(96, "public") == 20 and peak_distance(96, "scaled") == 9
    assert PostSettings.for_input(96, "scaled").min_distance == 9
    with pytest.raises(Exception, match="peak_distance"):
        peak_distance(96, "half")


def _sample(grasps, shape=(480, 640)):
    rgb = np.zeros((*shape, 3), np.uint8)
    depth = np.full(shape, 0.5, np.float32)
    return GraspSample("x", "x", rgb, depth, grasps)


def test_crop_is_centred_on_the_ground_truth_and_stays_inside():
    assert crop_center(_sample([GraspRectangle(300, 200, 0, 40, 20)]), 224) == pytest.approx((300, 200))
    assert crop_center(_sample([GraspRectangle(10, 470, 0, 10, 10)]), 224) == pytest.approx((111.5, 479 - 111.5))


@pytest.mark.parametrize("k,zoom", [(0, 1.0), (1, 1.0), (2, 0.5), (3, 0.75)])
def test_augmentation_moves_images_and_grasps_together(k, zoom):
    truth = GraspRectangle(330, 220, 0.3, 50, 20)
    s = _sample([truth])
    s.depth[215:226, 300:361] = 0.4  # a bar under the grasp, along its opening
    ex = prepare_example(s, ViewSettings(224, 112), rotation_k=k, zoom=zoom)
    g = ex.grasps[0]
    assert math.degrees(g.angle) % 180 == pytest.approx((math.degrees(0.3) + 90 * k) % 180, abs=1e-6)
    assert g.length == pytest.approx(50 * 112 / (224 * zoom))
    # the bar (near depth) sits under the transformed grasp centre
    assert ex.x[0, int(round(g.y)), int(round(g.x))] < ex.x[0].mean()


def test_view_inverse_maps_back():
    view = View((300.0, 200.0), 224, 112, rotation_k=1, zoom=0.8)
    pts = np.array([[300.0, 200.0], [350.0, 180.0]])
    from grasprepro.grasp import transform_corners

    assert transform_corners(transform_corners(pts, view.matrix()), view.inverse()) == pytest.approx(pts)
