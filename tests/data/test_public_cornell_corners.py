"""Protocol ``public`` judges Cornell-format ground truth on the file's own corners, as the public loader.

The public Cornell loader (GR-ConvNet's and GG-CNN's ``load_from_cornell_file``) keeps the 4 points of each
rectangle as written, each rounded to a whole pixel (Python's ``round``: half to even), and never refits them;
its crop is centred on the int-cast mean of those points and ``get_gtbb`` offsets them by the crop corner.
Protocol ``exact`` keeps the rectangle refitted from the float corners. Expected values are derived by hand.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from grasprepro import GraspReproError
from grasprepro.data.formats import cornell, jacquard, multi
from grasprepro.data.formats.images import write_depth_tiff, write_rgb
from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.transforms import ViewSettings, prepare_example, prepare_public_example, public_crop, public_truths
from grasprepro.grasp import GraspRectangle

REAL = Path(__file__).resolve().parents[1] / "fixtures" / "real"
JACQUARD_OBJECT = "3f1f0d2e7a9b4c5d6e8f00112233aabb"

# Not a rectangle (no right angles, unequal opposite sides), fractional coordinates; x.5 cases test half to even.
CORNERS = "300.4 235.6\n360.5 237.2\n358.7 251.5\n301.2 249.49\n"
FILE_CORNERS = [[300.4, 235.6], [360.5, 237.2], [358.7, 251.5], [301.2, 249.49]]
# round: 300.4 -> 300, 235.6 -> 236, 360.5 -> 360 (even), 237.2 -> 237, 358.7 -> 359, 251.5 -> 252 (even),
# 301.2 -> 301, 249.49 -> 249
ROUNDED = [[300, 236], [360, 237], [359, 252], [301, 249]]
# crop 224 of 640x480: centre (int of the mean of the rounded points) x 1320 / 4 = 330, y 974 / 4 = 243.5 -> 243;
# left = max(0, min(330 - 112, 640 - 224)) = 218, top = max(0, min(243 - 112, 480 - 224)) = 131
LEFT, TOP = 218, 131
TRUTHS = [[82, 105], [142, 106], [141, 121], [83, 118]]  # ROUNDED minus (218, 131), already whole


@pytest.fixture
def cornell_root(tmp_path: Path) -> Path:
    """One Cornell image (640x480, flat depth) whose only positive rectangle is CORNERS."""
    root = tmp_path / "cornell"
    write_rgb(cornell.path_of(root, "pcd0100", "r.png"), np.zeros((480, 640, 3), np.uint8))
    write_depth_tiff(cornell.path_of(root, "pcd0100", "d.tiff"), np.ones((480, 640), np.float32))
    cornell.path_of(root, "pcd0100", "cpos.txt").write_text(CORNERS + "NaN NaN\n" * 4)
    cornell.path_of(root, "pcd0100", "cneg.txt").write_text("10 10\n20 10\n20 15\n10 15\n")
    return root


def test_cornell_sample_keeps_the_files_corners_next_to_the_refit(cornell_root):
    sample = cornell.load_sample(cornell_root, "pcd0100")
    assert sample.raw_corners.tolist() == [FILE_CORNERS] and sample.dropped_rectangles == 1
    assert sample.grasps == [GraspRectangle.from_corners(np.array(FILE_CORNERS))]


def test_public_truths_are_the_rounded_file_corners_offset_by_the_crop(cornell_root):
    sample = cornell.load_sample(cornell_root, "pcd0100")
    assert public_crop(sample, 224) == (LEFT, TOP, 224)
    assert public_truths(sample, LEFT, TOP, 1.0, 224).tolist() == [TRUTHS]
    example = prepare_public_example(sample, ViewSettings(224, 224), "depth")
    assert example.truths.tolist() == [TRUTHS]
    assert example.grasps == [GraspRectangle.from_corners(np.array(TRUTHS, float))]


def test_the_refit_alone_would_give_other_truths(cornell_root):
    # without the file's corners (the refitted rectangle only) the public crop and truths differ: the fix matters
    sample = cornell.load_sample(cornell_root, "pcd0100")
    refit_only = GraspSample(sample.image_id, sample.object_id, sample.rgb, sample.depth, sample.grasps)
    left, top, side = public_crop(refit_only, 224)
    assert public_truths(refit_only, left, top, 1.0, 224).tolist() != [TRUTHS]


def test_exact_keeps_the_refitted_float_rectangle(cornell_root):
    sample = cornell.load_sample(cornell_root, "pcd0100")
    fitted = GraspRectangle.from_corners(np.array(FILE_CORNERS))
    example = prepare_example(sample, ViewSettings(224, 224), "depth")
    assert example.truths is None
    (mapped,) = example.grasps  # a crop at native scale: the refit, shifted, at the same angle and size
    assert (mapped.angle, mapped.length, mapped.width) == pytest.approx((fitted.angle, fitted.length, fitted.width))
    shift = np.array([mapped.x - fitted.x, mapped.y - fitted.y])
    assert np.allclose(example.view.matrix()[:, 2], shift)


def test_multi_object_reader_keeps_the_files_corners(tmp_path):
    rects = [np.array(FILE_CORNERS), np.array([[10.25, 20.0], [40.0, 21.5], [40.0, 31.5], [10.25, 30.0]])]
    multi.write_sample(tmp_path, "0000", np.zeros((48, 64, 3), np.uint8), np.ones((48, 64)), rects)
    sample = multi.load_sample(tmp_path, "0000")
    assert np.array_equal(sample.raw_corners, np.stack(rects))
    assert sample.grasps == [GraspRectangle.from_corners(r) for r in rects]


def test_jacquard_keeps_no_file_corners():
    # the public Jacquard loader builds corners from x;y;theta;w;h: the rectangles' own corners stay the truth
    sample = jacquard.load_sample(REAL / "jacquard", f"{JACQUARD_OBJECT}/0_{JACQUARD_OBJECT}")
    assert sample.raw_corners is None
    c = float(sample.shape[0] // 2)
    truths = public_truths(sample, 0, 0, 1.0, sample.shape[0])
    assert np.array_equal(truths, np.trunc((np.stack([g.corners() for g in sample.grasps]) - c) + c))


def test_raw_corners_must_match_the_grasps():
    with pytest.raises(GraspReproError, match="image img: raw_corners has shape \\(2, 4, 2\\), expected \\(1, 4, 2\\)"):
        GraspSample("img", "obj", np.zeros((4, 4, 3), np.uint8), np.ones((4, 4), np.float32),
                    [GraspRectangle(2, 2, 0, 2, 1)], raw_corners=np.zeros((2, 4, 2)))
